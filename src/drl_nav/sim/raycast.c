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
#include <stdlib.h>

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
    double *dxs = (double *)malloc(2 * (size_t)n * sizeof(double)), *dys;
    if (dxs == NULL)
        return;
    dys = dxs + n;
    for (i = 0; i < n; ++i) {
        dxs[i] = beam_cos[i] * cos_heading - beam_sin[i] * sin_heading;
        dys[i] = beam_cos[i] * sin_heading + beam_sin[i] * cos_heading;
    }
    /* Shape by shape, so that each one's terms are computed once; the minimum does not depend on the order. */
    for (k = 0; k < n_shapes; ++k) {
        const double *s = shapes + 5 * k;
        const double mx = x - s[0], my = y - s[1];
        if (s[4] > 0.0) {
            const double c = mx * mx + my * my - s[4] * s[4];
            for (i = 0; i < n; ++i) {
                const double b = mx * dxs[i] + my * dys[i];
                double t;
                if (c <= 0.0) {
                    t = 0.0;
                } else {
                    const double disc = b * b - c;
                    if (disc < 0.0 || b >= 0.0)
                        continue;
                    t = -b - sqrt(disc);
                }
                if (t <= max_range && t < ranges[i])
                    ranges[i] = t;
            }
        } else {
            /* A beam that misses the box's circumscribed circle (slightly enlarged, so that rounding
             * never drops a grazing hit) misses the box: it skips the slab divisions. */
            const double c = mx * mx + my * my - ((s[2] * s[2] + s[3] * s[3]) * (1.0 + 1e-9) + 1e-12);
            const double xmin = s[0] - s[2], xmax = s[0] + s[2];
            const double ymin = s[1] - s[3], ymax = s[1] + s[3];
            for (i = 0; i < n; ++i) {
                const double dx = dxs[i], dy = dys[i];
                const double b = mx * dx + my * dy;
                double near = -INFINITY, far = INFINITY, t;
                if (c > 0.0 && (b >= 0.0 || b * b - c < 0.0))
                    continue;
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
                if (t <= max_range && t < ranges[i])
                    ranges[i] = t;
            }
        }
    }
    free(dxs);
}

/* ------------------------------------------------------------------------------------------------
 * One tick of the movers (drl_nav.sim.movers.MovingObstacles.step after steering), in the same
 * library so that one build serves both.  The numpy path there makes the same decisions with the
 * same floating-point operations; these are the exact tests it runs.
 * ---------------------------------------------------------------------------------------------- */

/* _pair_hits of movers.py for one pair: rounded boxes (x, y, hx, hy, r) overlap or touch. */
static int rounded_boxes_hit(double x, double y, double hx, double hy, double r, double ox, double oy, double ohx,
                             double ohy, double orr)
{
    double dx = fabs(x - ox) - (hx + ohx), dy = fabs(y - oy) - (hy + ohy), reach = r + orr, d2;
    dx = dx > 0.0 ? dx : 0.0;
    dy = dy > 0.0 ? dy : 0.0;
    d2 = dx * dx + dy * dy;
    return d2 < reach * reach || d2 == 0.0;
}

/* geometry.rounded_box_hits_grid: the rounded box overlaps a blocked square (or leaves the grid). */
static int rounded_box_hits_grid(const uint8_t *blocked, int height, int width, double res, double gox, double goy,
                                 double cx, double cy, double hx, double hy, double radius)
{
    const double x0 = (cx - hx - radius - gox) / res, x1 = (cx + hx + radius - gox) / res;
    const double y0 = (cy - hy - radius - goy) / res, y1 = (cy + hy + radius - goy) / res;
    const int c_lo = (int)floor(x0), c_hi = (int)floor(x1), r_lo = (int)floor(y0), r_hi = (int)floor(y1);
    const double gx = (cx - gox) / res, gy = (cy - goy) / res, bx = hx / res, by = hy / res;
    const double rr = radius / res;
    int row, col;
    if (c_lo < 0 || r_lo < 0 || c_hi >= width || r_hi >= height)
        return 1;
    for (row = r_lo; row <= r_hi; ++row) {
        for (col = c_lo; col <= c_hi; ++col) {
            const double fc = (double)col, fr = (double)row;
            if (!blocked[(long)row * width + col])
                continue;
            if (radius > 0.0) {
                double ddx = fc - (gx + bx), ddy = fr - (gy + by);
                const double ex = (gx - bx) - (double)(col + 1), ey = (gy - by) - (double)(row + 1);
                ddx = ex > ddx ? ex : ddx;
                ddy = ey > ddy ? ey : ddy;
                ddx = ddx > 0.0 ? ddx : 0.0;
                ddy = ddy > 0.0 ? ddy : 0.0;
                if (ddx * ddx + ddy * ddy < rr * rr)
                    return 1;
            } else if (fc < gx + bx && (double)(col + 1) > gx - bx && fr < gy + by && (double)(row + 1) > gy - by) {
                return 1;
            }
        }
    }
    return 0;
}

