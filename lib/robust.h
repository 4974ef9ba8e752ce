/* robust.h - an exact orientation predicate for the mesh builders (the
 * polygon triangulation and the quad classification in obj.c). Not
 * installed. */
#ifndef UVT_ROBUST_H
#define UVT_ROBUST_H

/* The sign of the 2D orientation determinant
 *     (a - c) x (b - c) = (ax - cx)(by - cy) - (ay - cy)(bx - cx):
 * +1 when a, b, c turn counter-clockwise (c left of the directed line a->b),
 * -1 clockwise, 0 collinear, EXACTLY for double inputs (floats convert
 * exactly), as long as no product of two coordinates underflows (all
 * nonzero coordinates above about 1e-146 in magnitude) or overflows.
 * (0,0) (1,0) (0,1) -> +1; (0,0) (1,0) (2,0) -> 0;
 * Near-collinear points far from the origin are where rounding fails:
 * a = (2^26, 2^26), b = (2^27, 2^27), c = (2^25, 2^25 + 2^-27) is
 * 2^-27 above the line y = x through a and b: to the left of a->b, +1.
 *
 * A floating-point filter (Shewchuk, "Adaptive Precision Floating-Point
 * Arithmetic and Fast Robust Geometric Predicates", Discrete Comput. Geom.
 * 18, 1997: error bound (3 + 16 eps) eps x (|ax-cx||by-cy| + |ay-cy||bx-cx|))
 * answers most calls; the rest expand the determinant into its six
 * products of coordinates, each split exactly into two doubles with an fma,
 * and sum the twelve terms exactly (Shewchuk's Grow-Expansion). */
int uvt__orient2d(double ax, double ay, double bx, double by, double cx, double cy);

#endif
