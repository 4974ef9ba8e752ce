// tests/bench/bench_mip.cpp - filtered texture lookups (issue 9): MIP pyramid
// build time per megatexel, lookups per second for bilinear, trilinear and
// EWA on random and coherent lookups with realistic footprints, and
// OpenImageIO's TextureSystem in the same run on the same lookups with the
// same derivatives (its trilinear and anisotropic modes on a tiled MIP file
// made by its own make_texture, the library behind `maketx`), with the
// difference from uvtrace's results.
//
// Lookup sets, on a 1024 x 1024 RGB float texture (the smooth random texture
// of bench_peers), repeat wrap:
//   random:   (u, v) uniform in [0, 1)^2; footprint major axis 2^U(-1, 6)
//             texels (0.5 .. 64), axis ratio 2^U(0, 3) (1 .. 8), any angle.
//   floor:    a 512 x 256 view of a floor to the horizon, scanline order
//             (coherent): u, v and their derivatives from the perspective
//             map, major axis up to 32768 texels at the horizon, anisotropy
//             up to 32 (of the ray differentials a renderer would give).
//   isotropic: random (u, v), axis-aligned round footprints 2^U(0, 6)
//             texels: where trilinear filters agree best.
// Conventions matched for OIIO: t = 1 - v, so dt = -dv; texel centres at
// (i + 0.5) / W in both.
//
// Usage: bench_mip [--quick] [--dir CSVDIR]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "common.h"

#ifdef BENCH_HAVE_OIIO
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>
#endif

static FILE *csv;
static std::string outdir = "build/bench";

struct lookup {
    uvt_vec2 uv;
    uvt_footprint fp;
};

template <class F> static bench_stats rate(F &&run, double count)
{
    double v[16];
    int reps = bench_reps();
    run(); // warm-up
    for (int i = 0; i < reps; i++) {
        double t0 = bench_now();
        run();
        v[i] = count / (bench_now() - t0) * 1e-6;
    }
    return bench_stats_of(v, reps);
}

static void fill_texture(uvt_image *img)
{
    bench_rng g;
    g.s = 0x0110;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++)
            for (int c = 0; c < 3; c++)
                img->data[(size_t(y) * img->width + x) * 3 + c] =
                    (float)(0.5 + 0.25 * std::sin(0.05 * x + c) * std::cos(0.031 * y) + 0.2 * bench_rng_unit(&g));
}

static std::vector<lookup> make_random(size_t n, int W, int H, bool isotropic)
{
    std::vector<lookup> v(n);
    bench_rng g;
    g.s = isotropic ? 0x150 : 0x9a9;
    for (size_t i = 0; i < n; i++) {
        double major = std::exp2(isotropic ? bench_rng_range(&g, 0, 6) : bench_rng_range(&g, -1, 6));
        double minor = isotropic ? major : major / std::exp2(bench_rng_range(&g, 0, 3));
        double t = isotropic ? 0 : bench_rng_range(&g, 0, 6.283185307179586);
        double ax = major * std::cos(t), ay = major * std::sin(t), bx = -minor * std::sin(t), by = minor * std::cos(t);
        v[i].uv = uvt_v2((uvt_real)bench_rng_unit(&g), (uvt_real)bench_rng_unit(&g));
        // texels (x right, y down) -> (u, v) units: du = x / W, dv = -y / H
        v[i].fp.duv_dx = uvt_v2((uvt_real)(ax / W), (uvt_real)(-ay / H));
        v[i].fp.duv_dy = uvt_v2((uvt_real)(bx / W), (uvt_real)(-by / H));
    }
    return v;
}

