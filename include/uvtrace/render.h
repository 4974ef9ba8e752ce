/* uvtrace/render.h - the whole pipeline for a scene:
 *
 *   pixel -> ray -> hit -> (u, v) -> texel -> colour
 *   camera   BVH    uvt_intersection    uvt_image_sample, Lambert + Blinn-Phong
 *
 * A uvt_renderer is built once from a uvt_scene (it checks the scene's
 * indices and builds a bounding volume hierarchy over every triangle and quad)
 * and then renders any number of images, from any camera, on any number of
 * threads. The scene is borrowed, not copied: it must outlive the renderer and
 * must not change while the renderer exists, with one exception: the
 * materials' colours and samplers are read at render time, so they may be
 * changed between two renders (never during one); the preview window's
 * filter and wrap keys do exactly that (a change to a trilinear or EWA
 * filter, or to the wrap modes of one, needs uvt_renderer_update_textures
 * before the next render: see FILTERED TEXTURES).
 *
 * THE CAMERA, the first step (pixel -> ray), has its own header, camera.h:
 * uvt_camera_ray and uvt_camera_ray_differential, the formula, worked
 * numbers and the fallbacks for degenerate cameras.
 *
 * ORDER OF HITS. uvt_renderer_intersect returns the hit with the smallest t
 * in the open interval (tmin, tmax). Primitives are numbered globally:
 * spheres first (0 .. n_spheres - 1, in scene order), then the faces of
 * mesh 0, mesh 1, ... in file order. When two primitives report exactly the
 * same t (a ray through an edge shared by two faces), the smaller global
 * number wins, so a sphere wins over a face. The BVH returns bit for bit the
 * hit a brute-force loop over all primitives with this rule would return
 * (tests/test_bvh.c checks it on ~10^5 rays, many through shared
 * edges and vertices).
 *
 * FILTERED TEXTURES. A material whose sampler's filter is
 * UVT_FILTER_TRILINEAR or UVT_FILTER_EWA is sampled through a MIP pyramid
 * (mip.h) over the footprint of the sample (footprint.h): each camera ray
 * carries its differentials (uvt_camera_ray_differential, camera.h), scaled
 * by the size of the sample's stratum, 1 / gx across and 1 / gy down (see
 * uvt_render_options: 1 at 1 spp, 1/2 at 4 spp, 1/8 at 64 spp), so the
 * filter shrinks as the sample count grows and a filtered render converges
 * to the supersampled bilinear one. The pyramids are built by
 * uvt_renderer_new, one for each texture and pair of wrap modes that some
 * filtered material uses, and by uvt_renderer_update_textures for materials
 * changed later; never during a render, so renders stay read-only and
 * bit-identical for any thread count. A filtered material whose pyramid is
 * missing samples bilinearly in uvt_renderer_shade_ray and
 * uvt_render_pixel, and makes uvt_render fail with UVT_ERR_ARG. Memory: about 4/3 of the texture
 * per pyramid. Nearest and bilinear materials ignore the differentials and
 * render exactly as before.
 */
#ifndef UVTRACE_RENDER_H
#define UVTRACE_RENDER_H

#include "camera.h"
#include "scene.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

