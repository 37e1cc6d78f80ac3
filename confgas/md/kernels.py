"""Numba kernels of the event-driven loop: cell lists, event prediction, calendar, main loop.

Scheme (one pending event per particle, O(N) memory):

* Disks (m = sigma = 1) move on straight lines between events. Positions are advanced lazily:
  particle ``p`` stores its position at its own local time ``TLOC``.
* The box is cut into ``ncell x ncell`` cells of side ``w >= sigma`` with ``ncell >= 4``, so a
  pair can touch only from the same or adjacent cells and the minimum image is the colliding
  image. Each cell holds a singly linked list of its particles in the int32 array ``cells``: the
  first particle of cell ``c`` is ``cells[c]``, the one after ``p`` is ``cells[ncell**2 + p]``
  (``-1`` ends a list); a particle leaving a cell is found by walking its list from the head (about
  one disk per cell at the default cell size). The cell index is authoritative (it changes only
  at cell-crossing events), positions may sit a round-off outside.
* Each particle stores its earliest predicted collision (time ``TC``, ``PARTNER`` and the
  partner's collision counter ``PCOUNT`` at prediction time), its next cell crossing (``TX``,
  ``XDIR``) and its event time ``TEV = min(TC, TX)``.
* Lazy invalidation: a collision whose partner has collided since it was predicted
  (``COUNT[partner] != PCOUNT[p]``) is stale; when it comes up, the particle is re-predicted.
* After a collision both particles scan the 3 x 3 cells around them; after a crossing the particle
  keeps its pending collision and scans only the 3 newly adjacent cells. Every possible pair event
  is thereby held by at least one of its two particles at a time no later than the event itself.
* Calendar: O(1) per operation on average (G. Paul, J. Comput. Phys. 221, 615 (2007)). Time is
  cut into buckets of width ``dt``; bucket ``b`` holds the particles with ``b <= TEV/dt < b + 1``
  in a doubly linked list sorted by ``TEV`` (ties in filing order), for ``b`` in the window
  ``[cur, cur + nb)`` (slot ``b mod nb``); later events wait in an overflow list (slot ``nb``),
  filed again each time ``cur`` passes a multiple of ``nb``. The next event is the head of the
  current bucket. ``dt`` is set at every :func:`rebuild` from the median time to the next event
  (~2 events per bucket) and re-timed when the window wraps if the events it held were off that
  by more than 2x (:func:`retime`: a cooling gas slows 5-fold between two rebuilds of the seed's
  run, and the calendar then walked 20-130 empty buckets and refiled 15-64 overflow disks per
  collision); it sets only the cost, never the order of events. O(1) per event where a
  tournament tree (this engine's earlier calendar) or the C peer's lazy binary heap are
  O(log N); at N = 2000 the three cost about the same.

Cost against N (elastic, n = 0.05, 2-core VM with 512 kB of L2 a core; benchmarks/bench_md.py,
docs/md.md#event-loop): the cost per collision grows 3.2-4.5x from N = 1e3 to 1e6, the C peers'
5.7-6.1x, most of it between 1e4 and 1e5, where the state outgrows L2. A collision brings ~5-6
events (1 collision, 4.2 cell crossings at the default cell side, 0.2 stale predictions) and ~6
calendar filings, each at a random place in the box, so beyond L2 nearly every row, cell head and
calendar node an event touches is a miss. At N = 1e6 against 1e4, one at a time on random disks:
a 3 x 3 scan 0.7-0.8 us against 0.22, a calendar filing 0.16-0.18 against 0.03, a cell move 0.05
against 0.01. What only rearranges the memory an event touches did not change the cost at N = 1e6
beyond the run-to-run noise of 5-10 %: disks renumbered in cell order at every sync, every N
collisions or at random, rows aligned to cache lines, prefetching the next events' rows, cell heads
and first neighbours, cells as contiguous arrays of indices or of positions and velocities (one scan
timed alone), calendar buckets of 0.1-4 events (0.5 events: ~6 % faster at 1e6, ~5 % slower at 1e4),
unsorted buckets (filed at the head, the earliest found when the bucket comes up: 5.44 against 5.58
us/collision at 1e6, means of three alternating runs that scatter by 10 %).
Nor, at N = 2000, the cell's two indices kept instead of one (no integer division per event; -2 %),
the leaves inlined (-7 %) or one joint scan of the union of the colliding pair's 3 x 3 blocks
(+1-2 %, dropped).

Memory layout: per-particle data are rows of a float array ``f`` (8 columns, 64 bytes) X, Y, VX,
VY, TLOC, TC, TX, TEV and of an int32 array ``k`` (8 columns, 32 bytes) CELL, COUNT, PARTNER,
PCOUNT, XDIR, QSLOT, QNEXT, QPREV (calendar slot and list links); the cell lists' next pointers
sit apart in ``cells`` (4 bytes a disk, read for every neighbour scanned, beside 4 bytes a cell
for the heads), the calendar's int32 heads in ``bucket`` (2N to 4N slots). Per disk: 96 bytes of
rows, 4 of list links, 4 per cell and 8-16 of calendar heads; with the engine's 8-byte disk
numbers 120-125 bytes at n = 0.05 and the default cell size (one cell a disk; was 160-170 with
doubly linked cells, 64-byte int rows and int64 heads).
State tuple ``st = (f, k, cells, bucket, cal, dt)`` with ``cal = [cur, particles in slots < nb,
events counted since bucket ``start``, start, and the run's event counts: cell crossings, stale
predictions, overflow refilings, re-timings]``
and ``dt = [bucket width]``; geometry tuple ``geo = (L, ncell, w)``; kernels take them unpacked.
"""

