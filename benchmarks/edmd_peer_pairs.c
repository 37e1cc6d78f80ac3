/* Compact event-driven MD of hard disks with the Delta collision rule: the second C peer of
   confgas.md, with the other common event scheme (per-pair events).

   Disks (m = sigma = 1) in a periodic square of side L cut into ncell x ncell cells (doubly linked
   lists). Every predicted pair collision is its own heap entry (time, p, q, the collision counters
   of p and q at prediction); an entry is valid when both counters still match, so nothing is
   re-predicted when a partner collides with someone else: the entry is dropped when it comes up.
   A disk's cell crossing is an entry (time, p, -1, counter, crossing number). After a collision
   both disks scan the 3 x 3 cells around them and push every approaching pair found; after a
   crossing only the three newly adjacent cells are scanned. The heap is emptied and every event
   predicted again every `sync` collisions (as edmd_peer.c does), which bounds its size.

   Build: gcc -O3 -march=native -o edmd_peer_pairs edmd_peer_pairs.c -lm
   Usage: edmd_peer_pairs STATE N L alpha delta collisions cell_size sync
          STATE: raw float64, x y of every disk then vx vy of every disk.
   Prints: collisions cpu_seconds temperature (sum |v|^2 / 2N at the end). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef struct {
    double x, y, vx, vy, t;   /* position at local time t, velocity */
    int32_t count, crossing;  /* collisions so far, crossings since the last collision */
    int32_t cell, next, prev, xdir;
} Disk;

typedef struct { double t; int32_t p, q, cp, cq; } Entry;  /* q < 0: a crossing, cq its number */

static Disk *D;
static int32_t *head;
static Entry *heap;
static long nheap, capheap;
static int N, ncell;
static double L, w;

static void heap_push(double t, int p, int q, int cp, int cq) {
    if (nheap == capheap) { capheap *= 2; heap = realloc(heap, capheap * sizeof(Entry)); }
    long i = nheap++;
    while (i > 0) {
        long up = (i - 1) >> 1;
        if (heap[up].t <= t) break;
        heap[i] = heap[up];
        i = up;
    }
    heap[i] = (Entry){t, p, q, cp, cq};
}

static Entry heap_pop(void) {
    Entry top = heap[0], last = heap[--nheap];
    long i = 0;
    for (;;) {
        long c = 2 * i + 1;
        if (c >= nheap) break;
        if (c + 1 < nheap && heap[c + 1].t < heap[c].t) c++;
        if (last.t <= heap[c].t) break;
        heap[i] = heap[c];
        i = c;
    }
    heap[i] = last;
    return top;
}

static inline double min_image(double d) {
    return d > 0.5 * L ? d - L : (d < -0.5 * L ? d + L : d);
}

static inline double predict_pair(const Disk *a, const Disk *b, double now) {
    double dx = min_image(a->x + a->vx * (now - a->t) - b->x - b->vx * (now - b->t));
    double dy = min_image(a->y + a->vy * (now - a->t) - b->y - b->vy * (now - b->t));
    double dvx = a->vx - b->vx, dvy = a->vy - b->vy;
    double bb = dx * dvx + dy * dvy;
    if (bb >= 0.0) return INFINITY;
    double dv2 = dvx * dvx + dvy * dvy, c = dx * dx + dy * dy - 1.0;
    double disc = bb * bb - dv2 * c;
    if (disc <= 0.0) return INFINITY;
    if (c <= 0.0) return now;
    return now + c / (-bb + sqrt(disc));
}

/* push every approaching pair of p with the disks in cells (cx + x0..x1, cy + y0..y1) */
static void scan(int p, double now, int x0, int x1, int y0, int y1) {
    Disk *a = &D[p];
    int cx = a->cell % ncell, cy = a->cell / ncell;
    for (int ix = cx + x0; ix <= cx + x1; ix++) {
        int jx = (ix + ncell) % ncell;
        for (int iy = cy + y0; iy <= cy + y1; iy++) {
            for (int q = head[jx + ncell * ((iy + ncell) % ncell)]; q >= 0; q = D[q].next) {
                if (q == p) continue;
                double t = predict_pair(a, &D[q], now);
                if (t < INFINITY) heap_push(t, p, q, a->count, D[q].count);
            }
        }
    }
}

static void push_crossing(int p, double now) {
    Disk *a = &D[p];
    int cx = a->cell % ncell, cy = a->cell / ncell, dir = 0;
    double best = INFINITY, t;
    if (a->vx > 0.0) { t = ((cx + 1) * w - a->x) / a->vx; if (t < best) { best = t; dir = 0; } }
    else if (a->vx < 0.0) { t = (cx * w - a->x) / a->vx; if (t < best) { best = t; dir = 1; } }
    if (a->vy > 0.0) { t = ((cy + 1) * w - a->y) / a->vy; if (t < best) { best = t; dir = 2; } }
    else if (a->vy < 0.0) { t = (cy * w - a->y) / a->vy; if (t < best) { best = t; dir = 3; } }
    a->xdir = dir;
    if (best < INFINITY) heap_push(fmax(a->t + best, now), p, -1, a->count, ++a->crossing);
}

static void cell_insert(int p, int c) {
    D[p].next = head[c]; D[p].prev = -1;
    if (head[c] >= 0) D[head[c]].prev = p;
    head[c] = p;
    D[p].cell = c;
}

static void cell_remove(int p) {
    Disk *a = &D[p];
    if (a->prev >= 0) D[a->prev].next = a->next; else head[a->cell] = a->next;
    if (a->next >= 0) D[a->next].prev = a->prev;
}

static inline void advance(Disk *a, double now) {
    a->x += a->vx * (now - a->t); a->y += a->vy * (now - a->t); a->t = now;
}

