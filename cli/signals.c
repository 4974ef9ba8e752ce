/* signals.c - what `uvtrace render` and `uvtrace warp` do on SIGINT, SIGTERM,
 * SIGHUP and SIGXFSZ, so that no signal can end the command while a
 * temporary output file exists:
 *
 *   SIGINT, SIGTERM, SIGHUP  the first sets the cancel flag (the render
 *                            stops at its next tile, the warp before its
 *                            output is written; the command exits 1 with
 *                            "interrupted"); a second one ends the process
 *                            at once with status 1 - but never during the
 *                            final write, when all three are blocked
 *                            (cli_save): the write finishes or fails and
 *                            cleans up, then the signal takes effect;
 *   SIGXFSZ                  ignored: a write beyond `ulimit -f` then fails
 *                            with EFBIG, reported as "File too large", and
 *                            the temporary file is removed.
 *
 * The handler only stores to the flag or calls _exit, both
 * async-signal-safe. The flag is read by the render's worker threads
 * (cli_cancelled, uvt_render_options.cancelled), so where the compiler has
 * them (GCC, Clang) it is accessed with lock-free atomic builtins: a plain
 * volatile sig_atomic_t is only safe between a handler and ITS thread, and
 * read from other threads it is a data race.
 */
#include <pthread.h>
#include <signal.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

static volatile sig_atomic_t interrupted;

#if defined(__GNUC__) && defined(__ATOMIC_SEQ_CST) && defined(__GCC_ATOMIC_INT_LOCK_FREE) && \
    __GCC_ATOMIC_INT_LOCK_FREE == 2
typedef char cli_sig_atomic_is_int[sizeof(sig_atomic_t) == sizeof(int) ? 1 : -1];
#define CLI_FLAG_LOAD() __atomic_load_n((volatile int *)&interrupted, __ATOMIC_SEQ_CST)
#define CLI_FLAG_SET() __atomic_store_n((volatile int *)&interrupted, 1, __ATOMIC_SEQ_CST)
#else
#define CLI_FLAG_LOAD() (interrupted)
#define CLI_FLAG_SET() (interrupted = 1)
#endif

static void on_signal(int sig)
{
    (void)sig;
    if (CLI_FLAG_LOAD()) _exit(CLI_EXIT_FAIL); /* a second Ctrl-C: stop now */
    CLI_FLAG_SET();
}

static const int stop_signals[] = {SIGINT, SIGTERM, SIGHUP};

bool cli_install_handlers(void)
{
    struct sigaction sa;
    size_t k;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = SIG_IGN;
    sigemptyset(&sa.sa_mask);
    if (sigaction(SIGXFSZ, &sa, NULL) != 0) return false;
    sa.sa_handler = on_signal;
    /* SIGTERM last: tests/cli/run.sh waits for it to be caught. */
    for (k = 0; k < sizeof stop_signals / sizeof stop_signals[0]; k++) sigaddset(&sa.sa_mask, stop_signals[k]);
    return sigaction(SIGHUP, &sa, NULL) == 0 && sigaction(SIGINT, &sa, NULL) == 0 &&
           sigaction(SIGTERM, &sa, NULL) == 0;
}

bool cli_interrupted(void) { return CLI_FLAG_LOAD() != 0; }

bool cli_cancelled(void *unused)
{
    (void)unused;
    return cli_interrupted();
}

/* Runs uvt_image_save (img not NULL) or uvt_image_save_check (img NULL:
 * it too creates and removes a temporary file) with the stop signals
 * blocked. Only this thread runs then (the render's workers are joined). */
static uvt_status blocked(const char *path, const uvt_image *img, unsigned flags, int w, int h,
                          int c, uvt_diag *diag)
{
    sigset_t block, old;
    uvt_status st;
    size_t k;
    sigemptyset(&block);
    for (k = 0; k < sizeof stop_signals / sizeof stop_signals[0]; k++) sigaddset(&block, stop_signals[k]);
    (void)pthread_sigmask(SIG_BLOCK, &block, &old);
    st = img ? uvt_image_save(path, img, flags, diag) : uvt_image_save_check(path, w, h, c, diag);
    (void)pthread_sigmask(SIG_SETMASK, &old, NULL);
    return st;
}

uvt_status cli_save(const char *path, const uvt_image *img, unsigned flags, uvt_diag *diag)
{
    return blocked(path, img, flags, 0, 0, 0, diag);
}

uvt_status cli_save_check(const char *path, int width, int height, int channels, uvt_diag *diag)
{
    return blocked(path, NULL, 0, width, height, channels, diag);
}
