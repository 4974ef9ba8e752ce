/* robust.c - the exact 2D orientation sign of robust.h. */
#include <float.h>
#include <math.h>

#include "robust.h"

/* a + b = s + e exactly (Knuth's TwoSum, no branch). */
static void two_sum(double a, double b, double *s, double *e)
{
    double x = a + b, bv = x - a, av = x - bv;
    *s = x;
    *e = (a - av) + (b - bv);
}

/* Adds b to the nonoverlapping expansion e[0..n) (increasing magnitude),
 * dropping zero components; returns the new length (at most n + 1). */
static int grow_expansion(double *e, int n, double b)
{
    double q = b, h[13];
    int i, m = 0;
    for (i = 0; i < n; i++) {
        double s, err;
        two_sum(q, e[i], &s, &err);
        if (err != 0) h[m++] = err;
        q = s;
    }
    if (q != 0) h[m++] = q;
    for (i = 0; i < m; i++) e[i] = h[i];
    return m;
}

int uvt__orient2d(double ax, double ay, double bx, double by, double cx, double cy)
{
    const double bound = (3.0 + 16.0 * (DBL_EPSILON / 2)) * (DBL_EPSILON / 2);
    double l = (ax - cx) * (by - cy), r = (ay - cy) * (bx - cx);
    double det = l - r, sum = fabs(l) + fabs(r);
    double prod[6], e[12];
    int i, n = 0;
    if (det > bound * sum) return 1;
    if (-det > bound * sum) return -1;
    /* (ax-cx)(by-cy) - (ay-cy)(bx-cx)
     *   = ax by - ax cy - cx by - ay bx + ay cx + cy bx. */
    prod[0] = ax * by;
    prod[1] = -(ax * cy);
    prod[2] = -(cx * by);
    prod[3] = -(ay * bx);
    prod[4] = ay * cx;
    prod[5] = cy * bx;
    {
        const double fa[6] = {ax, -ax, -cx, -ay, ay, cy};
        const double fb[6] = {by, cy, by, bx, cx, bx};
        for (i = 0; i < 6; i++) {
            double err = fma(fa[i], fb[i], -prod[i]); /* fa fb - prod, exactly */
            n = grow_expansion(e, n, prod[i]);
            if (err != 0) n = grow_expansion(e, n, err);
        }
    }
    if (n == 0) return 0;
    return e[n - 1] > 0 ? 1 : -1;
}