// A camera at height 1 over the plane, looking at the horizon, focal length
// f = 512 pixels; row r = 1 .. 256 below the horizon sees the ground at
// distance z = f / r, lateral X = xc / r (xc = pixel column from the
// centre); (u, v) = (X, z) / 16 (the texture repeats every 16 units).
static std::vector<lookup> make_floor(int reps_x)
{
    const int Wimg = 512, Himg = 256;
    const double f = 512, s = 1.0 / 16;
    std::vector<lookup> v;
    v.reserve(size_t(Wimg) * Himg * reps_x);
    for (int k = 0; k < reps_x; k++)
        for (int py = 0; py < Himg; py++)
            for (int px = 0; px < Wimg; px++) {
                double r = py + 0.5, xc = px + 0.5 - Wimg / 2.0;
                lookup l;
                l.uv = uvt_v2((uvt_real)(xc / r * s + 0.37 * k), (uvt_real)(f / r * s));
                l.fp.duv_dx = uvt_v2((uvt_real)(s / r), 0);
                l.fp.duv_dy = uvt_v2((uvt_real)(-xc * s / (r * r)), (uvt_real)(-f * s / (r * r)));
                v.push_back(l);
            }
    return v;
}

static void csv_row(const char *system, const char *filter, const char *set, size_t n, bench_stats st,
                    double maxd, double meand)
{
    fprintf(csv, "%s,%s,%s,%s,%zu,%.4f,%.4f,%.4f,%.3g,%.3g\n", UVT_REAL_NAME, system, filter, set, n, st.median,
            st.min, st.max, maxd, meand);
    printf("  %-8s %-10s %-10s %8.3f M/s [%.3f %.3f]", system, filter, set, st.median, st.min, st.max);
    if (maxd >= 0) printf("   vs uvtrace: max %.3g mean %.3g", maxd, meand);
    printf("\n");
}

static double cdiff(const float *a, const float *b)
{
    return std::fmax(std::fabs((double)a[0] - b[0]), std::fmax(std::fabs((double)a[1] - b[1]), std::fabs((double)a[2] - b[2])));
}

static void bench_build(void)
{
    static const int sizes[][2] = { { 1024, 1024 }, { 2048, 2048 }, { 1000, 600 } };
    printf("\nMIP pyramid build (uvt_mipmap_build), RGB float, one thread: megatexels of the base per second\n");
    for (auto &sz : sizes) {
        if (bench_quick && sz[0] == 2048) continue;
        uvt_image img;
        if (uvt_image_new(&img, sz[0], sz[1], 3)) return;
        fill_texture(&img);
        double mt = (double)sz[0] * sz[1] * 1e-6;
        size_t texels = 0;
        bench_stats st = rate(
            [&] {
                uvt_mipmap m;
                if (uvt_mipmap_build(&m, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT) == UVT_OK) {
                    texels = uvt_mipmap_texels(&m);
                    bench_sink += m.levels[m.n_levels - 1].data[0];
                }
                uvt_mipmap_free(&m);
            },
            mt * 1e6);
        printf("  %dx%d: %.2f Mtexel/s [%.2f %.2f], %.1f ms per megatexel, %d levels, memory %.4f x base\n", sz[0],
               sz[1], st.median, st.min, st.max, 1e3 / st.median, 1 + (int)std::log2(sz[0] > sz[1] ? sz[0] : sz[1]),
               (double)texels / ((double)sz[0] * sz[1]));
        char set[32];
        snprintf(set, sizeof set, "%dx%d", sz[0], sz[1]);
        fprintf(csv, "%s,uvtrace,build,%s,%zu,%.4f,%.4f,%.4f,%.3g,%.3g\n", UVT_REAL_NAME, set, (size_t)(mt * 1e6),
                st.median, st.min, st.max, (double)texels / ((double)sz[0] * sz[1]), -1.0);
        uvt_image_free(&img);
    }
}

