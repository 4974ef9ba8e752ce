/* oiio_module.c - finding and loading the OpenImageIO module
 * (libuvtrace-oiio.so.VERSION, built from imageio_oiio.cpp) the first time
 * a file format needs it, so that a program that reads only PPM/PGM/PFM -
 * or none at all - never maps OpenImageIO and its ~260 libraries (about
 * 0.2 s and 120 MiB at start-up).
 *
 * Where it is looked for, first match wins:
 *   1. $UVT_OIIO_MODULE, when set and not empty: that file and nothing else
 *      (tests point it at a build tree, or at a missing file);
 *   2. beside the shared library libuvtrace.so that holds this code, found
 *      with dladdr(): $(LIBDIR) once installed, the build folder in the
 *      build tree;
 *   3. for the static library, linked into a program: beside the running
 *      program (/proc/self/exe), then in its parent
 *      folder and in ../lib: build/double/uvtrace and the programs in build/double/tests
 *      find build/double, an installed $(BINDIR)/uvtrace finds
 *      $(BINDIR)/../lib;
 *   4. the LIBDIR the library was configured with (UVT_MODULE_LIBDIR).
 * The first candidate that exists is dlopen()ed; if that fails (say,
 * OpenImageIO itself is not installed), its error is the answer and no
 * further candidate is tried. The module stays loaded until the process
 * ends (OpenImageIO keeps threads and static state that do not survive a
 * dlclose).
 */
#define _GNU_SOURCE 1 /* dladdr, Dl_info */

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "imageio_internal.h"

#if defined(UVT_WITH_OIIO) && UVT_WITH_OIIO

#ifndef UVT_MODULE_NAME
#define UVT_MODULE_NAME "libuvtrace-oiio.so"
#endif
#ifndef UVT_MODULE_LIBDIR
#define UVT_MODULE_LIBDIR "/usr/local/lib"
#endif

static pthread_once_t module_once = PTHREAD_ONCE_INIT;
static const uvt__oiio_module *module;
static char module_why[512];

/* "<dir of file>/<rel>" into out; false when file has no '/' or the result
 * does not fit. */
static bool beside(const char *file, const char *rel, char *out, size_t size)
{
    const char *slash = strrchr(file, '/');
    int n;
    if (!slash) return false;
    n = snprintf(out, size, "%.*s/%s", (int)(slash - file), file, rel);
    return n > 0 && (size_t)n < size;
}

/* dlopen()s path; fills module or module_why. RTLD_LAZY, as a program
 * linked with OpenImageIO would be: binding its ~260 libraries' symbols up
 * front (RTLD_NOW) costs some 10 % more; the module itself was linked with
 * -z defs, so every symbol it needs exists. RTLD_LOCAL: nothing of
 * OpenImageIO becomes visible to the rest of the program. */
static void open_module(const char *path)
{
    void *h = dlopen(path, RTLD_LAZY | RTLD_LOCAL);
    const uvt__oiio_module *m;
    if (!h) {
        const char *e = dlerror();
        snprintf(module_why, sizeof module_why, "its module %s could not be loaded (%s)", path,
                 e ? e : "unknown reason");
        return;
    }
    m = (const uvt__oiio_module *)dlsym(h, UVT__OIIO_SYMBOL);
    if (!m || m->abi != UVT__OIIO_ABI) {
        snprintf(module_why, sizeof module_why,
                 "%s is not the module of this uvtrace (%s)", path,
                 m ? "interface version differs" : "no " UVT__OIIO_SYMBOL);
        dlclose(h);
        return;
    }
    module = m;
}

static void load_module(void)
{
    static const char *const rel[] = {UVT_MODULE_NAME, "../" UVT_MODULE_NAME,
                                      "../lib/" UVT_MODULE_NAME};
    /* Not from the environment of a set-user-ID program. */
    const char *env = secure_getenv("UVT_OIIO_MODULE");
    char path[PATH_MAX + 64], exe[PATH_MAX];
    Dl_info info;
    ssize_t n;
    size_t k;

    if (env && env[0]) {
        if (access(env, F_OK) != 0) {
            snprintf(module_why, sizeof module_why,
                     "its module %s (UVT_OIIO_MODULE) does not exist", env);
            return;
        }
        open_module(env);
        return;
    }
    /* For the main program dladdr gives argv[0], which may be anything:
     * only a shared libuvtrace is trusted here, the program is found
     * through /proc below. */
    if (dladdr((const void *)&module_once, &info) && info.dli_fname &&
        strstr(info.dli_fname, "libuvtrace") &&
        beside(info.dli_fname, UVT_MODULE_NAME, path, sizeof path) && access(path, F_OK) == 0) {
        open_module(path);
        return;
    }
    n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = '\0';
        for (k = 0; k < sizeof rel / sizeof rel[0]; k++)
            if (beside(exe, rel[k], path, sizeof path) && access(path, F_OK) == 0) {
                open_module(path);
                return;
            }
    }
    snprintf(path, sizeof path, "%s/%s", UVT_MODULE_LIBDIR, UVT_MODULE_NAME);
    if (access(path, F_OK) == 0) {
        open_module(path);
        return;
    }
    snprintf(module_why, sizeof module_why,
             "its module %s was not found beside libuvtrace, beside the program or in %s",
             UVT_MODULE_NAME, UVT_MODULE_LIBDIR);
}

const uvt__oiio_module *uvt__oiio_get(const char **why)
{
    (void)pthread_once(&module_once, load_module);
    *why = module_why;
    return module;
}

#else

const uvt__oiio_module *uvt__oiio_get(const char **why)
{
    *why = "this build of uvtrace has no OpenImageIO";
    return NULL;
}

#endif