import math
from pathlib import Path

import numpy as np
from numba import njit
from numba.core.registry import CPUDispatcher

from ..numba_cache import refresh
from . import collision
from .collision import collide

INF = math.inf
X, Y, VX, VY, TLOC, TC, TX, TEV = range(8)  # columns of f
CELL, COUNT, PARTNER, PCOUNT, XDIR, QSLOT, QNEXT, QPREV = range(8)  # columns of k
K_COLUMNS = 8
CAL_ENTRIES = 8
CUR, NLIST, EVENTS, START, CROSSINGS, STALE, REFILED, RETIMES = range(CAL_ENTRIES)  # entries of cal
EVENT_COUNTS = {"crossings": CROSSINGS, "stale": STALE, "refiled": REFILED, "retimes": RETIMES}
NOWHERE = -1  # QSLOT of a particle not in the calendar
BUCKET_EVENTS = 2.0  # mean events per calendar bucket
STATE_FIELDS = ("f", "k", "cells", "bucket", "cal", "dt")


def allocate_state(n, ncell):
    """Empty state arrays for ``n`` particles in ``ncell x ncell`` cells (see module docstring)."""
    nb = 1 << max(2, (2 * n - 1).bit_length())  # calendar slots, a power of two >= 2n
    f = np.zeros((n, 8))
    f[:, TC] = f[:, TX] = f[:, TEV] = INF
    k = np.full((n, K_COLUMNS), -1, np.int32)
    k[:, COUNT] = k[:, PCOUNT] = 0
    k[:, QSLOT] = NOWHERE
    return (f, k, np.full(ncell * ncell + n, -1, np.int32), np.full(nb + 1, -1, np.int32),
            np.zeros(CAL_ENTRIES, np.int64), np.ones(1))


# Every kernel called inside the event loop is a leaf (it calls no other kernel and allocates
# nothing) compiled without Numba's reference counting: the atomic increments and decrements of
# its array arguments on each call otherwise took ~70 % of the run time (measured with perf).
leaf = njit(cache=True, error_model="numpy", _nrt=False)


# ---- calendar ------------------------------------------------------------------------------------
@leaf
def schedule(p, f, k, bucket, cal, dt):
    """Set p's event time ``TEV = min(TC, TX)`` and move it to its calendar slot (buckets in time
    order; ties in filing order)."""
    nb = bucket.shape[0] - 1
    s = k[p, QSLOT]
    if s != NOWHERE:  # unlink
        if k[p, QPREV] >= 0:
            k[k[p, QPREV], QNEXT] = k[p, QNEXT]
        else:
            bucket[s] = k[p, QNEXT]
        if k[p, QNEXT] >= 0:
            k[k[p, QNEXT], QPREV] = k[p, QPREV]
        if s < nb:
            cal[NLIST] -= 1
    t = min(f[p, TC], f[p, TX])
    f[p, TEV] = t
    x = t / dt[0]
    prev, nxt = -1, -1
    if x < cal[CUR] + nb:  # in the window: sorted into bucket int(x) >= cur
        s = int(x) & (nb - 1)
        cal[NLIST] += 1
        nxt = bucket[s]
        while nxt >= 0 and f[nxt, TEV] <= t:
            prev, nxt = nxt, k[nxt, QNEXT]
    else:
        s, nxt = nb, bucket[nb]
    k[p, QSLOT], k[p, QPREV], k[p, QNEXT] = s, prev, nxt
    if prev >= 0:
        k[prev, QNEXT] = p
    else:
        bucket[s] = p
    if nxt >= 0:
        k[nxt, QPREV] = p


