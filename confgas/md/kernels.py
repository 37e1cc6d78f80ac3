"""Numba kernels of the event-driven loop: cell lists, event prediction, calendar, main loop.

Scheme (one pending event per particle, O(N) memory):

* Disks (m = sigma = 1) move on straight lines between events. Positions are advanced lazily:
  particle ``p`` stores its position at its own local time ``TLOC``.
* The box is cut into ``ncell x ncell`` cells of side ``w >= sigma`` with ``ncell >= 4``, so a
  pair can touch only from the same or adjacent cells and the minimum image is the colliding
  image. Each cell holds a doubly linked list of its particles; the cell index is authoritative
  (it changes only at cell-crossing events), positions may sit a round-off outside it.
* Each particle stores its earliest predicted collision (time ``TC``, ``PARTNER`` and the
  partner's collision counter ``PCOUNT`` at prediction time) and its next cell crossing (``TX``,
  ``XDIR``). The calendar is a complete binary tree (tournament tree) over ``tev = min(TC, TX)``:
  ``tree[k]`` is the particle with the earliest event below node ``k``, leaf ``M + p`` is ``p``.
  Measured against a lazy binary heap of (time, particle, version) entries on the same scheme,
  the tree is ~20 % faster for N = 2e3 ... 1e6 and holds no stale entries.
* Lazy invalidation: a collision whose partner has collided since it was predicted
  (``COUNT[partner] != PCOUNT[p]``) is stale; when it comes up, the particle is re-predicted.
* After a collision both particles scan the 3 x 3 cells around them; after a crossing the particle
  keeps its pending collision and scans only the 3 newly adjacent cells. Every possible pair event
  is thereby held by at least one of its two particles at a time no later than the event itself.

Memory layout: per-particle data are rows of two arrays of 8 columns (one 64-byte cache line
each): ``f`` (float) with columns X, Y, VX, VY, TLOC, TC, TX and ``k`` (int) with columns CELL,
NXT, PRV, COUNT, PARTNER, PCOUNT, XDIR. State tuple ``st = (f, k, head, tev, tree)``; geometry
tuple ``geo = (L, ncell, w)``.
"""

import math

import numpy as np
from numba import njit

from .collision import collide

INF = math.inf
X, Y, VX, VY, TLOC, TC, TX = range(7)  # columns of f
CELL, NXT, PRV, COUNT, PARTNER, PCOUNT, XDIR = range(7)  # columns of k
STATE_FIELDS = ("f", "k", "head", "tev", "tree")
# crossing directions: +x, -x, +y, -y
_DX = np.array([1, -1, 0, 0])
_DY = np.array([0, 0, 1, -1])


def allocate_state(n, ncell):
    """Empty state arrays for ``n`` particles in ``ncell x ncell`` cells (see module docstring)."""
    m = 1 << max(1, (n - 1).bit_length())  # number of tree leaves, a power of two >= n
    f = np.zeros((n, 8))
    f[:, TC] = f[:, TX] = INF
    k = np.full((n, 8), -1, np.int64)
    k[:, COUNT] = k[:, PCOUNT] = 0
    return f, k, np.full(ncell * ncell, -1, np.int64), np.full(m, INF), np.zeros(2 * m, np.int64)


@njit(cache=True)
def _min_image(d, L):
    if d > 0.5 * L:
        return d - L
    if d < -0.5 * L:
        return d + L
    return d


@njit(cache=True)
def predict_pair(p, q, now, f, L):
    """Time (>= now) at which disks p and q touch while approaching, or inf."""
    dx = _min_image(f[p, X] + f[p, VX] * (now - f[p, TLOC]) - f[q, X] - f[q, VX] * (now - f[q, TLOC]), L)
    dy = _min_image(f[p, Y] + f[p, VY] * (now - f[p, TLOC]) - f[q, Y] - f[q, VY] * (now - f[q, TLOC]), L)
    dvx = f[p, VX] - f[q, VX]
    dvy = f[p, VY] - f[q, VY]
    b = dx * dvx + dy * dvy
    if b >= 0.0:
        return INF
    dv2 = dvx * dvx + dvy * dvy
    c = dx * dx + dy * dy - 1.0
    disc = b * b - dv2 * c
    if disc <= 0.0:
        return INF
    if c <= 0.0:  # touching (round-off) and approaching: collide now
        return now
    return now + c / (-b + math.sqrt(disc))  # smaller root, cancellation-free form


