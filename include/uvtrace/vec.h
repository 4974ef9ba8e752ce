/* uvtrace/vec.h - 2- and 3-vectors of uvt_real, by value, all static inline.
 *
 * Every operation takes and returns plain structs, so expressions read like
 * the mathematics:  uvt_v3_add(o, uvt_v3_scale(d, t))  is  o + t d.
 * Nothing here allocates, fails or prints.
 */
#ifndef UVTRACE_VEC_H
#define UVTRACE_VEC_H

#include <math.h>

#include "base.h"

#ifdef __cplusplus
extern "C" {
#endif
UVT_API_BEGIN

typedef struct uvt_vec2 { uvt_real x, y; } uvt_vec2;
typedef struct uvt_vec3 { uvt_real x, y, z; } uvt_vec3;

/* uvt_sqrt, uvt_abs, ...: the math.h function for uvt_real's precision. */
#if defined(UVT_REAL_FLOAT) && UVT_REAL_FLOAT
#define uvt_sqrt sqrtf
#define uvt_abs fabsf
#define uvt_floor floorf
#define uvt_atan2 atan2f
#define uvt_acos acosf
#define uvt_sin sinf
#define uvt_cos cosf
#define uvt_tan tanf
#define uvt_fma fmaf
#else
#define uvt_sqrt sqrt
#define uvt_abs fabs
#define uvt_floor floor
#define uvt_atan2 atan2
#define uvt_acos acos
#define uvt_sin sin
#define uvt_cos cos
#define uvt_tan tan
#define uvt_fma fma
#endif

static inline uvt_vec2 uvt_v2(uvt_real x, uvt_real y)
{
    uvt_vec2 r;
    r.x = x;
    r.y = y;
    return r;
}

static inline uvt_vec2 uvt_v2_add(uvt_vec2 a, uvt_vec2 b) { return uvt_v2(a.x + b.x, a.y + b.y); }
static inline uvt_vec2 uvt_v2_sub(uvt_vec2 a, uvt_vec2 b) { return uvt_v2(a.x - b.x, a.y - b.y); }
static inline uvt_vec2 uvt_v2_scale(uvt_vec2 a, uvt_real s) { return uvt_v2(a.x * s, a.y * s); }
static inline uvt_real uvt_v2_dot(uvt_vec2 a, uvt_vec2 b) { return a.x * b.x + a.y * b.y; }

/* The 2D cross product (z of the 3D one): <1 0> x <0 1> = 1. Positive when b
 * is counter-clockwise from a. */
static inline uvt_real uvt_v2_cross(uvt_vec2 a, uvt_vec2 b) { return a.x * b.y - a.y * b.x; }

/* a + t (b - a): exact at t = 0 and t = 1, and exact for a == b. */
static inline uvt_vec2 uvt_v2_lerp(uvt_vec2 a, uvt_vec2 b, uvt_real t)
{
    return uvt_v2(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y));
}

static inline uvt_vec3 uvt_v3(uvt_real x, uvt_real y, uvt_real z)
{
    uvt_vec3 r;
    r.x = x;
    r.y = y;
    r.z = z;
    return r;
}