/* advance every disk to `now`, wrap into the box, restart the clock at 0, predict all events */
static void rebuild(double now) {
    for (int c = 0; c < ncell * ncell; c++) head[c] = -1;
    for (int p = N - 1; p >= 0; p--) {
        Disk *a = &D[p];
        a->x = fmod(a->x + a->vx * (now - a->t), L); if (a->x < 0) a->x += L; if (a->x >= L) a->x = 0;
        a->y = fmod(a->y + a->vy * (now - a->t), L); if (a->y < 0) a->y += L; if (a->y >= L) a->y = 0;
        a->t = 0.0;
        int cx = (int)(a->x / w), cy = (int)(a->y / w);
        if (cx >= ncell) cx = ncell - 1;
        if (cy >= ncell) cy = ncell - 1;
        cell_insert(p, cx + ncell * cy);
    }
    nheap = 0;
    for (int p = 0; p < N; p++) {
        Disk *a = &D[p];
        int cx = a->cell % ncell, cy = a->cell / ncell;
        /* each pair once: p against the disks of higher index in its 3 x 3 cells */
        for (int ix = cx - 1; ix <= cx + 1; ix++)
            for (int iy = cy - 1; iy <= cy + 1; iy++)
                for (int q = head[(ix + ncell) % ncell + ncell * ((iy + ncell) % ncell)]; q >= 0; q = D[q].next) {
                    if (q <= p) continue;
                    double t = predict_pair(a, &D[q], 0.0);
                    if (t < INFINITY) heap_push(t, p, q, a->count, D[q].count);
                }
        push_crossing(p, 0.0);
    }
}

static void cross(int p, double now) {
    static const int DX[4] = {1, -1, 0, 0}, DY[4] = {0, 0, 1, -1};
    Disk *a = &D[p];
    advance(a, now);
    int d = a->xdir, cx = a->cell % ncell + DX[d], cy = a->cell / ncell + DY[d];
    double *coord = d < 2 ? &a->x : &a->y;
    if (cx == ncell || cy == ncell) *coord -= L;
    else if (cx < 0 || cy < 0) *coord += L;
    cell_remove(p);
    cell_insert(p, (cx + ncell) % ncell + ncell * ((cy + ncell) % ncell));
    if (d == 0) scan(p, now, 1, 1, -1, 1);
    else if (d == 1) scan(p, now, -1, -1, -1, 1);
    else if (d == 2) scan(p, now, -1, 1, 1, 1);
    else scan(p, now, -1, 1, -1, -1);
    push_crossing(p, now);
}

int main(int argc, char **argv) {
    if (argc != 9) {
        fprintf(stderr, "usage: %s STATE N L alpha delta collisions cell_size sync\n", argv[0]);
        return 2;
    }
    N = atoi(argv[2]); L = atof(argv[3]);
    double alpha = atof(argv[4]), delta = atof(argv[5]), cell = atof(argv[7]);
    long ncoll = atol(argv[6]), sync = atol(argv[8]);
    ncell = (int)(L / cell); w = L / ncell;
    D = calloc(N, sizeof(Disk));
    head = malloc((size_t)ncell * ncell * sizeof(int32_t));
    capheap = 16 * (long)N; heap = malloc(capheap * sizeof(Entry));
    double *buf = malloc(4 * (size_t)N * sizeof(double));
    FILE *fp = fopen(argv[1], "rb");
    if (!fp || fread(buf, sizeof(double), 4 * (size_t)N, fp) != 4 * (size_t)N) {
        fprintf(stderr, "cannot read %d disks from %s\n", N, argv[1]);
        return 1;
    }
    fclose(fp);
    for (int p = 0; p < N; p++) {
        D[p].x = buf[2 * p]; D[p].y = buf[2 * p + 1];
        D[p].vx = buf[2 * N + 2 * p]; D[p].vy = buf[2 * N + 2 * p + 1];
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t0);
    double now = 0.0;
    rebuild(0.0);
    long done = 0;
    while (done < ncoll && nheap > 0) {
        Entry e = heap_pop();
        Disk *a = &D[e.p];
        if (e.cp != a->count) continue;  /* p has collided since the prediction */
        if (e.q < 0) {
            if (e.cq != a->crossing) continue;  /* superseded crossing */
            now = e.t;
            cross(e.p, now);
            continue;
        }
        Disk *b = &D[e.q];
        if (e.cq != b->count) continue;  /* the partner has collided since */
        now = e.t;
        advance(a, now); advance(b, now);
        double dx = min_image(a->x - b->x), dy = min_image(a->y - b->y), r = sqrt(dx * dx + dy * dy);
        double nx = dx / r, ny = dy / r;
        double g_n = (a->vx - b->vx) * nx + (a->vy - b->vy) * ny;
        double kick = 0.5 * (1.0 + alpha) * g_n - delta;  /* seed (2.1)-(2.2) */
        a->vx -= kick * nx; a->vy -= kick * ny; b->vx += kick * nx; b->vy += kick * ny;
        a->count++; b->count++;
        a->crossing = b->crossing = 0;
        done++;
        if (done % sync == 0) { rebuild(now); now = 0.0; continue; }
        scan(e.p, now, -1, 1, -1, 1);
        scan(e.q, now, -1, 1, -1, 1);
        push_crossing(e.p, now);
        push_crossing(e.q, now);
    }
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t1);
    double e2 = 0.0;
    for (int p = 0; p < N; p++) e2 += D[p].vx * D[p].vx + D[p].vy * D[p].vy;
    printf("%ld %.6f %.17g\n", done, (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec), e2 / (2.0 * N));
    return 0;
}
