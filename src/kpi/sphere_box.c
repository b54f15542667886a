/*
** Sphere-box intersection: the volume of a sphere inside an axis-aligned box
** (partial-volume counting of bulk density) and the overlap test (the
** angle-of-repose image).
**
** The volume is integrated along one axis w: the cross-section at w is a disc
** of radius r(w) = sqrt(R^2 - w^2) cut by the box's rectangle, whose area has
** a closed form (disc_rectangle_area). That area is smooth in w except where
** the disc's rim crosses a rectangle edge or corner, w = +-sqrt(R^2 - d^2);
** there it behaves like a half-integer power of (w - w_k). The integral is
** split at those kinks, and each piece is mapped by the cubic w = p + L t^2
** (3 - 2t), which turns the half-integer powers at both ends into analytic
** functions of t; 20-point Gauss-Legendre panels, bisected where two halves
** disagree, then give about 1e-14 of the sphere's volume (checked against
** high-order references on random and near-degenerate boxes). When at most
** one axis cuts the sphere the answer is the exact cap formula, the common
** case for bins much larger than a particle.
*/
#include "demtrace/kpi.h"

#include <math.h>

/* Gauss-Legendre, 20 points on [-1, 1]: the positive nodes and their weights
** (the rule is symmetric). */
static const double gauss_legendre_20[10][2] = {
    {7.65265211334973337546e-2, 1.52753387130725850698e-1},
    {2.2778585114164507808e-1, 1.49172986472603746788e-1},
    {3.73706088715419560673e-1, 1.42096109318382051329e-1},
    {5.10867001950827098004e-1, 1.31688638449176626898e-1},
    {6.36053680726515025453e-1, 1.18194531961518417312e-1},
    {7.46331906460150792614e-1, 1.01930119817240435037e-1},
    {8.39116971822218823395e-1, 8.32767415767047487248e-2},
    {9.12234428251325905868e-1, 6.26720483341090635695e-2},
    {9.63971927277913791268e-1, 4.0601429800386941331e-2},
    {9.93128599185094924786e-1, 1.76140071391521183119e-2},
};

/* sqrt(r^2 - x^2) for |x| <= r (clamped), factored so that it stays
** accurate when |x| is close to r. */
static double half_chord(double x, double r)
{
    return sqrt(fmax((r - x) * (r + x), 0.0));
}

/* The integral of sqrt(r^2 - X^2) from 0 to x, given h = sqrt(r^2 - x^2).
** The angle is atan2(x, h) rather than asin(x / r): near |x| = r, asin of a
** rounded ratio loses half the digits, while h is known accurately. */
static double half_chord_integral(double x, double h, double r)
{
    return 0.5 * (x * h + r * r * atan2(x, h));
}

/* Area of the disc X^2 + Y^2 < r^2 with X < x and Y < y, m^2.
** The chord at abscissa X has half-length h(X) = sqrt(r^2 - X^2); the part
** below Y = y has length clamp(y, -h, h) + h, which is y + h where the line
** cuts the chord (|X| < a = sqrt(r^2 - y^2)) and 2h or 0 outside. */
static double disc_quadrant_area(double x, double y, double r)
{
    if (x <= -r || y <= -r) return 0.0;
    if (x > r) x = r;
    const double quarter = 0.25 * M_PI * r * r;   /* -half_chord_integral(-r) */
    const double hx = half_chord(x, r);
    if (y >= r) return 2.0 * (half_chord_integral(x, hx, r) + quarter);
    const double a = half_chord(y, r), ha = fabs(y);   /* h(+-a) = |y| */
    double area = 0.0;
    if (y > 0.0) {
        area += x < -a ? 2.0 * (half_chord_integral(x, hx, r) + quarter)
                       : 2.0 * (half_chord_integral(-a, ha, r) + quarter);
    }
    if (x > -a) {
        double m = x < a ? x : a, hm = x < a ? hx : ha;
        area += y * (m + a) + half_chord_integral(m, hm, r) - half_chord_integral(-a, ha, r);
    }
    if (x > a && y > 0.0)
        area += 2.0 * (half_chord_integral(x, hx, r) - half_chord_integral(a, ha, r));
    return area;
}

/* Area of the disc of radius r at the origin inside [x0, x1] x [y0, y1]. */
static double disc_rectangle_area(double x0, double x1, double y0, double y1, double r)
{
    if (!(r > 0.0) || x1 <= x0 || y1 <= y0) return 0.0;
    return disc_quadrant_area(x1, y1, r) - disc_quadrant_area(x0, y1, r) -
           disc_quadrant_area(x1, y0, r) + disc_quadrant_area(x0, y0, r);
}

/* Cross-section bounds relative to the sphere's centre: u and v span the
** disc's plane, w is the integration axis. */
typedef struct section {
    double u0, u1, v0, v1;
    double radius;
} section;

static double section_area(const section *s, double w)
{
    double r = half_chord(w, s->radius);
    return disc_rectangle_area(s->u0, s->u1, s->v0, s->v1, r);
}

/* A piece [p, p + length] mapped by w = p + length * t^2 (3 - 2t). */
typedef struct piece {
    const section *s;
    double p, length;
} piece;

/* Gauss-Legendre over t in [ta, tb] of the mapped section area. */
static double gauss_panel(const piece *c, double ta, double tb)
{
    const double half = 0.5 * (tb - ta), mid = 0.5 * (ta + tb);
    double sum = 0.0;
    for (int k = 0; k < 10; k++) {
        for (int sign = -1; sign <= 1; sign += 2) {
            double t = mid + sign * half * gauss_legendre_20[k][0];
            double w = c->p + c->length * t * t * (3.0 - 2.0 * t);
            double dw = 6.0 * c->length * t * (1.0 - t);
            sum += gauss_legendre_20[k][1] * dw * section_area(c->s, w);
        }
    }
    return half * sum;
}

