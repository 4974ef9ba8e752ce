/* uvtrace.c - the uvtrace command: `render` traces a scene file to an image
 * (or one piece of it), `assemble` joins the pieces (cli/assemble_cmd.c),
 * `explain` prints one pixel's way through the inverse map
 * (cli/explain_cmd.c), `warp` applies the chapter's inverse-mapping warp to
 * an image, `preview` shows a scene in a window (cli/preview.c), `info`
 * tells how the library was built.
 *
 *   uvtrace render examples/scenes/demo.scene -o demo.png
 *   uvtrace warp in.png out.png --affine 1 0.3 0 0 1 0
 *
 * Exit status: 0 done, 1 the work failed, 2 the command line is wrong.
 */
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "preview.h"

static const char main_help[] =
    "usage: uvtrace COMMAND [ARGS...]\n"
    "\n"
    "Ray-traced texture mapping (uvtrace " UVT_VERSION_STRING ").\n"
    "\n"
    "commands:\n"
    "  render SCENE -o OUT [options]   trace a scene file to an image\n"
    "  warp IN OUT TRANSFORM [options] warp an image by inverse mapping\n"
    "  preview SCENE [options]         the scene in a window, refined progressively\n"
    "  explain SCENE --pixel X Y       one pixel through the inverse map, every number\n"
    "  assemble -o OUT PIECE...        join pieces of 'render --tile K/N' into OUT\n"
    "  info                            precision, image backend, version\n"
    "\n"
    "options:\n"
    "  -h, --help      this text; 'uvtrace COMMAND --help' for a command's options\n"
    "  -V, --version   version, precision and image backend\n"
    "\n"
    "exit status: 0 success, 1 the work failed, 2 usage error\n";

const char *cli_backend_name(void)
{
    return uvt_imageio_backend();
}

static void print_version(void)
{
    printf("uvtrace %s (library %s), uvt_real = %s, images: %s\n", UVT_VERSION_STRING,
           uvt_version(), uvt_real_size() == 4 ? "float" : "double", cli_backend_name());
}

static int info_main(int argc, char **argv)
{
    if (argc > 0) {
        if (strcmp(argv[0], "-h") == 0 || strcmp(argv[0], "--help") == 0) {
            fputs("usage: uvtrace info\n\nPrints the version, the precision of uvt_real and "
                  "the image backend,\nand which code the BVH's box and triangle-packet tests run (avx2, sse2 or portable;\n"
                  "UVT_SIMD=sse2 in the environment takes the baseline instead of avx2).\n", stdout);
            return CLI_EXIT_OK;
        }
        return cli_usage("info", "unexpected argument '%s'", argv[0]);
    }
    printf("version:    %s (header %s)\n", uvt_version(), UVT_VERSION_STRING);
    printf("precision:  uvt_real = %s (%d bytes, epsilon %.3g)\n",
           uvt_real_size() == 4 ? "float" : "double", uvt_real_size(), (double)UVT_REAL_EPSILON);
    printf("images:     %s\n", cli_backend_name());
    printf("bvh:        %s, box and packet tests %s\n", strcmp(uvt_bvh_simd(), "avx2") == 0 ? "8-wide" : "4-wide",
           uvt_bvh_simd());
    if (uvt_real_size() != (int)sizeof(uvt_real))
        printf("warning:    this program was compiled for a %d-byte uvt_real\n",
               (int)sizeof(uvt_real));
    return CLI_EXIT_OK;
}

int main(int argc, char **argv)
{
    const char *cmd;

    if (argc < 2) return cli_usage(NULL, "no command given (render, warp, preview, explain, assemble or info)");
    cmd = argv[1];
    if (strcmp(cmd, "-h") == 0 || strcmp(cmd, "--help") == 0 || strcmp(cmd, "help") == 0) {
        fputs(main_help, stdout);
        return CLI_EXIT_OK;
    }
    if (strcmp(cmd, "-V") == 0 || strcmp(cmd, "--version") == 0) {
        print_version();
        return CLI_EXIT_OK;
    }
    if (strcmp(cmd, "render") == 0) return cli_render_main(argc - 2, argv + 2);
    if (strcmp(cmd, "warp") == 0) return cli_warp_main(argc - 2, argv + 2);
    if (strcmp(cmd, "info") == 0) return info_main(argc - 2, argv + 2);
    if (strcmp(cmd, "explain") == 0) return cli_explain_main(argc - 2, argv + 2);
    if (strcmp(cmd, "assemble") == 0) return cli_assemble_main(argc - 2, argv + 2);
    if (strcmp(cmd, "preview") == 0) return uvt_cli_preview(argc - 1, argv + 1);
    if (cmd[0] == '-') return cli_usage(NULL, "unknown option '%s'", cmd);
    return cli_usage(NULL, "unknown command '%s' (render, warp, preview, explain, assemble or info)", cmd);
}