int main(int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) bench_quick = 1;
        else if (!strcmp(argv[i], "--dir") && i + 1 < argc) outdir = argv[++i];
    }
    std::string p = outdir + "/mip_" + UVT_REAL_NAME + ".csv";
    csv = fopen(p.c_str(), "w");
    if (!csv) {
        perror(p.c_str());
        return 1;
    }
    fprintf(csv, "precision,system,filter,set,n,median,min,max,max_diff,mean_diff\n");
    printf("Filtered lookups, uvt_real = %s: millions per second, one thread (median [min max] of %d)\n",
           UVT_REAL_NAME, bench_reps());
    bench_build();

    const int W = 1024, H = 1024;
    uvt_image img;
    if (uvt_image_new(&img, W, H, 3)) return 1;
    fill_texture(&img);
    uvt_mipmap mip;
    if (uvt_mipmap_build(&mip, &img, UVT_WRAP_REPEAT, UVT_WRAP_REPEAT)) return 1;

    size_t n = bench_quick ? 100000 : 1000000;
    std::vector<lookup> sets[3] = { make_random(n, W, H, false), make_floor(bench_quick ? 1 : 8),
                                    make_random(n, W, H, true) };
    const char *set_name[3] = { "random", "floor", "isotropic" };
    const uvt_filter filters[3] = { UVT_FILTER_BILINEAR, UVT_FILTER_TRILINEAR, UVT_FILTER_EWA };

#ifdef BENCH_HAVE_OIIO
    using namespace OIIO;
    std::string path = outdir + "/mip_texture.tx";
    {
        ImageSpec spec(W, H, 3, TypeDesc::FLOAT);
        ImageBuf src(spec, img.data);
        ImageSpec config;
        config.attribute("wrapmodes", "periodic");
        config.attribute("tile_width", 64);
        config.attribute("tile_height", 64);
        double t0 = bench_now();
        if (!ImageBufAlgo::make_texture(ImageBufAlgo::MakeTxTexture, src, path, config)) {
            printf("openimageio: make_texture failed: %s\n", OIIO::geterror().c_str());
            return 1;
        }
        printf("  OIIO make_texture (box pyramid, tiled, written to a file): %.1f ms per megatexel\n",
               (bench_now() - t0) * 1e3 / (W * H * 1e-6));
    }
    TextureSystem *ts = TextureSystem::create(false);
    ts->attribute("max_memory_MB", 1024.0f);
    TextureSystem::TextureHandle *th = ts->get_texture_handle(ustring(path));
    // OIIO's own pyramid as a uvt_mipmap: separates the lookup from the
    // pyramid filter in the comparison.
    uvt_mipmap omip;
    memset(&omip, 0, sizeof omip);
    {
        auto in = ImageInput::open(path);
        int nl = 0;
        while (in && in->seek_subimage(0, nl)) nl++;
        omip.n_levels = nl;
        omip.levels = (uvt_image *)calloc((size_t)nl, sizeof(uvt_image));
        omip.wrap_u = omip.wrap_v = UVT_WRAP_REPEAT;
        for (int l = 0; l < nl; l++) {
            in->seek_subimage(0, l);
            const ImageSpec &s = in->spec();
            uvt_image_new(&omip.levels[l], s.width, s.height, 3);
            in->read_image(0, l, 0, 3, TypeDesc::FLOAT, omip.levels[l].data);
        }
    }