@njit(cache=True)
def scan(p, now, st, geo, x0, x1, y0, y1):
    """Lower p's pending collision with the particles in cells (cx + x0..x1, cy + y0..y1)."""
    f, k, head = st[0], st[1], st[2]
    L, ncell = geo[0], geo[1]
    cx, cy = k[p, CELL] % ncell, k[p, CELL] // ncell
    for ix in range(cx + x0, cx + x1 + 1):
        for iy in range(cy + y0, cy + y1 + 1):
            q = head[(ix % ncell) + ncell * (iy % ncell)]
            while q >= 0:
                if q != p:
                    t = predict_pair(p, q, now, f, L)
                    if t < f[p, TC]:
                        f[p, TC], k[p, PARTNER], k[p, PCOUNT] = t, q, k[q, COUNT]
                q = k[q, NXT]


@njit(cache=True)
def predict_crossing(p, now, st, geo):
    """Set p's next cell-crossing time and direction."""
    f, k = st[0], st[1]
    ncell, w = geo[1], geo[2]
    cx, cy = k[p, CELL] % ncell, k[p, CELL] // ncell
    best, direction = INF, 0
    for axis, c in ((0, cx), (1, cy)):
        v = f[p, VX + axis]
        if v > 0.0:
            t = ((c + 1) * w - f[p, X + axis]) / v
            if t < best:
                best, direction = t, 2 * axis
        elif v < 0.0:
            t = (c * w - f[p, X + axis]) / v
            if t < best:
                best, direction = t, 2 * axis + 1
    f[p, TX] = max(f[p, TLOC] + best, now)
    k[p, XDIR] = direction


@njit(cache=True)
def update_tree(p, st):
    """Refresh p's calendar key and the tournament tree above its leaf."""
    f, tev, tree = st[0], st[3], st[4]
    tev[p] = min(f[p, TC], f[p, TX])
    i = (tev.shape[0] + p) >> 1
    while i >= 1:
        a, b = tree[2 * i], tree[2 * i + 1]
        tree[i] = a if tev[a] <= tev[b] else b
        i >>= 1


@njit(cache=True)
def _cell_insert(p, c, head, k):
    k[p, NXT], k[p, PRV] = head[c], -1
    if head[c] >= 0:
        k[head[c], PRV] = p
    head[c] = p


@njit(cache=True)
def _cell_remove(p, c, head, k):
    if k[p, PRV] >= 0:
        k[k[p, PRV], NXT] = k[p, NXT]
    else:
        head[c] = k[p, NXT]
    if k[p, NXT] >= 0:
        k[k[p, NXT], PRV] = k[p, PRV]


@njit(cache=True)
def rebuild(st, geo):
    """Put every particle (positions at TLOC = 0, inside the box) in its cell and predict all events."""
    f, k, head, tev, tree = st
    ncell, w = geo[1], geo[2]
    n = f.shape[0]
    head[:] = -1
    for p in range(n - 1, -1, -1):  # insert in reverse so that lists run in index order
        cx = min(int(f[p, X] / w), ncell - 1)
        cy = min(int(f[p, Y] / w), ncell - 1)
        k[p, CELL] = cx + ncell * cy
        _cell_insert(p, k[p, CELL], head, k)
    for p in range(n):
        f[p, TC] = INF
        scan(p, 0.0, st, geo, -1, 1, -1, 1)
        predict_crossing(p, 0.0, st, geo)
        tev[p] = min(f[p, TC], f[p, TX])
    m = tev.shape[0]
    for i in range(m):
        tree[m + i] = i
    for i in range(m - 1, 0, -1):
        a, b = tree[2 * i], tree[2 * i + 1]
        tree[i] = a if tev[a] <= tev[b] else b