/* What a render writes into each pixel ("arbitrary output variable").
 *   UVT_AOV_COLOR        linear RGB, shaded (see uvt_render below).
 *   UVT_AOV_UV           (u, v, 0) of the hit: values in [0, 1] are kept as
 *                        they are, others are reduced to u - floor(u), so a
 *                        tiled texture (u up to 4, say) still shows its
 *                        repeats; background 0.
 *   UVT_AOV_NORMAL       0.5 + 0.5 n for the shading normal n as stored (not
 *                        flipped toward the viewer, so back faces show their
 *                        orientation): <0 0 1> -> (0.5, 0.5, 1); background 0.
 *   UVT_AOV_DEPTH        the distance from the eye along the ray, in scene
 *                        units, in all three channels; background 0.
 *   UVT_AOV_BARYCENTRIC  (s, t, w) on triangles, (alpha, beta, 0) on quads,
 *                        0 on spheres and the background.
 *   UVT_AOV_LOD          the MIP level the texture lookup used, in all three
 *                        channels, as a continuous value: 0 is the full
 *                        resolution texture, 1 half of it, 2.5 halfway
 *                        between the quarter and the eighth; 0 for nearest
 *                        and bilinear materials, untextured surfaces and the
 *                        background. (uvtrace render writes it colour-coded
 *                        into 8-bit files, one colour per level: see
 *                        cli/render_cmd.c.)
 * With several samples per pixel every AOV is the mean over the samples
 * (a miss counts as the background colour for COLOR, as 0 otherwise), so an
 * edge pixel of the depth AOV is the mean depth, not any one surface's.
 * COVERAGE, for every AOV: with uvt_render_options.coverage set, the image
 * gets a fourth channel, alpha = the fraction of the pixel's samples whose
 * ray hit a surface (0 for the background, 1 inside a surface, 3/4 at a
 * silhouette where one of 4 samples misses). It is what tells a miss from
 * a hit that has the same value: a hit at (u, v) = (0, 0) in the uv AOV, a
 * normal of <-1 -1 -1>, a sphere's barycentric 0, a lod of 0. The other
 * channels do not change. Per AOV: uv, normal, depth, barycentric, lod:
 * alpha 0 marks the misses, whose value 0 is also a possible hit value;
 * color: the alpha is the same fraction, but a miss already has its own
 * value (the background), and an edge pixel's colour is the mean of the
 * surface's and the background's, not a colour to composite with that
 * alpha. uvtrace render writes the alpha into the files that have one (PNG,
 * EXR, TIFF) for every AOV but color, whose files stay opaque RGB; PPM and
 * PFM have no alpha channel, so there it is never written. */
typedef enum uvt_aov {
    UVT_AOV_COLOR,
    UVT_AOV_UV,
    UVT_AOV_NORMAL,
    UVT_AOV_DEPTH,
    UVT_AOV_BARYCENTRIC,
    UVT_AOV_LOD
} uvt_aov;

/* "color", "uv", "normal", "depth", "barycentric", "lod"; "unknown" for any other
 * value. Static storage. */
const char *uvt_aov_name(uvt_aov aov);

/* The inverse of uvt_aov_name (exact, lower case): "uv" -> UVT_AOV_UV.
 * Returns false and leaves *out alone for an unknown name or NULL. */
bool uvt_aov_parse(const char *name, uvt_aov *out);

/* How to render. Initialize with uvt_render_options_init, then change fields.
 *   spp        samples per pixel, 1 .. UVT_RENDER_MAX_SPP. spp = 1 traces the
 *              pixel centre (i + 0.5, j + 0.5) exactly. spp = N > 1 splits the
 *              pixel into gx x gy strata, gx = ceil(sqrt N), gy = ceil(N / gx)
 *              (4 -> 2 x 2, 9 -> 3 x 3, 2 -> 2 x 1, 5 -> 3 x 2), sample k in
 *              stratum (k mod gx, k div gx), jittered within it by a hash
 *              (splitmix64) of (pixel x, pixel y, k): the image depends on
 *              nothing else, so it is bit-identical for any thread count and
 *              tile order.
 *   threads    worker threads; 0 = one per online core
 *              (sysconf(_SC_NPROCESSORS_ONLN)). 1 renders in the calling
 *              thread only.
 *   aov        what to write, see uvt_aov.
 *   progress   if not NULL, called after each finished 32 x 32 tile with the
 *              number of tiles done so far and the total. It is called FROM
 *              THE WORKER THREADS, one call at a time (under a mutex), with
 *              done_tiles increasing by one per call; keep it short.
 *   cancelled  if not NULL, called before each tile with cancel_user; once
 *              it returns true no new tile is started (tiles in flight
 *              finish) and uvt_render returns UVT_ERR_CANCELLED. Like
 *              progress it is called FROM THE WORKER THREADS, one call at a
 *              time under the same mutex as progress, so the two may share
 *              state without a lock of their own (stopping after N tiles
 *              needs no atomics). A flag set by ANOTHER thread must be read
 *              here under that thread's lock or as an atomic: a plain or
 *              volatile int written by one thread and read by another is a
 *              data race in C11 (tests/tsan.sh cancels a render from a
 *              second thread this way, under ThreadSanitizer).
 *   region     a window of the image to render, in pixels, half-open:
 *              {x0, y0, x1, y1} is the columns x0 .. x1 - 1 and the rows
 *              y0 .. y1 - 1 of the camera's width x height image, with
 *              0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height. The output
 *              image is then (x1 - x0) x (y1 - y0) pixels and its pixel
 *              (i, j) is pixel (x0 + i, y0 + j) of the full image, bit for
 *              bit: a sample depends only on the full image's pixel and the
 *              sample index, so windows that cover the image assemble into
 *              exactly the full render. {0, 0, 0, 0} (the default) means the
 *              whole image. Worked: a 100 x 50 camera with region
 *              {32, 16, 64, 50} gives a 32 x 34 image whose pixel (0, 0) is
 *              full pixel (32, 16). The tiles (and the progress counts)
 *              are those of the window, starting at its top-left corner.
 *   coverage   0 (the default): the image has 3 channels, the AOV. Non-zero:
 *              4 channels, the AOV and the coverage alpha described above
 *              (k / spp for k of spp samples hitting). */
