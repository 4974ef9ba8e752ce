/* cli.h - what the files of the uvtrace command share: exit codes, error
 * printing, the small strict option parser (cli/options.c), the reports of
 * failed library calls with the scene loading and OUT writing that every
 * subcommand does alike (cli/report.c), and the subcommands' command
 * lines, parsed without touching a file (cli/args.c).
 *
 * The command uses only the public headers. Printing lives here, never in
 * lib/, whose functions return a status code and fill a uvt_diag.
 */
#ifndef UVT_CLI_H
#define UVT_CLI_H

#include <uvtrace.h>
#include "uvtrace/render.h"
#include "uvtrace/scene.h"

/* Exit status of every subcommand. */
enum {
    CLI_EXIT_OK = 0,     /* the work was done */
    CLI_EXIT_FAIL = 1,   /* it could not be done: bad scene, unreadable texture,
                            unwritable output, interrupted */
    CLI_EXIT_USAGE = 2   /* the command line itself is wrong */
};

/* "uvtrace: <message>\n" on stderr. */
void cli_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* A usage error: "uvtrace: <message>" and the hint
 * "try 'uvtrace <cmd> --help'" (or 'uvtrace --help' when cmd is NULL) on
 * stderr. Returns CLI_EXIT_USAGE so callers can `return cli_usage(...)`. */