@njit(cache=True)
def advance_all(f, L, now):
    """Advance every particle to ``now``, wrap into the box and set the local times to 0."""
    for p in range(f.shape[0]):
        for a in range(2):
            x = (f[p, X + a] + f[p, VX + a] * (now - f[p, TLOC])) % L
            f[p, X + a] = x if x < L else 0.0
        f[p, TLOC] = 0.0


@njit(cache=True)
def _advance(p, now, f):
    f[p, X] += f[p, VX] * (now - f[p, TLOC])
    f[p, Y] += f[p, VY] * (now - f[p, TLOC])
    f[p, TLOC] = now


@njit(cache=True)
def _cross(p, now, st, geo):
    """Move p into the neighbouring cell in direction XDIR (wrapping at the box edge)."""
    f, k, head = st[0], st[1], st[2]
    L, ncell = geo[0], geo[1]
    _advance(p, now, f)
    d = k[p, XDIR]
    cx, cy = k[p, CELL] % ncell + _DX[d], k[p, CELL] // ncell + _DY[d]
    if cx == ncell or cy == ncell:
        f[p, X + d // 2] -= L
    elif cx < 0 or cy < 0:
        f[p, X + d // 2] += L
    _cell_remove(p, k[p, CELL], head, k)
    k[p, CELL] = (cx % ncell) + ncell * (cy % ncell)
    _cell_insert(p, k[p, CELL], head, k)
    # newly adjacent row or column of cells: one further in the direction of motion
    if d == 0:
        scan(p, now, st, geo, 1, 1, -1, 1)
    elif d == 1:
        scan(p, now, st, geo, -1, -1, -1, 1)
    elif d == 2:
        scan(p, now, st, geo, -1, 1, 1, 1)
    else:
        scan(p, now, st, geo, -1, 1, -1, -1)
    predict_crossing(p, now, st, geo)


@njit(cache=True)
def run_events(st, geo, alpha, delta, now, n_coll, collapse_tol, log_t, log_i, log_j, log_gn):
    """Process events until ``n_coll`` collisions have happened (a collision ends the call).

    Returns ``(status, now, done, i, j, g_n)``: status 0 on success, 1 if inelastic collapse was
    detected (a collision with ``|g_n| < collapse_tol * v_rms``; only checked when
    ``collapse_tol > 0``), with the offending pair and its ``g_n``, 2 if no event is left (all
    disks at rest); ``done`` is the number of collisions processed. Collision ``c`` is logged in
    ``log_*[c]`` when the log arrays are long enough (pass length-0 arrays for no log).
    """
    f, k, _, tev, tree = st
    L = geo[0]
    n = f.shape[0]
    vel = f[:, VX:VY + 1]
    energy = 0.5 * np.sum(vel * vel) if collapse_tol > 0.0 else 0.0
    done = 0
    while done < n_coll:
        p = tree[1]
        now = tev[p]
        if now == INF:
            return 2, now, done, -1, -1, 0.0
        if f[p, TX] <= f[p, TC]:
            _cross(p, now, st, geo)
            update_tree(p, st)
            continue
        q = k[p, PARTNER]
        if k[q, COUNT] != k[p, PCOUNT]:  # stale: the partner has collided since the prediction
            f[p, TC] = INF
            scan(p, now, st, geo, -1, 1, -1, 1)
            update_tree(p, st)
            continue
        _advance(p, now, f)
        _advance(q, now, f)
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
            scan(s, now, st, geo, -1, 1, -1, 1)
            predict_crossing(s, now, st, geo)
            update_tree(s, st)
    return 0, now, done, -1, -1, 0.0