typedef struct uvt_render_options {
    int spp;
    int threads;
    uvt_aov aov;
    void (*progress)(void *user, int done_tiles, int total_tiles);
    void *progress_user;
    bool (*cancelled)(void *cancel_user);
    void *cancel_user;
    int region[4];
    int coverage;
} uvt_render_options;

#define UVT_RENDER_MAX_SPP 65536
#define UVT_RENDER_TILE 32 /* tiles are UVT_RENDER_TILE pixels square */

/* spp 1, threads 0, aov UVT_AOV_COLOR, no progress, no cancelled, region
 * {0, 0, 0, 0} (the whole image), coverage 0 (3 channels). */
void uvt_render_options_init(uvt_render_options *opt);

/* Build statistics of the bounding volume hierarchy: a binned-SAH binary
 * tree collapsed into nodes of 4 children, 112 bytes each in both
 * precisions (six rows of four float planes, the children's boxes rounded
 * outward so they still bound their faces exactly, and four child words).
 * A leaf holds 1 to 16 faces (at most 8 as built). bytes counts everything
 * the traversal reads: the nodes, and per face its corners copied in leaf
 * order (9 uvt_reals for a triangle, 12 for a quad), a 4-byte offset into
 * them and its 4-byte global number, plus one size_t per mesh. Spot (5856
 * triangles): 859 nodes, 1736 leaves, 60.4 bytes per face in the float
 * build, 96.4 in the double build. */
typedef struct uvt_bvh_stats {
    size_t primitives;    /* triangles and quads in the BVH */
    size_t spheres;       /* spheres, tested outside the BVH */
    size_t nodes;         /* wide nodes, 8-wide on the avx2 path, else 4-wide (1 for one leaf alone) */
    size_t leaves;        /* nodes <= leaves <= 7 (avx2) or 3 nodes + 1 */
    int max_depth;        /* of the wide nodes, root = 0 */
    size_t bytes;         /* memory of nodes, references and face copies */
    double build_seconds; /* wall-clock time of the BVH build */
} uvt_bvh_stats;

typedef struct uvt_renderer uvt_renderer;