static inline uvt_vec3 uvt_v3_add(uvt_vec3 a, uvt_vec3 b) { return uvt_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline uvt_vec3 uvt_v3_sub(uvt_vec3 a, uvt_vec3 b) { return uvt_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline uvt_vec3 uvt_v3_mul(uvt_vec3 a, uvt_vec3 b) { return uvt_v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline uvt_vec3 uvt_v3_scale(uvt_vec3 a, uvt_real s) { return uvt_v3(a.x * s, a.y * s, a.z * s); }
static inline uvt_vec3 uvt_v3_neg(uvt_vec3 a) { return uvt_v3(-a.x, -a.y, -a.z); }
static inline uvt_real uvt_v3_dot(uvt_vec3 a, uvt_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

/* Right-handed: <1 0 0> x <0 1 0> = <0 0 1>. */
static inline uvt_vec3 uvt_v3_cross(uvt_vec3 a, uvt_vec3 b)
{
    return uvt_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}

static inline uvt_real uvt_v3_length2(uvt_vec3 a) { return uvt_v3_dot(a, a); }

/* |<3 4 0>| = 5. Scales by the largest component first, so vectors of size
 * 1e-200 or 1e200 (1e-30 / 1e30 in float) neither underflow nor overflow. */
static inline uvt_real uvt_v3_length(uvt_vec3 a)
{
    uvt_real m = uvt_abs(a.x);
    if (uvt_abs(a.y) > m) m = uvt_abs(a.y);
    if (uvt_abs(a.z) > m) m = uvt_abs(a.z);
    if (!(m > 0) || m > UVT_REAL_MAX) return m; /* 0, inf or NaN */
    a = uvt_v3_scale(a, 1 / m);
    return m * uvt_sqrt(uvt_v3_dot(a, a));
}

/* a / |a|: <3 4 0> -> <0.6 0.8 0>. The zero vector (and any vector whose
 * length is 0, inf or NaN) has no direction: it returns <0 0 0>, which every
 * caller can test for with uvt_v3_is_zero(). */
static inline uvt_vec3 uvt_v3_normalize(uvt_vec3 a)
{
    uvt_real len = uvt_v3_length(a);
    if (!(len > 0) || len > UVT_REAL_MAX) return uvt_v3(0, 0, 0);
    return uvt_v3_scale(a, 1 / len);
}

static inline bool uvt_v3_is_zero(uvt_vec3 a) { return a.x == 0 && a.y == 0 && a.z == 0; }

/* Is x a finite number, neither NaN nor +-inf? x - x is exactly 0 for
 * every finite x (the largest, 1.797e308 in double and 3.403e38 in float,
 * and the subnormals alike) and NaN for inf and NaN, which compare unequal
 * to everything: 1e308 -> true, 5e-324 -> true, inf -> false, NaN -> false.
 * No <math.h>, so it is the same function in C and C++. It relies on IEEE
 * arithmetic, which -ffast-math gives up (base.h refuses that flag). The
 * library's one finiteness test: every "finite" check uses it. */
static inline bool uvt_real_is_finite(uvt_real x) { return x - x == 0; }

/* Every component finite: <1 2 3> -> true, <1 NaN 3> -> false. One test
 * for all: each x - x is 0 or NaN, and a sum holding a NaN is NaN (no
 * branch per component; the same answer). */
static inline bool uvt_v2_is_finite(uvt_vec2 a)
{
    return uvt_real_is_finite((a.x - a.x) + (a.y - a.y));
}

static inline bool uvt_v3_is_finite(uvt_vec3 a)
{
    return uvt_real_is_finite((a.x - a.x) + (a.y - a.y) + (a.z - a.z));
}

/* a + t (b - a), exact at the ends and for a == b. */
static inline uvt_vec3 uvt_v3_lerp(uvt_vec3 a, uvt_vec3 b, uvt_real t)
{
    return uvt_v3(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z));
}

static inline uvt_vec3 uvt_v3_min(uvt_vec3 a, uvt_vec3 b)
{
    return uvt_v3(a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z);
}

static inline uvt_vec3 uvt_v3_max(uvt_vec3 a, uvt_vec3 b)
{
    return uvt_v3(a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z);
}

static inline uvt_vec3 uvt_v3_abs(uvt_vec3 a) { return uvt_v3(uvt_abs(a.x), uvt_abs(a.y), uvt_abs(a.z)); }

/* Component i (0 = x, 1 = y, 2 = z); any other i gives z. */
static inline uvt_real uvt_v3_get(uvt_vec3 a, int i) { return i == 0 ? a.x : i == 1 ? a.y : a.z; }

/* The index (0, 1, 2) of the component largest in magnitude; ties go to the
 * lower index: <1 -3 3> -> 1. */
static inline int uvt_v3_max_dim(uvt_vec3 a)
{
    uvt_vec3 m = uvt_v3_abs(a);
    if (m.x >= m.y && m.x >= m.z) return 0;
    return m.y >= m.z ? 1 : 2;
}

UVT_API_END
#ifdef __cplusplus
}
#endif

#endif