#endif

    for (int si = 0; si < 3; si++) {
        std::vector<lookup> &L = sets[si];
        size_t m = L.size();
        printf("\nlookups: %s (%zu)\n", set_name[si], m);
        std::vector<float> ures[3];
        double base_rate = 0;
        for (int fi = 0; fi < 3; fi++) {
            uvt_sampler s;
            memset(&s, 0, sizeof s);
            s.filter = filters[fi];
            s.wrap_u = s.wrap_v = UVT_WRAP_REPEAT;
            bench_progress("uvtrace %s, %s", uvt_filter_name(s.filter), set_name[si]);
            bench_stats st = rate(
                [&] {
                    double acc = 0;
                    for (size_t i = 0; i < m; i++) acc += (double)uvt_mipmap_sample(&mip, s, L[i].uv, L[i].fp, NULL).g;
                    bench_sink += acc;
                },
                (double)m);
            ures[fi].resize(3 * m);
            for (size_t i = 0; i < m; i++) {
                uvt_color c = uvt_mipmap_sample(&mip, s, L[i].uv, L[i].fp, NULL);
                ures[fi][3 * i] = c.r, ures[fi][3 * i + 1] = c.g, ures[fi][3 * i + 2] = c.b;
            }
            csv_row("uvtrace", uvt_filter_name(s.filter), set_name[si], m, st, -1, -1);
            if (fi == 0) base_rate = st.median;
            else printf("           cost: %.2f x a bilinear lookup\n", base_rate / st.median);
        }
#ifdef BENCH_HAVE_OIIO
        static const char *oname[3] = { "bilinear", "trilinear", "aniso" };
        for (int fi = 0; fi < 3; fi++) {
            TextureOpt opt;
            opt.interpmode = TextureOpt::InterpBilinear;
            opt.mipmode = fi == 0 ? TextureOpt::MipModeNoMIP : fi == 1 ? TextureOpt::MipModeTrilinear
                                                                       : TextureOpt::MipModeAniso;
            opt.anisotropic = UVT_DEFAULT_ANISOTROPY;
            opt.swrap = opt.twrap = TextureOpt::WrapPeriodic;
            TextureSystem::Perthread *pt = ts->get_perthread_info();
            auto look = [&](size_t i, float *res) {
                const lookup &q = L[i];
                ts->texture(th, pt, opt, (float)q.uv.x, 1.0f - (float)q.uv.y, (float)q.fp.duv_dx.x,
                            -(float)q.fp.duv_dx.y, (float)q.fp.duv_dy.x, -(float)q.fp.duv_dy.y, 3, res);
            };
            bench_progress("OIIO %s, %s", oname[fi], set_name[si]);
            bench_stats st = rate(
                [&] {
                    double acc = 0;
                    float res[3];
                    for (size_t i = 0; i < m; i++) {
                        look(i, res);
                        acc += (double)res[1];
                    }
                    bench_sink += acc;
                },
                (double)m);
            double maxd = 0, sumd = 0;
            for (size_t i = 0; i < m; i++) {
                float res[3];
                look(i, res);
                double d = cdiff(res, &ures[fi][3 * i]);
                if (d > maxd) maxd = d;
                sumd += d;
            }
            csv_row("oiio", oname[fi], set_name[si], m, st, maxd, sumd / (double)m);
            if (fi == 1) {
                // uvtrace's trilinear lookup on OIIO's own (box) pyramid
                uvt_sampler s;
                memset(&s, 0, sizeof s);
                s.filter = UVT_FILTER_TRILINEAR;
                s.wrap_u = s.wrap_v = UVT_WRAP_REPEAT;
                double md = 0, sd = 0;
                for (size_t i = 0; i < m; i++) {
                    float res[3], u3[3];
                    look(i, res);
                    uvt_color c = uvt_mipmap_sample(&omip, s, L[i].uv, L[i].fp, NULL);
                    u3[0] = c.r, u3[1] = c.g, u3[2] = c.b;
                    double d = cdiff(res, u3);
                    if (d > md) md = d;
                    sd += d;
                }
                printf("           OIIO trilinear vs uvtrace trilinear on OIIO's pyramid: max %.3g mean %.3g\n", md,
                       sd / (double)m);
                fprintf(csv, "%s,oiio,trilinear-same-pyramid,%s,%zu,0,0,0,%.3g,%.3g\n", UVT_REAL_NAME, set_name[si],
                        m, md, sd / (double)m);
            }
        }
#endif
    }
#ifdef BENCH_HAVE_OIIO
    uvt_mipmap_free(&omip);
    TextureSystem::destroy(ts);
#endif
    uvt_mipmap_free(&mip);
    uvt_image_free(&img);
    fclose(csv);
    return 0;
}