/* Checks the scene and builds the BVH over all faces of all meshes (binned
 * surface area heuristic, Wald 2007). Subtrees of 4096 faces or more are
 * built on threads of their own (one per online core); the tree is the same,
 * byte for byte, whatever the number of threads. On success *out is a new renderer
 * (free with uvt_renderer_free); on failure *out is NULL and:
 *   UVT_ERR_ARG    scene or out NULL; a face with n not 3 or 4; a position,
 *                  uv or normal index out of range (vt[0] = -1 or vn[0] = -1
 *                  means "none"; otherwise all n entries must be valid); a
 *                  position used by a face that is not finite; a sphere with
 *                  a non-finite centre or a radius not > 0; a material index
 *                  other than -1 or 0 .. n_materials - 1; a material's
 *                  texture other than -1 or a valid index; a texture that a
 *                  material uses but that has no pixels (as after
 *                  UVT_SCENE_NO_FILES).
 *   UVT_ERR_LIMIT  more than 2^32 - 2 spheres and faces together, or more
 *                  than 2^27 faces (the reach of a BVH leaf's face index).
 *   UVT_ERR_NOMEM  an allocation failed.
 * Material -1 means uvt_material_default() (scene.h: grey 0.8, untextured,
 * no specular).
 * The scene is borrowed: it must outlive the renderer and stay unchanged. */
uvt_status uvt_renderer_new(const uvt_scene *scene, uvt_renderer **out);

/* uvt_renderer_new, and on failure diag (if not NULL) says which object,
 * face, index or material is wrong, objects counted from 0, e.g.
 *   "uvt_renderer_new: mesh 0, face 3: uv index of corner 1 is 9, not in 0 .. 3"
 *   "uvt_renderer_new: sphere 2: material 7 does not exist (the scene has 2;
 *    -1 is the default)".
 * A separate name (not a third parameter) so that the many two-argument
 * calls stay as they are; out-of-memory failures leave diag unfilled. */
uvt_status uvt_renderer_new_diag(const uvt_scene *scene, uvt_renderer **out, uvt_diag *diag);

/* Frees the renderer (not the scene); NULL is a no-op. */
void uvt_renderer_free(uvt_renderer *r);

/* Builds the MIP pyramids that the scene's materials now ask for and the
 * renderer does not have yet (a material switched to trilinear or EWA, or
 * to other wrap modes, after uvt_renderer_new); pyramids already built are
 * kept, so switching back and forth costs nothing more. Call it between
 * renders, never while a render (or any query) runs on r in another
 * thread. UVT_OK, UVT_ERR_ARG (r NULL) or UVT_ERR_NOMEM (then r is still
 * valid, with the pyramids built so far). */
uvt_status uvt_renderer_update_textures(uvt_renderer *r);

/* Fills *stats; a NULL renderer gives all zeros. */
void uvt_renderer_stats(const uvt_renderer *r, uvt_bvh_stats *stats);

/* Which code the BVH's box tests and triangle-packet tests of a renderer
 * created now run: "avx2" (chosen at run time on x86-64 CPUs with AVX2:
 * the same code compiled with -mavx2, four double lanes per instruction),
 * "sse2" (four boxes, or four float triangles, per instruction; the
 * x86-64 baseline) or "portable" (plain C99: `make SIMD=portable`, or a
 * target without SSE2). The environment variable UVT_SIMD, read when a
 * renderer is created, set to anything but "avx2" (say "sse2") takes the
 * baseline. All give the same hits, bit for bit (`make check-simd`
 * compares them). A static string. */
const char *uvt_bvh_simd(void);

enum { UVT_KIND_SPHERE = 0, UVT_KIND_TRIANGLE = 1, UVT_KIND_QUAD = 2 };

/* The closest hit in the scene, with everything shading needs.
 *   hit             as the primitive's hit test wrote it (ray.h): t, point,
 *                   unit geometric normal, coords.
 *   kind            UVT_KIND_SPHERE, UVT_KIND_TRIANGLE or UVT_KIND_QUAD.
 *   object          sphere index (kind sphere) or mesh index.
 *   face            face index within the mesh (0 for spheres).
 *   primitive       the global number (see ORDER OF HITS above).
 *   uv              texture coordinates: the sphere map (u, v) of
 *                   section 15.1; on a triangle with vt, s u0 + t u1 + w u2
 *                   (section 15.2); on a quad with vt, the bilinear blend of
 *                   its four vt with weights (alpha, beta) (quad.h). A face
 *                   without vt gives the primitive's own coordinates:
 *                   (t, w) on a triangle - so p0 -> (0, 0), p1 -> (1, 0),
 *                   p2 -> (0, 1) - and (alpha, beta) on a quad.
 *   shading_normal  unit; on faces with vn, the same interpolation of the
 *                   vertex normals, normalized; otherwise (and if that
 *                   interpolation is zero) the geometric normal. Neither
 *                   normal is flipped toward the ray.
 *   material        the material index (-1 = default): a mesh face's entry
 *                   in face_materials when it has one, else the object's.
 * Named for the function that fills it, uvt_renderer_intersect (the names
 * ending in _hit are the hit tests: uvt_sphere_hit, uvt_triangle_hit, ...). */