@leaf
def next_bucket(f, k, bucket, cal, dt):
    """Move the calendar on from an empty current bucket. Returns 0, 1 if the overflow must be
    refiled now (``cur`` jumped to the earliest overflow event when no bucket holds any), 3 if
    ``cur`` reached a multiple of ``nb`` (the window wrapped: refile, or :func:`retime`), or 2 if no
    event is left."""
    nb = bucket.shape[0] - 1
    if cal[NLIST] == 0:
        t, p = INF, bucket[nb]
        while p >= 0:
            t = min(t, f[p, TEV])
            p = k[p, QNEXT]
        if t == INF:
            return 2
        cal[CUR] = int(t / dt[0])
        return 1
    cal[CUR] += 1
    return 3 if cal[CUR] & (nb - 1) == 0 else 0


@njit(cache=True, error_model="numpy")
def refile_overflow(f, k, bucket, cal, dt):
    """File the overflow list's particles again (the window has moved on)."""
    nb = bucket.shape[0] - 1
    q = bucket[nb]
    bucket[nb] = -1
    while q >= 0:
        nxt = k[q, QNEXT]
        k[q, QSLOT] = NOWHERE
        schedule(q, f, k, bucket, cal, dt)
        cal[REFILED] += 1
        q = nxt


@njit(cache=True, error_model="numpy")
def refile_all(f, k, bucket, cal, dt):
    """File every particle again in an empty calendar, its clock at the earliest bucket of any
    pending event (rounded as :func:`schedule` rounds)."""
    cur = np.int64(-1)
    for p in range(f.shape[0]):
        if f[p, TEV] < INF and (cur < 0 or int(f[p, TEV] / dt[0]) < cur):
            cur = int(f[p, TEV] / dt[0])
    bucket[:] = -1
    cal[CUR] = cal[START] = max(cur, 0)
    cal[NLIST] = cal[EVENTS] = 0
    for p in range(f.shape[0]):
        k[p, QSLOT] = NOWHERE
        schedule(p, f, k, bucket, cal, dt)


@njit(cache=True, error_model="numpy")
def retime(f, k, bucket, cal, dt):
    """At a wrap of the window: if the buckets since ``start`` held fewer than half or more than
    twice ``BUCKET_EVENTS`` events each, set the bucket width from the pending events
    (:func:`bucket_width`) and file every particle again; otherwise refile only the overflow.
    Amortised O(1) per event (a window holds ~``nb * BUCKET_EVENTS`` >= 2N events)."""
    per_bucket = cal[EVENTS] / max(cal[CUR] - cal[START], 1)
    cal[EVENTS], cal[START] = 0, cal[CUR]
    if 0.5 * BUCKET_EVENTS <= per_bucket <= 2.0 * BUCKET_EVENTS:
        refile_overflow(f, k, bucket, cal, dt)
    else:
        dt[0] = bucket_width(f, cal[CUR] * dt[0])
        cal[RETIMES] += 1
        refile_all(f, k, bucket, cal, dt)


@njit(cache=True, error_model="numpy")
def bucket_width(f, now):
    """Calendar bucket width for ``BUCKET_EVENTS`` events per bucket from the pending event times
    (all ``>= now``): a particle's events come ~ median / ln 2 apart, the gas's n times more often."""
    wait = f[:, TEV][f[:, TEV] < INF] - now
    median = np.median(wait) if wait.size else 0.0
    return BUCKET_EVENTS * median / (math.log(2.0) * f.shape[0]) if median > 0.0 else 1.0