/* Adaptive bisection in t: accept a panel when its two halves agree with it
** to the tolerance (m^3). The cubic map leaves one kind of difficulty: a kink
** close to the sphere's pole (a box face near the centre), whose branch
** point lies just beyond the piece's end; bisection grades the panels toward
** it. The tolerance is proportional to the panel's width, like the rounding
** error of its sum, so rounding never keeps a panel from being accepted and
** only the panels next to a singularity go deep; the depth is bounded. The
** recursion order is fixed, so the result is deterministic. */
static double adaptive_panel(const piece *c, double ta, double tb, double whole,
                             double tolerance, int depth)
{
    const double tm = 0.5 * (ta + tb);
    const double left = gauss_panel(c, ta, tm), right = gauss_panel(c, tm, tb);
    if (depth == 0 || fabs(left + right - whole) <= tolerance) return left + right;
    return adaptive_panel(c, ta, tm, left, 0.5 * tolerance, depth - 1) +
           adaptive_panel(c, tm, tb, right, 0.5 * tolerance, depth - 1);
}

/* Integral of the section area over [p, q], a piece without kinks inside. */
static double integrate_piece(const section *s, double p, double q)
{
    const piece c = {s, p, q - p};
    /* m^3: 25 times the rounding of the disc areas (about 1e-16 R^2 each)
    ** summed over a piece at most 2R long */
    const double tolerance = 1e-14 * s->radius * s->radius * s->radius;
    return adaptive_panel(&c, 0.0, 1.0, gauss_panel(&c, 0.0, 1.0), tolerance, 24);
}

/* Add w = +-sqrt(R^2 - d^2) to the cuts when it lies strictly inside (lo, hi). */
static int add_kinks(double d, double radius, double lo, double hi, double *cuts, int n)
{
    if (!(d < radius)) return n;
    double w = sqrt(radius * radius - d * d);
    if (-w > lo && -w < hi) cuts[n++] = -w;
    if (w > lo && w < hi) cuts[n++] = w;
    return n;
}

/* Volume of sphere with radius R between w = lo and w = hi (a slab). */
static double slab_volume(double lo, double hi, double radius)
{
    double a = fmax(lo, -radius), b = fmin(hi, radius);
    if (a >= b) return 0.0;
    return M_PI * (radius * radius * (b - a) - (b * b * b - a * a * a) / 3.0);
}

double dt_sphere_box_volume(const double centre[3], double radius, const dt_box *box)
{
    if (!(radius > 0.0) || !dt_sphere_box_overlap(centre, radius, box)) return 0.0;
    double lo[3], hi[3];
    int cut_axes[3], cut_count = 0;
    for (int a = 0; a < 3; a++) {
        lo[a] = box->min[a] - centre[a];
        hi[a] = box->max[a] - centre[a];
        if (lo[a] > -radius || hi[a] < radius) cut_axes[cut_count++] = a;
    }
    if (cut_count == 0) return 4.0 / 3.0 * M_PI * radius * radius * radius;
    int w_axis = cut_axes[cut_count - 1];
    if (cut_count == 1) return slab_volume(lo[w_axis], hi[w_axis], radius);

    int u_axis = (w_axis + 1) % 3, v_axis = (w_axis + 2) % 3;
    section s = {fmax(lo[u_axis], -radius), fmin(hi[u_axis], radius),
                 fmax(lo[v_axis], -radius), fmin(hi[v_axis], radius), radius};
    double w_lo = fmax(lo[w_axis], -radius), w_hi = fmin(hi[w_axis], radius);

    /* kinks: the rim meets an edge line (distance |u|, |v|) or a corner */
    double cuts[2 + 2 * 8];
    int n = 0;
    cuts[n++] = w_lo;
    const double us[2] = {s.u0, s.u1}, vs[2] = {s.v0, s.v1};
    for (int i = 0; i < 2; i++) {
        n = add_kinks(fabs(us[i]), radius, w_lo, w_hi, cuts, n);
        n = add_kinks(fabs(vs[i]), radius, w_lo, w_hi, cuts, n);
        for (int j = 0; j < 2; j++)
            n = add_kinks(hypot(us[i], vs[j]), radius, w_lo, w_hi, cuts, n);
    }
    cuts[n++] = w_hi;
    for (int i = 1; i < n; i++)   /* insertion sort: at most 18 values */
        for (int j = i; j > 0 && cuts[j - 1] > cuts[j]; j--) {
            double t = cuts[j];
            cuts[j] = cuts[j - 1];
            cuts[j - 1] = t;
        }
    double volume = 0.0;
    for (int i = 0; i + 1 < n; i++)
        if (cuts[i + 1] > cuts[i]) volume += integrate_piece(&s, cuts[i], cuts[i + 1]);
    return volume;
}

bool dt_sphere_box_overlap(const double centre[3], double radius, const dt_box *box)
{
    double d2 = 0.0;
    for (int a = 0; a < 3; a++) {
        if (!(box->max[a] > box->min[a])) return false;
        double d = 0.0;
        if (centre[a] < box->min[a]) d = box->min[a] - centre[a];
        else if (centre[a] > box->max[a]) d = centre[a] - box->max[a];
        if (d >= radius) return false;
        d2 += d * d;
    }
    return d2 < radius * radius;
}