typedef struct uvt_intersection {
    uvt_hit hit;
    int kind;
    size_t object;
    size_t face;
    size_t primitive;
    uvt_vec2 uv;
    uvt_vec3 shading_normal;
    int material;
} uvt_intersection;

/* The closest hit with tmin < t < tmax (see ORDER OF HITS). Writes *out
 * (which may be NULL) only when it returns true. A ray whose direction is
 * zero or not finite, or a NaN interval, hits nothing. */
bool uvt_renderer_intersect(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                            uvt_intersection *out);

/* The closest hit without its record: where it is and what was hit.
 *   t          the hit's distance (uvt_intersection.hit.t);
 *   coords     the primitive's coordinates (hit.coords): (s, t, w) on a
 *              triangle, (alpha, beta, 0) on a quad, a sphere's (u, v, 0);
 *   primitive  the global number (ORDER OF HITS; uvt_intersection.primitive).
 * What Embree's rtcIntersect1 returns, for callers that need the record of
 * few of their hits, or none (a distance, a pick, a hit count). */
typedef struct uvt_closest {
    uvt_real t;
    uvt_vec3 coords;
    size_t primitive;
} uvt_closest;

/* The hit uvt_renderer_intersect finds, with the same t, coords and
 * primitive (the same bits), without making its record: no point, unit
 * normal, uv, shading normal or material. Writes *out (which may be NULL)
 * only when it returns true. On Spot's triangles a primary ray costs 612
 * instructions instead of uvt_renderer_intersect's 695 in the float build,
 * 714 instead of 806 in double (callgrind, tests/bench/ray_batch.c, AVX2;
 * 29 % of those rays hit, and the record is made for them only). */
bool uvt_renderer_closest(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                          uvt_closest *out);

/* The record of a hit c found by uvt_renderer_closest(r, ray, tmin, tmax):
 * the primitive's own hit test runs again on that ray and interval, and
 * *out becomes what uvt_renderer_intersect(r, ray, tmin, tmax, out) writes,
 * bit for bit. UVT_OK; UVT_ERR_ARG when r, c or out is NULL, the ray or
 * the interval is one no query hits with, c->primitive is not a
 * primitive of the scene, or that primitive does not report c's t and
 * coords for this ray and interval (c came from another query); *out is
 * then not written. Example (tests/test_bvh.c): a ray from (0.25, 0.5, 1)
 * along -z meets the triangle (0,0,-2) (1,0,-2) (0,1,-2), a mesh's only
 * face and the scene's only primitive, at t = 3 with coords (s, t, w) =
 * (0.25, 0.25, 0.5); its record adds the point (0.25, 0.5, -2), the normal
 * (0, 0, 1) and, the face having no vt, uv = (t, w) = (0.25, 0.5). */
uvt_status uvt_renderer_record(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax,
                               const uvt_closest *c, uvt_intersection *out);

/* Whether anything is hit with tmin < t < tmax; stops at the first hit found.
 * Always equals uvt_renderer_intersect(r, ray, tmin, tmax, NULL). */
bool uvt_renderer_occluded(const uvt_renderer *r, uvt_ray ray, uvt_real tmin, uvt_real tmax);