# ---- prediction ----------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy", inline="always")
def _min_image(d, L):
    if d > 0.5 * L:
        return d - L
    if d < -0.5 * L:
        return d + L
    return d


@njit(cache=True, error_model="numpy", inline="always")
def contact_delay(dx, dy, dvx, dvy, horizon):
    """Time until disks at separation (dx, dy) with relative velocity (dvx, dvy) touch while
    approaching, if it is below ``horizon``; else inf."""
    b = dx * dvx + dy * dvy
    if b >= 0.0:
        return INF
    c = dx * dx + dy * dy - 1.0
    if c >= -2.0 * b * horizon:  # the delay is >= c / (-2b): not below the horizon
        return INF
    disc = b * b - (dvx * dvx + dvy * dvy) * c
    if disc <= 0.0:
        return INF
    if c <= 0.0:  # touching (round-off) and approaching: collide now
        return 0.0
    return c / (-b + math.sqrt(disc))  # smaller root, cancellation-free form


@njit(cache=True, error_model="numpy", inline="always")
def _wrap(i, n):
    return i + n if i < 0 else (i - n if i >= n else i)


@leaf
def scan(p, now, f, k, cells, L, ncell, x0, x1, y0, y1):
    """Lower p's pending collision with the particles in cells (cx + x0..x1, cy + y0..y1)."""
    cx, cy = k[p, CELL] % ncell, k[p, CELL] // ncell
    nc = ncell * ncell
    px, py = f[p, X] + f[p, VX] * (now - f[p, TLOC]), f[p, Y] + f[p, VY] * (now - f[p, TLOC])
    for ix in range(cx + x0, cx + x1 + 1):
        for iy in range(cy + y0, cy + y1 + 1):
            q = cells[_wrap(ix, ncell) + ncell * _wrap(iy, ncell)]
            while q >= 0:
                if q != p:
                    delay = contact_delay(_min_image(px - f[q, X] - f[q, VX] * (now - f[q, TLOC]), L),
                                          _min_image(py - f[q, Y] - f[q, VY] * (now - f[q, TLOC]), L),
                                          f[p, VX] - f[q, VX], f[p, VY] - f[q, VY], f[p, TC] - now)
                    if now + delay < f[p, TC]:
                        f[p, TC], k[p, PARTNER], k[p, PCOUNT] = now + delay, q, k[q, COUNT]
                q = cells[nc + q]


@leaf
def predict_crossing(p, now, f, k, ncell, w):
    """Set p's next cell-crossing time and direction (0: +x, 1: -x, 2: +y, 3: -y)."""
    cx, cy = k[p, CELL] % ncell, k[p, CELL] // ncell
    best, direction = INF, 0
    if f[p, VX] > 0.0:
        best, direction = ((cx + 1) * w - f[p, X]) / f[p, VX], 0
    elif f[p, VX] < 0.0:
        best, direction = (cx * w - f[p, X]) / f[p, VX], 1
    if f[p, VY] > 0.0:
        t = ((cy + 1) * w - f[p, Y]) / f[p, VY]
        if t < best:
            best, direction = t, 2
    elif f[p, VY] < 0.0:
        t = (cy * w - f[p, Y]) / f[p, VY]
        if t < best:
            best, direction = t, 3
    f[p, TX] = max(f[p, TLOC] + best, now)
    k[p, XDIR] = direction


# ---- cells ---------------------------------------------------------------------------------------
@leaf
def cell_insert(p, c, cells, k):
    """Put p at the head of cell c's list."""
    nc = cells.shape[0] - k.shape[0]
    k[p, CELL], cells[nc + p], cells[c] = c, cells[c], p


@leaf
def cell_remove(p, cells, k):
    """Take p out of its cell's list (walked from the head: ~1 disk per cell)."""
    nc = cells.shape[0] - k.shape[0]
    i = k[p, CELL]
    while cells[i] != p:
        i = nc + cells[i]
    cells[i] = cells[nc + p]