int cli_usage(const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* A failed library call on the file path, reported on stderr (cli/report.c)
 * as "uvtrace: " and uvt_diag_format's "file:line:column: message", with
 * diag->file defaulting to path and diag->message to uvt_strerror(st):
 * "uvtrace: scene.txt:3:7: expected 3 numbers, got 2", or for a diag the
 * call left empty after UVT_ERR_NOMEM, "uvtrace: out.png: out of memory". */
void cli_report(const char *path, uvt_diag *diag, uvt_status st);

/* Loads the scene file path into *scene (reported with cli_report on
 * failure) and makes its renderer ("uvtrace: PATH: cannot prepare the
 * scene: ..." on failure); with filter >= 0, a uvt_filter, every material
 * samples with it (render --filter) before the renderer is made. True when
 * both are ready (free them with uvt_renderer_free and uvt_scene_free);
 * false with nothing to free. */
bool cli_load_scene(const char *path, int filter, uvt_scene *scene, uvt_renderer **renderer);

/* OUT of render and warp: cli_check_out is cli_save_check (cli/signals.c),
 * cli_write cli_save, each with a failure reported through cli_report;
 * cli_write is also false when a stop signal came while it wrote (the file
 * is then whole, and "interrupted while writing OUT, which was finished
 * first" says so). True when OUT can be written, or was. */
bool cli_check_out(const char *path, int width, int height, int channels);
bool cli_write(const char *path, const uvt_image *img, unsigned flags);

/* A walk over a subcommand's arguments. Options may come before, between or
 * after the positional arguments; "--" ends the options. */
typedef struct cli_args {
    const char *cmd; /* the subcommand, for messages */
    int argc;
    char **argv;
    int i;           /* the argument being looked at */
    bool no_more_options;
} cli_args;

/* The walk's boilerplate, shared by every subcommand's loop:
 *
 *     cli_args a;
 *     int rc;
 *     cli_args_begin(&a, "render", argc, argv);
 *     while (cli_args_next(&a)) {
 *         if (cli_args_help(&a, render_help, &rc)) return rc;
 *         ... cli_match() the command's own options ...
 *     }
 *
 * cli_args_begin starts before argv[0]. cli_args_next moves to the next
 * argument, stepping over the first "--" (which ends the options; a second
 * "--" is a positional argument), and returns false past the last one.
 * cli_args_help is true when the argument is -h or --help: the help text
 * has then been written to stdout and *status is CLI_EXIT_OK, or, for
 * "--help=x", a usage error has been reported and *status is
 * CLI_EXIT_USAGE. */
void cli_args_begin(cli_args *a, const char *cmd, int argc, char **argv);
bool cli_args_next(cli_args *a);
bool cli_args_help(cli_args *a, const char *help, int *status);

/* Outcome of cli_match(). */
typedef enum { CLI_NO_MATCH = 0, CLI_MATCH = 1, CLI_MATCH_ERROR = -1 } cli_match_result;

/* Does argv[a->i] name the option `long_name` ("--spp") or `short_name`
 * ("-o", or NULL)? When it does and nvalues > 0, values[0..nvalues-1] get the
 * option's values: for one value either the "--spp=4" / "-o4" form or the
 * next argument; for several, the next nvalues arguments (they may start
 * with '-': "--affine 1 0 -3 0 1 0"). a->i is left on the last argument
 * consumed. A missing value is reported (cli_usage) and gives
 * CLI_MATCH_ERROR. A value attached to an option that takes none
 * ("--quiet=1") is also an error. */
cli_match_result cli_match(cli_args *a, const char *long_name, const char *short_name,
                           int nvalues, const char **values);

/* cli_match for the options every subcommand spells the same way, with
 * the value checked and stored: each returns CLI_NO_MATCH, CLI_MATCH (*out
 * set) or CLI_MATCH_ERROR (reported), so that a loop can
 * try several with || and handle an error once:
 *   cli_match_int     an integer in min..max ("--spp: 0 is out of range
 *                     (1 to 65536)", cli_parse_int)
 *   cli_match_size    WxH (cli_parse_size)
 *   cli_match_flag    no value; *out = true
 *   cli_match_path    a file name, not empty ("--output: empty file name")
 *   cli_match_aov     an AOV name (uvt_aov_parse), for --aov / -a
 *   cli_match_filter  a filter name (uvt_filter_parse), for --filter */
cli_match_result cli_match_int(cli_args *a, const char *long_name, const char *short_name, long min,
                               long max, int *out);
cli_match_result cli_match_size(cli_args *a, const char *long_name, const char *short_name, int *w,
                                int *h);
cli_match_result cli_match_flag(cli_args *a, const char *long_name, const char *short_name, bool *out);
cli_match_result cli_match_path(cli_args *a, const char *long_name, const char *short_name,
                                const char **out);
cli_match_result cli_match_aov(cli_args *a, uvt_aov *out);
cli_match_result cli_match_filter(cli_args *a, const char *short_name, uvt_filter *out);

/* The one positional argument SCENE of render, explain and preview, at
 * argv[a->i] after none of the command's options matched: an option there
 * is "unknown option '--x'", a second SCENE "unexpected argument 'b' (one
 * SCENE only)" (both usage errors: CLI_EXIT_USAGE is returned); else *scene
 * is set and the result is -1. */
int cli_args_scene(cli_args *a, const char **scene);

/* True when argv[a->i] is an option (starts with '-' and is not "-" itself),
 * so a caller that matched none of its options can report it as unknown. */
bool cli_is_option(const cli_args *a);

/* Strict number parsing: the whole string must be the number (no leading
 * spaces, no trailing characters), in range, finite. Each returns false and
 * reports a usage error naming `what` ("--spp") on failure; *out is written
 * only on success. */
bool cli_parse_int(const char *cmd, const char *what, const char *s, long min, long max, int *out);
bool cli_parse_real(const char *cmd, const char *what, const char *s, double *out);

/* "WxH" with 1 <= W, H <= UVT_IMAGE_MAX_DIM and W * H * 4 within
 * UVT_IMAGE_MAX_TEXELS: "800x600" -> 800, 600. "0x5", "800x", "x600",
 * "800x600x3" and "800 x 600" are errors. */
bool cli_parse_size(const char *cmd, const char *what, const char *s, int *w, int *h);

/* The colour of MIP level lod in 8-bit pictures of the lod AOV (raw,
 * linear values; cli/aov8.c): 0 dark blue, 1 blue, 2 cyan, 3 green,
 * 4 yellow, 5 orange, 6 red, 7 magenta, 8 and above white, fractional
 * levels blended linearly; NaN and negative read as 0. */
void cli_lod_color(float lod, float rgb[3]);

/* img, rendered for aov, made ready for an 8-bit file, in place: depth
 * divided by the largest finite depth on its first three channels (0 when
 * there is none), lod colour-coded with cli_lod_color; other AOVs are left
 * as they are. `uvtrace render`, `uvtrace assemble` and the preview's S key
 * all write 8-bit AOVs through it. */
void cli_aov_to_8bit(uvt_image *img, uvt_aov aov);

/* The wrap modes' names, "repeat", "clamp" and "mirror", as the scene
 * files, `uvtrace warp --wrap`, `uvtrace explain` and the preview's title
 * spell them (the filters' are uvt_filter_name's). cli_wrap_name gives
 * "clamp" for a value outside the enum; cli_wrap_parse is false for an
 * unknown name, leaving *out as it was. */
const char *cli_wrap_name(uvt_wrap w);
bool cli_wrap_parse(const char *name, uvt_wrap *out);

/* Is the extension of path (case-insensitive) one whose file holds linear
 * floats (.pfm, .exr, .hdr)? Everything else is taken as 8-bit sRGB. */
bool cli_path_is_float(const char *path);

/* Is the extension of path (case-insensitive) one whose file has an alpha
 * channel that uvtrace render fills with the coverage of the data AOVs
 * (.png, .exr, .tif, .tiff; not .ppm, .pfm, .jpg, .hdr)? */
bool cli_path_has_alpha(const char *path);

/* ---- The subcommands' command lines (cli/args.c) ------------------------
 * Each cli_<cmd>_parse takes the arguments after the subcommand's name
 * (argv[0] is the first of them), fills *args (defaults first, so args
 * needs no initialization) and returns -1 when the command can go ahead,
 * else the exit status: CLI_EXIT_OK after --help (the help is on stdout),
 * CLI_EXIT_USAGE after a usage error (reported on stderr). They are pure:
 * no file is opened, read or written, and the strings in *args point into
 * argv. Only the preview's allocates (the --keys list), freed by
 * cli_preview_args_free whatever the parse returned. */

/* `uvtrace render SCENE -o OUT [options]`. */
typedef struct cli_render_args {
    const char *scene;
    const char *out;    /* non-empty */
    int spp;            /* 1..UVT_RENDER_MAX_SPP, default 1 */
    int threads;        /* 0..4096, 0 = one per core (default) */
    int width, height;  /* --size, or 0 x 0: the scene camera's */
    uvt_aov aov;        /* default UVT_AOV_COLOR */
    int filter;         /* --filter: a uvt_filter for every material, or -1 (default) */
    bool quiet;
    int tile_k, tile_n; /* --tile K/N, 1 <= K <= N <= 65536; 0, 0 without */
    int region[4];      /* --region X0 Y0 X1 Y1, half-open, with have_region
                           (checked against the image size once it is known) */
    bool have_region;
} cli_render_args;

int cli_render_parse(int argc, char **argv, cli_render_args *args);

/* `uvtrace assemble -o OUT PIECE...` (cli/assemble_cmd.c). pieces points
 * into argv; the array itself is allocated: free it with
 * cli_assemble_args_free whatever the parse returned. */
typedef struct cli_assemble_args {
    const char *out;
    const char **pieces;
    int n_pieces;       /* >= 1 when the parse succeeded */
    bool quiet;
} cli_assemble_args;

int cli_assemble_parse(int argc, char **argv, cli_assemble_args *args);
void cli_assemble_args_free(cli_assemble_args *args);

/* `uvtrace explain SCENE --pixel X Y [options]` (cli/explain_cmd.c). */
typedef struct cli_explain_args {
    const char *scene;
    int x, y;           /* --pixel (required), checked against the size later */
    int sample;         /* --sample K, 0 .. spp - 1 (default 0) */
    int spp;            /* --spp N, the render's sampling that sample K is
                           taken from (default 1: the pixel centre) */
    int width, height;  /* --size, or 0 x 0: the scene camera's */
    bool json;
} cli_explain_args;

int cli_explain_parse(int argc, char **argv, cli_explain_args *args);

/* `uvtrace warp IN OUT TRANSFORM [options]`. The transform is given
 * forward (input position -> output position) and stored here already
 * inverted, as uvt_warp needs it; a transform that cannot be inverted is a
 * usage error. */
typedef enum cli_warp_kind {
    CLI_WARP_NONE,
    CLI_WARP_AFFINE,
    CLI_WARP_HOMOGRAPHY,
    CLI_WARP_QUAD
} cli_warp_kind;

typedef struct cli_warp_args {
    const char *in, *out;
    cli_warp_kind kind;
    uvt_affine affine;         /* AFFINE: output -> input (the inverse) */
    uvt_homography homography; /* HOMOGRAPHY: output -> input (the inverse), scaled so
                                  that the forward h8 > 0 */
    uvt_quad_warp quad;        /* QUAD: the input corners; width and height are 0,
                                  the output size being known only with the input */
    int width, height;         /* --size, or 0 x 0: the input's */
    uvt_sampler sampler;       /* default bilinear, clamp; --filter, --anisotropy */
    double background[3];      /* linear RGB, with have_background */
    bool have_background;      /* preimages outside the input get background */
    bool raw;                  /* 8-bit files hold data, not sRGB */
} cli_warp_args;

int cli_warp_parse(int argc, char **argv, cli_warp_args *args);

/* `uvtrace preview SCENE [options]`. The keys a script presses (--keys) and
 * the window's keyboard both become these commands (cli/preview_input.c). */
typedef enum cli_preview_cmd {
    CLI_PREVIEW_NONE,
    CLI_PREVIEW_NEAREST,
    CLI_PREVIEW_BILINEAR,
    CLI_PREVIEW_WRAP_NEXT,
    CLI_PREVIEW_AOV_NEXT,
    CLI_PREVIEW_AOV_PREV,
    CLI_PREVIEW_SPP_UP,
    CLI_PREVIEW_SPP_DOWN,
    CLI_PREVIEW_RESET,
    CLI_PREVIEW_SAVE,
    CLI_PREVIEW_QUIT,
    CLI_PREVIEW_ORBIT_LEFT,
    CLI_PREVIEW_ORBIT_RIGHT,
    CLI_PREVIEW_ORBIT_UP,
    CLI_PREVIEW_ORBIT_DOWN,
    CLI_PREVIEW_ZOOM_IN,
    CLI_PREVIEW_ZOOM_OUT,
    CLI_PREVIEW_FILTER_NEXT
} cli_preview_cmd;

typedef struct cli_preview_key {
    cli_preview_cmd cmd;    /* never CLI_PREVIEW_NONE */
    bool immediate;         /* '!': after the next frame, not after the finish */
} cli_preview_key;

typedef struct cli_preview_args {
    const char *scene;
    const char *output;     /* -o (non-empty), or NULL */
    const char *screenshot; /* non-empty, or NULL */
    int spp;                /* target, 1..UVT_RENDER_MAX_SPP, default 16 */
    int threads;            /* 0..4096, 0 = one per core (default) */
    int width, height;      /* --size, or 0 x 0: the scene camera's */
    int frames;             /* --frames 1..1000000, or 0 */
    int resize_w, resize_h; /* --resize, or 0 x 0 */
    uvt_aov aov;            /* default UVT_AOV_COLOR */
    bool until_done;        /* also set by --screenshot without --frames */
    bool verbose;
    cli_preview_key *keys;  /* n_keys of them (owned; cli_preview_args_free) */
    int n_keys;
} cli_preview_args;

int cli_preview_parse(int argc, char **argv, cli_preview_args *args);

/* Frees args->keys (NULL is fine) and sets it to NULL. */
void cli_preview_args_free(cli_preview_args *args);

/* The command of a key typed as the character ch ('N', 'a', '+', ...;
 * they follow the keyboard layout), or CLI_PREVIEW_NONE. 'a' is the next
 * AOV, 'A' the previous. */
cli_preview_cmd cli_preview_char_command(unsigned int ch);

/* The subcommands. argv[0] is the subcommand's first argument (after its
 * name). Each returns a CLI_EXIT_* code. */
int cli_render_main(int argc, char **argv);
int cli_warp_main(int argc, char **argv);
int cli_assemble_main(int argc, char **argv);
int cli_explain_main(int argc, char **argv);

/* ---- Signals (cli/signals.c) --------------------------------------------
 * cli_install_handlers: SIGINT, SIGTERM and SIGHUP set the flag that
 * cli_interrupted() reads and cli_cancelled (a uvt_render_options.cancelled
 * callback; its argument is unused) hands to the renderer (a
 * second one exits 1 at once); SIGXFSZ is ignored. False when sigaction
 * fails. cli_save and cli_save_check are uvt_image_save and
 * uvt_image_save_check with those three signals blocked, so none can end
 * the process while a temporary output file exists. */
bool cli_install_handlers(void);
bool cli_interrupted(void);
bool cli_cancelled(void *unused);
uvt_status cli_save(const char *path, const uvt_image *img, unsigned flags, uvt_diag *diag);
uvt_status cli_save_check(const char *path, int width, int height, int channels, uvt_diag *diag);

/* "double" or "float" and the image backend, for --version and `info`. */
const char *cli_backend_name(void);

#endif