/* The value of one ray for an AOV, with no sampling: what one sample of
 * uvt_render computes. For UVT_AOV_COLOR:
 *     albedo = material.color x texture(uv)   (sampled with the material's
 *              sampler; the texture's alpha is ignored)
 *     colour = ambient x albedo
 *            + sum over lights L of  visible(L) x L.color / d^2 x
 *                  ( albedo max(0, n . l)
 *                  + specular max(0, n . h)^shininess )    (Blinn-Phong)
 * with l the unit direction to the light, h = normalize(l + view), d the
 * distance to a point light (d = 1 for a directional light, whose l is
 * -normalize(direction)). There is no 1/pi: a white surface facing a light
 * of colour 1 at distance 1 is 1. Surfaces are two-sided: when the ray
 * arrives at the back of the geometric normal, both normals are flipped
 * toward the viewer first. A light on the far side of the (flipped)
 * geometric normal contributes nothing even if an interpolated normal leans
 * toward it, so light never leaks through a surface. visible(L) traces a
 * shadow ray from the hit point moved off the surface along the geometric
 * normal by 128 UVT_REAL_EPSILON (|p|_max + |eye|_max + scene size), which
 * covers the rounding error of the hit point (no self-shadowing "acne"),
 * to the light (t in (0, 1) toward a point light; unbounded for a
 * directional one). A miss gives scene->background. A result component
 * that overflowed to +-inf (ambient 1e30 on a colour of 1e308) saturates
 * to +-UVT_REAL_MAX, a NaN one is written as 0, in every AOV; in the image
 * that uvt_render writes, a value beyond the float range is stored as
 * +-FLT_MAX, so no pixel is ever inf or NaN. */
uvt_vec3 uvt_renderer_shade_ray(const uvt_renderer *r, uvt_ray ray, uvt_aov aov);

/* The same for a ray with differentials (camera.h): trilinear and EWA
 * materials filter over its footprint (footprint.h).
 * uvt_renderer_shade_ray(r, ray, aov) is this with zero differentials, i.e.
 * a footprint of zero, which every filter reads as the base level. NULL rd
 * gives 0. */
uvt_vec3 uvt_renderer_shade_ray_differential(const uvt_renderer *r,
                                             const uvt_ray_differential *rd, uvt_aov aov);

/* Pixel (x, y) (0, 0 = top-left) as uvt_render would write it (the same
 * float values): the mean of opt->spp samples placed as described in
 * uvt_render_options. opt NULL means the defaults; spp is clamped to
 * 1 .. UVT_RENDER_MAX_SPP; threads, progress, cancelled and region are
 * ignored ((x, y) is a pixel of the full image). Named after uvt_render,
 * whose one pixel it is (the functions named uvt_renderer_* query the
 * renderer one ray at a time). */
uvt_vec3 uvt_render_pixel(const uvt_renderer *r, const uvt_camera *camera,
                          const uvt_render_options *opt, int x, int y);

/* Renders camera->width x camera->height pixels (or opt->region's window of
 * them) into *out, which this function allocates (3 channels, linear float RGB, rows top to bottom,
 * and a 4th, the coverage alpha, when opt->coverage is set; free
 * with uvt_image_free). The camera is passed apart from the scene so that a
 * preview can move it without rebuilding the BVH; scene->camera is not used.
 * opt NULL means the defaults. Returns
 *   UVT_OK             *out holds the image;
 *   UVT_ERR_ARG        r, camera or out NULL; width or height < 1; spp not in
 *                      1 .. UVT_RENDER_MAX_SPP; threads < 0; unknown aov; a
 *                      trilinear or EWA material whose pyramid is not built
 *                      (call uvt_renderer_update_textures first); a region
 *                      other than {0, 0, 0, 0} that is empty or not inside
 *                      the image;
 *   UVT_ERR_LIMIT      the image exceeds the limits of image.h;
 *   UVT_ERR_NOMEM      allocation failed;
 *   UVT_ERR_CANCELLED  opt->cancelled returned true.
 * On failure *out is {0, 0, 0, NULL} (when out is not NULL). */
uvt_status uvt_render(const uvt_renderer *r, const uvt_camera *camera,
                      const uvt_render_options *opt, uvt_image *out);

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