@njit(cache=True, error_model="numpy")
def rebuild(f, k, cells, bucket, cal, dt, L, ncell, w):
    """Put every particle (positions at TLOC = 0, inside the box) in its cell, predict all events
    and file them in a new calendar (clock at 0, bucket width from the median event time)."""
    n = f.shape[0]
    cells[:] = -1
    for p in range(n - 1, -1, -1):  # insert in reverse so that lists run in index order
        cx = min(int(f[p, X] / w), ncell - 1)
        cy = min(int(f[p, Y] / w), ncell - 1)
        cell_insert(p, cx + ncell * cy, cells, k)
    for p in range(n):
        f[p, TC] = INF
        scan(p, 0.0, f, k, cells, L, ncell, -1, 1, -1, 1)
        predict_crossing(p, 0.0, f, k, ncell, w)
        f[p, TEV] = min(f[p, TC], f[p, TX])
    dt[0] = bucket_width(f, 0.0)
    refile_all(f, k, bucket, cal, dt)


@njit(cache=True, error_model="numpy")
def cell_order(cells, n):
    """The slots in the order of the cell lists: cells by index (row by row), each list from its
    head; disks of one cell and of a row of cells then sit next to each other in memory."""
    nc = cells.shape[0] - n
    order, i = np.empty(n, np.int64), 0
    for c in range(nc):
        p = cells[c]
        while p >= 0:
            order[i], i = p, i + 1
            p = cells[nc + p]
    return order


@njit(cache=True, error_model="numpy")
def renumber(f, k, cells, bucket, order):
    """Move the disk in slot ``order[i]`` to slot ``i`` and relabel every stored slot number
    (partners, cell and calendar lists, their heads). The lists keep their order, so the events
    that follow are the same, bit for bit; only the memory an event touches moves closer."""
    n = f.shape[0]
    nc = cells.shape[0] - n
    new = np.empty(n, np.int32)
    for i in range(n):
        new[order[i]] = i
    f[:] = f[order]
    k[:] = k[order]
    for i in range(n):
        for col in (PARTNER, QNEXT, QPREV):
            if k[i, col] >= 0:
                k[i, col] = new[k[i, col]]
    nxt = cells[nc:].copy()
    for c in range(nc):
        if cells[c] >= 0:
            cells[c] = new[cells[c]]
    for p in range(n):
        cells[nc + new[p]] = new[nxt[p]] if nxt[p] >= 0 else -1
    for s in range(bucket.shape[0]):
        if bucket[s] >= 0:
            bucket[s] = new[bucket[s]]


@njit(cache=True, error_model="numpy")
def advance_all(f, L, now):
    """Advance every particle to ``now``, wrap into the box and set the local times to 0."""
    for p in range(f.shape[0]):
        for a in range(2):
            x = (f[p, X + a] + f[p, VX + a] * (now - f[p, TLOC])) % L
            f[p, X + a] = x if x < L else 0.0
        f[p, TLOC] = 0.0


@njit(cache=True, error_model="numpy")
def current_state(f, L, now, ids, pos, vel):
    """Positions at ``now`` wrapped into the box (as :func:`advance_all` wraps them) and velocities,
    written to rows ``ids[p]`` of ``pos`` and ``vel`` (the caller's numbering); the state is untouched."""
    for p in range(f.shape[0]):
        for a in range(2):
            x = (f[p, X + a] + f[p, VX + a] * (now - f[p, TLOC])) % L
            pos[ids[p], a] = x if x < L else 0.0
            vel[ids[p], a] = f[p, VX + a]


# ---- events --------------------------------------------------------------------------------------
@leaf
def advance(p, now, f):
    """Move p along its straight line to time ``now``."""
    f[p, X] += f[p, VX] * (now - f[p, TLOC])
    f[p, Y] += f[p, VY] * (now - f[p, TLOC])
    f[p, TLOC] = now


@leaf
def crossed_cell(p, f, k, L, ncell):
    """The cell p enters in direction XDIR; shifts p's position by L when it wraps."""
    d = k[p, XDIR]
    cx, cy = k[p, CELL] % ncell, k[p, CELL] // ncell
    if d == 0:
        cx += 1
        if cx == ncell:
            cx, f[p, X] = 0, f[p, X] - L
    elif d == 1:
        cx -= 1
        if cx < 0:
            cx, f[p, X] = ncell - 1, f[p, X] + L
    elif d == 2:
        cy += 1
        if cy == ncell:
            cy, f[p, Y] = 0, f[p, Y] - L
    else:
        cy -= 1
        if cy < 0:
            cy, f[p, Y] = ncell - 1, f[p, Y] + L
    return cx + ncell * cy


