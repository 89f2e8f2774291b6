/*
 * Exact 2D ray casting on an occupancy grid: one Amanatides-Woo grid traversal per beam.
 *
 * The compiled fast path of drl_nav.sim.raycast.RayCaster (loaded with ctypes by _raycast_c.py);
 * the numpy path there gives the same ranges.  Pure C99, no dependencies.
 *
 * Frames and units: `blocked` is a row-major uint8 grid, row 0 = lowest y, non-zero = blocked;
 * positions are in cell units from the grid's lower-left corner (cell (row, col) is the square
 * [col, col + 1) x [row, row + 1)).  Everything outside the grid counts as blocked.
 *
 * Build with -ffp-contract=off: a fused multiply-add would round the beam directions differently
 * from numpy's separate multiply and add.
 */
#include <math.h>
#include <stdint.h>

/* Crossing parameter of the next border along one axis; never crossed when the direction is 0. */
static double next_crossing(double border, double origin, double inv_d, double d)
{
    return d != 0.0 ? (border - origin) * inv_d : INFINITY;
}

/*
 * Ranges in m of n beams from (ox, oy) cells, with the sensor heading given by (cos_heading,
 * sin_heading) and beam i at angle (beam_cos[i], beam_sin[i]) relative to it.
 *
 * A beam's range is resolution times the ray parameter (cells) where it first enters a blocked
 * cell; INFINITY when that range exceeds max_range (m) or nothing is hit.  t_max (cells) bounds
 * the traversal and must be at least max_range / resolution.  When two borders are crossed at the
 * same parameter (a ray through a grid vertex) the vertical step is taken first, as in the numpy
 * path and the reference traversal of the tests.
 *
 * Returns 1 and writes 0 to every range when (ox, oy) is outside the grid or in a blocked cell,
 * else 0.
 */
int drl_nav_cast(const uint8_t *blocked, int height, int width, double ox, double oy,
                 double cos_heading, double sin_heading, const double *beam_cos, const double *beam_sin,
                 int n, double t_max, double resolution, double max_range, double *out)
{
    int i;
    long origin_cell;
    /* Written so that NaN coordinates fail too. */
    if (!(ox >= 0.0 && ox < (double)width && oy >= 0.0 && oy < (double)height)) {
        for (i = 0; i < n; ++i)
            out[i] = 0.0;
        return 1;
    }
    origin_cell = (long)(int)oy * width + (int)ox;
    if (blocked[origin_cell]) {
        for (i = 0; i < n; ++i)
            out[i] = 0.0;
        return 1;
    }
    for (i = 0; i < n; ++i) {
        const double dx = beam_cos[i] * cos_heading - beam_sin[i] * sin_heading;
        const double dy = beam_cos[i] * sin_heading + beam_sin[i] * cos_heading;
        const double inv_dx = 1.0 / dx;
        const double inv_dy = 1.0 / dy;
        const int step_x = dx > 0.0 ? 1 : -1;
        const int step_y = dy > 0.0 ? 1 : -1;
        const long step_row = dy > 0.0 ? (long)width : -(long)width;
        int col = (int)ox;
        int row = (int)oy;
        long cell = origin_cell;
        /* Next vertical / horizontal border: the far face of the cell in the direction of travel. */
        int border_x = col + (step_x > 0);
        int border_y = row + (step_y > 0);
        double t_x = next_crossing((double)border_x, ox, inv_dx, dx);
        double t_y = next_crossing((double)border_y, oy, inv_dy, dy);
        double t, range;
        for (;;) {
            if (t_x < t_y) {
                t = t_x;
                col += step_x;
                cell += step_x;
                border_x += step_x;
                t_x = next_crossing((double)border_x, ox, inv_dx, dx);
            } else {
                t = t_y;
                row += step_y;
                cell += step_row;
                border_y += step_y;
                t_y = next_crossing((double)border_y, oy, inv_dy, dy);
            }
            if (t > t_max) {
                t = INFINITY;
                break;
            }
            if ((unsigned)col >= (unsigned)width || (unsigned)row >= (unsigned)height || blocked[cell])
                break;
        }
        range = t * resolution;
        out[i] = range <= max_range ? range : INFINITY;
    }
    return 0;
}

/*
 * Lowers ranges[i] (m) of n beams to the distance at which beam i enters one of n_shapes moving
 * shapes, where that is nearer and within max_range (m).  Positions are map-frame m: the sensor
 * at (x, y) with heading (cos_heading, sin_heading), beam i at angle (beam_cos[i], beam_sin[i])
 * relative to it.  shapes holds rows cx, cy, hx, hy, r: a disc of radius r when r > 0, else the
 * axis-aligned box of half sizes hx, hy.  A sensor inside a shape reads 0 on every beam.  The
 * numpy path (raycast.py, cast_shapes_numpy) runs the same operations in the same order.
 */
void drl_nav_cast_shapes(double x, double y, double cos_heading, double sin_heading, const double *beam_cos,
                         const double *beam_sin, int n, const double *shapes, int n_shapes, double max_range,
                         double *ranges)
{
    int i, k;
    for (i = 0; i < n; ++i) {
        const double dx = beam_cos[i] * cos_heading - beam_sin[i] * sin_heading;
        const double dy = beam_cos[i] * sin_heading + beam_sin[i] * cos_heading;
        double best = ranges[i];
        for (k = 0; k < n_shapes; ++k) {
            const double *s = shapes + 5 * k;
            double t;
            if (s[4] > 0.0) {
                const double mx = x - s[0];
                const double my = y - s[1];
                const double b = mx * dx + my * dy;
                const double c = mx * mx + my * my - s[4] * s[4];
                if (c <= 0.0) {
                    t = 0.0;
                } else {
                    const double disc = b * b - c;
                    if (disc < 0.0 || b >= 0.0)
                        continue;
                    t = -b - sqrt(disc);
                }
            } else {
                const double xmin = s[0] - s[2], xmax = s[0] + s[2];
                const double ymin = s[1] - s[3], ymax = s[1] + s[3];
                double near = -INFINITY, far = INFINITY;
                if (dx != 0.0) {
                    const double t1 = (xmin - x) / dx, t2 = (xmax - x) / dx;
                    near = t1 < t2 ? t1 : t2;
                    far = t1 < t2 ? t2 : t1;
                } else if (!(x > xmin && x < xmax)) {
                    continue;
                }
                if (dy != 0.0) {
                    const double t1 = (ymin - y) / dy, t2 = (ymax - y) / dy;
                    const double lo = t1 < t2 ? t1 : t2, hi = t1 < t2 ? t2 : t1;
                    near = lo > near ? lo : near;
                    far = hi < far ? hi : far;
                } else if (!(y > ymin && y < ymax)) {
                    continue;
                }
                if (near > far || far <= 0.0)
                    continue;
                t = near > 0.0 ? near : 0.0;
            }
            if (t <= max_range && t < best)
                best = t;
        }
        ranges[i] = best;
    }
}
