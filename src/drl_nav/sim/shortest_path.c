/*
 * Grid shortest paths: the compiled fast path of drl_nav.sim.shortest_path.distance_field (loaded with
 * ctypes by _raycast_c.py, from the same library as the ray caster).  Pure C99, no dependencies.
 *
 * Dijkstra's algorithm from the goal over the 8-connected grid, with a bucket queue in place of a heap.
 * Every move costs at least `least` (the cheapest straight move), and a bucket spans half of that, so a
 * cell can never be improved from its own bucket: every cell of a bucket is final when the bucket's turn
 * comes, and the buckets are taken in order.  A move's cost is that of the cell it leaves (straight or
 * diagonal), as in the numpy path.  Costs are > 0 and a double addition rounds monotonically, so every
 * cell ends at the one fixed point of dist[c] = min over neighbours n of dist[n] + cost[c], which the
 * numpy path's sweeps reach as well: the two give the same doubles, bit for bit.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

typedef struct {
    int32_t *head;    /* per bucket (circular), the first queued entry, or -1 */
    int32_t *next;    /* per entry, the next entry of its bucket, or -1 */
    int32_t *cell;    /* per entry, the queued cell */
    int32_t used;     /* entries queued so far */
    int32_t capacity; /* entries that fit */
} queue;

static void queue_free(queue *q)
{
    free(q->head);
    free(q->next);
    free(q->cell);
}

/* Queue `cell` in bucket `bucket`; 0, or -1 when out of memory. */
static int queue_push(queue *q, int bucket, int32_t cell)
{
    if (q->used == q->capacity) {
        int32_t *next, *cells;
        if (q->capacity > INT32_MAX / 2)
            return -1;
        q->capacity *= 2;
        next = (int32_t *)realloc(q->next, (size_t)q->capacity * sizeof(int32_t));
        if (next != NULL)
            q->next = next;
        cells = (int32_t *)realloc(q->cell, (size_t)q->capacity * sizeof(int32_t));
        if (cells != NULL)
            q->cell = cells;
        if (next == NULL || cells == NULL)
            return -1;
    }
    q->cell[q->used] = cell;
    q->next[q->used] = q->head[bucket];
    q->head[bucket] = q->used++;
    return 0;
}

/*
 * Per cell of a row-major height x width grid, the cost of the cheapest 8-connected path to cell `goal`
 * (its row-major index), written to dist (INFINITY: no path).  straight[c] and diagonal[c]: the cost of
 * a straight and of a diagonal move out of cell c, > 0 (INFINITY out of a blocked cell, which then keeps
 * INFINITY; the goal keeps 0 whatever its costs).  The grid's outer ring must be blocked (the caller pads
 * the grid with it), so that no neighbour lies off the grid; `goal` must not lie on it.
 *
 * Returns 0; -1 when out of memory; -2 when a cost is not > 0 or the costs span more than 4 * cells
 * buckets (a cost range the numpy path handles instead).
 */
int drl_nav_distance_field(const double *straight, const double *diagonal, int height, int width, int goal,
                           double *dist)
{
    const int offset[8] = {-width - 1, -width, -width + 1, -1, 1, width - 1, width, width + 1};
    const int is_diagonal[8] = {1, 0, 1, 0, 0, 1, 0, 1};
    int n = height * width, i, count, slot, queued;
    double least = INFINITY, most = 0.0, span;
    uint8_t *settled;
    queue q;

    if (height < 3 || width < 3 || goal / width < 1 || goal / width > height - 2 || goal % width < 1 ||
        goal % width > width - 2)
        return -2;
    for (i = 0; i < n; ++i) {
        dist[i] = INFINITY;
        if (straight[i] < least)
            least = straight[i];
        if (diagonal[i] < INFINITY && diagonal[i] > most)
            most = diagonal[i];
        if (straight[i] < INFINITY && straight[i] > most)
            most = straight[i];
    }
    dist[goal] = 0.0;
    if (!(least < INFINITY))
        return 0; /* every cell blocked: only the goal has a path */
    if (!(least > 0.0))
        return -2;
    span = 0.5 * least;
    if (most / span > 4.0 * n + 64.0)
        return -2;
    count = (int)ceil(most / span) + 2; /* a move reaches at most this many buckets ahead */
    q.capacity = 2 * n + 16;
    q.used = 0;
    q.head = (int32_t *)malloc((size_t)count * sizeof(int32_t));
    q.next = (int32_t *)malloc((size_t)q.capacity * sizeof(int32_t));
    q.cell = (int32_t *)malloc((size_t)q.capacity * sizeof(int32_t));
    settled = (uint8_t *)calloc((size_t)n, 1);
    if (q.head == NULL || q.next == NULL || q.cell == NULL || settled == NULL) {
        queue_free(&q);
        free(settled);
        return -1;
    }
    for (i = 0; i < count; ++i)
        q.head[i] = -1;
    queue_push(&q, 0, goal);
    queued = 1;
    for (slot = 0; queued > 0; slot = slot + 1 == count ? 0 : slot + 1) {
        while (q.head[slot] >= 0) {
            int entry = q.head[slot], u = q.cell[entry], k;
            double here;
            q.head[slot] = q.next[entry];
            --queued;
            if (settled[u])
                continue; /* queued again later at a lower cost, and done then */
            settled[u] = 1;
            here = dist[u];
            for (k = 0; k < 8; ++k) {
                int v = u + offset[k];
                double candidate = here + (is_diagonal[k] ? diagonal[v] : straight[v]);
                if (!(candidate < dist[v]) || settled[v])
                    continue;
                dist[v] = candidate;
                if (queue_push(&q, (int)((int64_t)(candidate / span) % count), v) != 0) {
                    queue_free(&q);
                    free(settled);
                    return -1;
                }
                ++queued;
            }
        }
    }
    queue_free(&q);
    free(settled);
    return 0;
}