/* Squared distance from the point (px, py) to the box of half sizes hx, hy centred at (x, y). */
static double box_point_d2(double x, double y, double hx, double hy, double px, double py)
{
    double dx = fabs(x - px) - hx, dy = fabs(y - py) - hy;
    dx = dx > 0.0 ? dx : 0.0;
    dy = dy > 0.0 ? dy : 0.0;
    return dx * dx + dy * dy;
}

/*
 * Does mover i (shape row s) at (x, y) leave the region, overlap a disc (keep-out discs, the robot
 * last), a wall or box, or another mover j != i at the n positions in each of the n_sets arrays
 * sets[k] (n x 2)?  *robot is set when it overlaps the last disc.  With robot_seen the last disc
 * counts only for a move that brings the mover closer to its centre (movers.MoversConfig.robot_gap).
 */
static int mover_conflict(int i, double x, double y, const double *shapes, int n, const double *const *sets,
                          int n_sets, const double *discs, int m, const double *region, const uint8_t *blocked,
                          const double *clearance_lb, int height, int width, double res, double gox, double goy,
                          int robot_seen, int *robot)
{
    const double hx = shapes[5 * i + 2], hy = shapes[5 * i + 3], r = shapes[5 * i + 4];
    const double ext_x = hx + r, ext_y = hy + r;
    const double reach = hypot(hx, hy) + r;
    int j, k, bad = 0, row, col;
    for (j = 0; j < m; ++j) {
        if (rounded_boxes_hit(x, y, hx, hy, r, discs[3 * j], discs[3 * j + 1], 0.0, 0.0, discs[3 * j + 2])) {
            if (j == m - 1) {
                const double rx = discs[3 * j], ry = discs[3 * j + 1];
                if (robot_seen && !(box_point_d2(x, y, hx, hy, rx, ry)
                                    < box_point_d2(shapes[5 * i], shapes[5 * i + 1], hx, hy, rx, ry)))
                    continue;
                *robot = 1;
            }
            bad = 1;
        }
    }
    for (k = 0; k < n_sets; ++k)
        for (j = 0; j < n; ++j)
            if (j != i && rounded_boxes_hit(x, y, hx, hy, r, sets[k][2 * j], sets[k][2 * j + 1], shapes[5 * j + 2],
                                            shapes[5 * j + 3], shapes[5 * j + 4]))
                bad = 1;
    if (bad)
        return 1;
    if (x - ext_x < region[0] || x + ext_x > region[2] || y - ext_y < region[1] || y + ext_y > region[3])
        return 1;
    col = (int)floor((x - gox) / res);
    row = (int)floor((y - goy) / res);
    if (col >= 0 && col < width && row >= 0 && row < height && clearance_lb[(long)row * width + col] > reach)
        return 0;
    return rounded_box_hits_grid(blocked, height, width, res, gox, goy, x, y, hx, hy, r);
}

/*
 * Move every mover by velocity * dt unless that overlaps something (mover_conflict, against the
 * others both where they are and where they are going); a blocked mover slides along the axis whose
 * single-axis move is free, if only one is, and reflects the velocity components whose single-axis
 * moves are blocked (both when only the diagonal move is).
 * shapes (n x 5: cx, cy, hx, hy, r) and velocity (n x 2) are updated in place; was_blocked[i] = 1
 * for the movers that were blocked; work holds 4 n doubles.  The robot, the last of the m discs, is
 * first set to (robot_x, robot_y, robot_radius); robot_seen as in mover_conflict.  Returns
 * 2 * (movers blocked) + 1 when a mover's move overlapped the robot's disc, 2 * (movers blocked) else.
 */