@njit(cache=True, error_model="numpy")
def run_events(f, k, cells, bucket, cal, dt, L, ncell, w, alpha, delta, now, n_coll, collapse_tol,
               log_t, log_i, log_j, log_gn):
    """Process events until ``n_coll`` collisions have happened (a collision ends the call).

    Returns ``(status, now, done, i, j, g_n)``: status 0 on success, 1 if inelastic collapse was
    detected (a collision with ``|g_n| < collapse_tol * v_rms``; only checked when
    ``collapse_tol > 0``), with the offending pair and its ``g_n``, 2 if no event is left (all
    disks at rest); ``done`` is the number of collisions processed. Collision ``c`` is logged in
    ``log_*[c]`` when the log arrays are long enough (pass length-0 arrays for no log).
    """
    n = f.shape[0]
    nb = bucket.shape[0] - 1
    vel = f[:, VX:VY + 1]
    energy = 0.5 * np.sum(vel * vel) if collapse_tol > 0.0 else 0.0
    done = 0
    while done < n_coll:
        p = np.int64(bucket[cal[CUR] & (nb - 1)])
        if p < 0:  # current bucket empty
            status = next_bucket(f, k, bucket, cal, dt)
            if status == 2:
                return 2, INF, done, -1, -1, 0.0
            if status == 1:  # a jump over empty buckets: count the events from here
                cal[EVENTS], cal[START] = 0, cal[CUR]
                refile_overflow(f, k, bucket, cal, dt)
            elif status == 3:
                retime(f, k, bucket, cal, dt)
            continue
        now = f[p, TEV]
        cal[EVENTS] += 1
        if f[p, TX] <= f[p, TC]:
            cal[CROSSINGS] += 1
            advance(p, now, f)
            c = crossed_cell(p, f, k, L, ncell)
            cell_remove(p, cells, k)
            cell_insert(p, c, cells, k)
            # the newly adjacent row or column of cells, one further in the direction of motion
            d = k[p, XDIR]
            scan(p, now, f, k, cells, L, ncell, 1 if d == 0 else -1, -1 if d == 1 else 1,
                 1 if d == 2 else -1, -1 if d == 3 else 1)
            predict_crossing(p, now, f, k, ncell, w)
            schedule(p, f, k, bucket, cal, dt)
            continue
        q = np.int64(k[p, PARTNER])
        if k[q, COUNT] != k[p, PCOUNT]:  # stale: the partner has collided since the prediction
            cal[STALE] += 1
            f[p, TC] = INF
            scan(p, now, f, k, cells, L, ncell, -1, 1, -1, 1)
            schedule(p, f, k, bucket, cal, dt)
            continue
        advance(p, now, f)
        advance(q, now, f)
        dx = _min_image(f[p, X] - f[q, X], L)
        dy = _min_image(f[p, Y] - f[q, Y], L)
        r = math.sqrt(dx * dx + dy * dy)
        e_before = vel[p, 0] ** 2 + vel[p, 1] ** 2 + vel[q, 0] ** 2 + vel[q, 1] ** 2
        g_n = collide(vel, p, q, dx / r, dy / r, alpha, delta)
        energy += 0.5 * (vel[p, 0] ** 2 + vel[p, 1] ** 2 + vel[q, 0] ** 2 + vel[q, 1] ** 2 - e_before)
        if done < log_t.shape[0]:
            log_t[done], log_i[done], log_j[done], log_gn[done] = now, min(p, q), max(p, q), g_n
        done += 1
        k[p, COUNT] += 1
        k[q, COUNT] += 1
        if g_n * g_n < collapse_tol * collapse_tol * 2.0 * energy / n:
            return 1, now, done, min(p, q), max(p, q), g_n
        for s in (p, q):
            f[s, TC] = INF
            scan(s, now, f, k, cells, L, ncell, -1, 1, -1, 1)
            predict_crossing(s, now, f, k, ncell, w)
            schedule(s, f, k, bucket, cal, dt)
    return 0, now, done, -1, -1, 0.0


# the stale-cache guard (confgas.numba_cache): these kernels inline collision.collide, so they are
# recompiled when collision.py changes (Numba's cache checks only this file)
refresh([f for f in list(globals().values()) if isinstance(f, CPUDispatcher) and f.py_func.__module__ == __name__],
        [Path(collision.__file__)])