int drl_nav_movers_step(double *shapes, double *velocity, int n, double *discs, int m, const double *region,
                        const uint8_t *blocked, const double *clearance_lb, int height, int width, double res,
                        double gox, double goy, double dt, uint8_t *was_blocked, double *work, double robot_x,
                        double robot_y, double robot_radius, int robot_seen)
{
    double *current = work, *proposed = work + 2 * n;
    const double *sets[2];
    int i, robot = 0, ignored = 0, n_blocked = 0;
    discs[3 * (m - 1)] = robot_x;
    discs[3 * (m - 1) + 1] = robot_y;
    discs[3 * (m - 1) + 2] = robot_radius;
    for (i = 0; i < n; ++i) {
        current[2 * i] = shapes[5 * i];
        current[2 * i + 1] = shapes[5 * i + 1];
        proposed[2 * i] = shapes[5 * i] + velocity[2 * i] * dt;
        proposed[2 * i + 1] = shapes[5 * i + 1] + velocity[2 * i + 1] * dt;
    }
    sets[0] = current;
    sets[1] = proposed;
    for (i = 0; i < n; ++i)
        was_blocked[i] = (uint8_t)mover_conflict(i, proposed[2 * i], proposed[2 * i + 1], shapes, n, sets, 2, discs, m,
                                                 region, blocked, clearance_lb, height, width, res, gox, goy, robot_seen,
                                                 &robot);
    for (i = 0; i < n; ++i) {
        if (!was_blocked[i]) {
            shapes[5 * i] = current[2 * i] = proposed[2 * i];
            shapes[5 * i + 1] = current[2 * i + 1] = proposed[2 * i + 1];
        }
    }
    /* Blocked movers in turn (each sees the moves decided before it): slide along the one free axis,
     * if there is one, and reflect the blocked components (both when only the diagonal is blocked). */
    for (i = 0; i < n; ++i) {
        int bx, by;
        if (!was_blocked[i])
            continue;
        ++n_blocked;
        bx = mover_conflict(i, current[2 * i] + velocity[2 * i] * dt, current[2 * i + 1], shapes, n, sets, 1, discs, m,
                            region, blocked, clearance_lb, height, width, res, gox, goy, robot_seen, &ignored);
        by = mover_conflict(i, current[2 * i], current[2 * i + 1] + velocity[2 * i + 1] * dt, shapes, n, sets, 1, discs,
                            m, region, blocked, clearance_lb, height, width, res, gox, goy, robot_seen, &ignored);
        if (bx && !by)
            shapes[5 * i + 1] = current[2 * i + 1] = current[2 * i + 1] + velocity[2 * i + 1] * dt;
        else if (by && !bx)
            shapes[5 * i] = current[2 * i] = current[2 * i] + velocity[2 * i] * dt;
        if (bx || !(bx || by))
            velocity[2 * i] = -velocity[2 * i];
        if (by || !(bx || by))
            velocity[2 * i + 1] = -velocity[2 * i + 1];
    }
    return 2 * n_blocked + robot;
}

/*
 * Steering of one tick (MovingObstacles._steer): patrol movers [patrol_lo, patrol_hi) head for
 * their target at their speed, landing on it when it is within one tick (arrived[i] = 1: the
 * caller then aims them at the next waypoint); random walkers [walk_lo, walk_hi) take one bounded
 * step of turn rate and speed from the standard normal draws noise (2 x n_walk: turn row, then
 * speed row).  params: turn_noise, speed_noise, turn_rate_max, speed_min, speed_max, sqrt(dt).
 * Returns the number of patrol movers that arrived.
 */
int drl_nav_movers_steer(const double *shapes, double *velocity, const double *targets, double *speed,
                          double *turn_rate, double *heading, int patrol_lo, int patrol_hi, int walk_lo, int walk_hi,
                          const double *noise, const double *params, double dt, uint8_t *arrived)
{
    const int n_walk = walk_hi - walk_lo;
    int i, n_arrived = 0;
    for (i = patrol_lo; i < patrol_hi; ++i) {
        const double dx = targets[2 * i] - shapes[5 * i], dy = targets[2 * i + 1] - shapes[5 * i + 1];
        const double dist = hypot(dx, dy);
        const int arrive = dist <= speed[i] * dt;
        const double scale = arrive ? 1.0 / dt : speed[i] / (dist > 1e-12 ? dist : 1e-12);
        arrived[i] = (uint8_t)arrive;
        n_arrived += arrive;
        velocity[2 * i] = dx * scale;
        velocity[2 * i + 1] = dy * scale;
    }
    for (i = walk_lo; i < walk_hi; ++i) {
        const int k = i - walk_lo;
        double turn = turn_rate[i] + params[0] * (noise[k] * params[5]);
        double v = speed[i] + params[1] * (noise[n_walk + k] * params[5]);
        turn = turn > -params[2] ? turn : -params[2];
        turn = turn < params[2] ? turn : params[2];
        v = v > params[3] ? v : params[3];
        v = v < params[4] ? v : params[4];
        turn_rate[i] = turn;
        heading[i] += turn * dt;
        speed[i] = v;
        velocity[2 * i] = v * cos(heading[i]);
        velocity[2 * i + 1] = v * sin(heading[i]);
    }
    return n_arrived;
}

/* MovingObstacles.overlaps_disc: does a disc of radius at (x, y) overlap one of n movers? */
int drl_nav_movers_overlap_disc(const double *shapes, int n, double x, double y, double radius)
{
    int k;
    for (k = 0; k < n; ++k) {
        const double *s = shapes + 5 * k;
        double dx = fabs(s[0] - x) - s[2], dy = fabs(s[1] - y) - s[3];
        const double reach = s[4] + radius;
        dx = dx > 0.0 ? dx : 0.0;
        dy = dy > 0.0 ? dy : 0.0;
        if (dx * dx + dy * dy < reach * reach)
            return 1;
    }
    return 0;
}

/* Version of the movers functions' arguments, checked by _raycast_c.py (2: drl_nav_movers_step's robot_seen). */
int drl_nav_movers_abi(void)
{
    return 2;
}
