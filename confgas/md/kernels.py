"""Numba kernels of the event-driven loop: cell lists, event prediction, calendar, main loop.

Scheme (one pending event per particle, O(N) memory):

* Disks (m = sigma = 1) move on straight lines between events. Positions are advanced lazily:
  particle ``p`` stores its position at its own local time ``tloc[p]``.
* The box is cut into ``ncell x ncell`` cells of side ``w >= sigma`` with ``ncell >= 4``, so a
  pair can touch only from the same or adjacent cells and the minimum image is the colliding
  image. Each cell holds a doubly linked list of its particles; the cell index is authoritative
  (it changes only at cell-crossing events), positions may sit a round-off outside it.
* Each particle stores its earliest predicted collision (``tc``, ``partner`` and the partner's
  collision counter ``pcount`` at prediction time) and its next cell crossing (``tx``,
  ``xdir``). The calendar is a complete binary tree (tournament tree) over ``tev = min(tc, tx)``.
* Lazy invalidation: a collision whose partner has collided since it was predicted
  (``count[partner] != pcount[p]``) is stale; when it comes up, the particle is re-predicted.
* After a collision both particles scan the 3 x 3 cells around them; after a crossing the particle
  keeps its pending collision and scans only the 3 newly adjacent cells. Every possible pair event
  is thereby held by at least one of its two particles at a time no later than the event itself.

State tuple ``st = (pos, vel, tloc, cell, head, nxt, prv, count, tc, partner, pcount, tx, xdir,
tev, tree)``; geometry tuple ``geo = (L, ncell, w)``.
"""

import math

import numpy as np
from numba import njit

from .collision import collide

INF = math.inf
# crossing directions: +x, -x, +y, -y
_DX = np.array([1, -1, 0, 0])
_DY = np.array([0, 0, 1, -1])


STATE_FIELDS = ("pos", "vel", "tloc", "cell", "head", "nxt", "prv", "count", "tc", "partner", "pcount", "tx", "xdir", "tev", "tree")


def allocate_state(n, ncell):
    """Empty state arrays for ``n`` particles in ``ncell x ncell`` cells (see module docstring)."""
    m = 1 << max(1, (n - 1).bit_length())  # number of tree leaves, a power of two >= n
    tev = np.full(m, INF)
    return (
        np.zeros((n, 2)),  # pos
        np.zeros((n, 2)),  # vel
        np.zeros(n),  # tloc
        np.zeros(n, np.int64),  # cell
        np.full(ncell * ncell, -1, np.int64),  # head
        np.full(n, -1, np.int64),  # nxt
        np.full(n, -1, np.int64),  # prv
        np.zeros(n, np.int64),  # count
        np.full(n, INF),  # tc
        np.full(n, -1, np.int64),  # partner
        np.zeros(n, np.int64),  # pcount
        np.full(n, INF),  # tx
        np.zeros(n, np.int64),  # xdir
        tev,
        np.zeros(2 * m, np.int64),  # tree
    )


@njit(cache=True)
def _min_image(d, L):
    if d > 0.5 * L:
        return d - L
    if d < -0.5 * L:
        return d + L
    return d


@njit(cache=True)
def predict_pair(p, q, now, pos, vel, tloc, L):
    """Time (>= now) at which disks p and q touch while approaching, or inf."""
    dx = _min_image(pos[p, 0] + vel[p, 0] * (now - tloc[p]) - pos[q, 0] - vel[q, 0] * (now - tloc[q]), L)
    dy = _min_image(pos[p, 1] + vel[p, 1] * (now - tloc[p]) - pos[q, 1] - vel[q, 1] * (now - tloc[q]), L)
    dvx = vel[p, 0] - vel[q, 0]
    dvy = vel[p, 1] - vel[q, 1]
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
    pos, vel, tloc, cell, head, nxt, _, count, tc, partner, pcount = st[:11]
    L, ncell = geo[0], geo[1]
    cx, cy = cell[p] % ncell, cell[p] // ncell
    for ix in range(cx + x0, cx + x1 + 1):
        for iy in range(cy + y0, cy + y1 + 1):
            q = head[(ix % ncell) + ncell * (iy % ncell)]
            while q >= 0:
                if q != p:
                    t = predict_pair(p, q, now, pos, vel, tloc, L)
                    if t < tc[p]:
                        tc[p], partner[p], pcount[p] = t, q, count[q]
                q = nxt[q]


@njit(cache=True)
def predict_crossing(p, now, st, geo):
    """Set p's next cell-crossing time and direction."""
    pos, vel, tloc, cell, tx, xdir = st[0], st[1], st[2], st[3], st[11], st[12]
    ncell, w = geo[1], geo[2]
    cx, cy = cell[p] % ncell, cell[p] // ncell
    best, direction = INF, 0
    for axis, c in ((0, cx), (1, cy)):
        v = vel[p, axis]
        if v > 0.0:
            t = ((c + 1) * w - pos[p, axis]) / v
            if t < best:
                best, direction = t, 2 * axis
        elif v < 0.0:
            t = (c * w - pos[p, axis]) / v
            if t < best:
                best, direction = t, 2 * axis + 1
    tx[p] = max(tloc[p] + best, now)
    xdir[p] = direction


@njit(cache=True)
def update_tree(p, st):
    """Refresh p's calendar key and the tournament tree above its leaf."""
    tc, tx, tev, tree = st[8], st[11], st[13], st[14]
    tev[p] = min(tc[p], tx[p])
    k = (tev.shape[0] + p) >> 1
    while k >= 1:
        a, b = tree[2 * k], tree[2 * k + 1]
        tree[k] = a if tev[a] <= tev[b] else b
        k >>= 1


@njit(cache=True)
def _cell_insert(p, c, head, nxt, prv):
    nxt[p], prv[p] = head[c], -1
    if head[c] >= 0:
        prv[head[c]] = p
    head[c] = p


@njit(cache=True)
def _cell_remove(p, c, head, nxt, prv):
    if prv[p] >= 0:
        nxt[prv[p]] = nxt[p]
    else:
        head[c] = nxt[p]
    if nxt[p] >= 0:
        prv[nxt[p]] = prv[p]


@njit(cache=True)
def rebuild(st, geo):
    """Put every particle (positions at tloc = 0, inside the box) in its cell and predict all events."""
    pos, tloc, cell, head, nxt, prv, tc, tx, tev, tree = st[0], st[2], st[3], st[4], st[5], st[6], st[8], st[11], st[13], st[14]
    L, ncell, w = geo
    n = pos.shape[0]
    head[:] = -1
    for p in range(n - 1, -1, -1):  # insert in reverse so that lists run in index order
        cx = min(int(pos[p, 0] / w), ncell - 1)
        cy = min(int(pos[p, 1] / w), ncell - 1)
        cell[p] = cx + ncell * cy
        _cell_insert(p, cell[p], head, nxt, prv)
    for p in range(n):
        tc[p] = INF
        scan(p, 0.0, st, geo, -1, 1, -1, 1)
        predict_crossing(p, 0.0, st, geo)
        tev[p] = min(tc[p], tx[p])
    m = tev.shape[0]
    for k in range(m):
        tree[m + k] = k
    for k in range(m - 1, 0, -1):
        a, b = tree[2 * k], tree[2 * k + 1]
        tree[k] = a if tev[a] <= tev[b] else b


@njit(cache=True)
def synchronize(st, geo, now):
    """Advance every particle to ``now``, wrap into the box and restart the clock at 0."""
    pos, vel, tloc = st[0], st[1], st[2]
    L = geo[0]
    for p in range(pos.shape[0]):
        for a in range(2):
            x = (pos[p, a] + vel[p, a] * (now - tloc[p])) % L
            pos[p, a] = x if x < L else 0.0
        tloc[p] = 0.0
    rebuild(st, geo)


@njit(cache=True)
def _advance(p, now, pos, vel, tloc):
    pos[p, 0] += vel[p, 0] * (now - tloc[p])
    pos[p, 1] += vel[p, 1] * (now - tloc[p])
    tloc[p] = now


@njit(cache=True)
def _cross(p, now, st, geo):
    """Move p into the neighbouring cell in direction xdir[p] (wrapping at the box edge)."""
    pos, vel, tloc, cell, head, nxt, prv, xdir = st[0], st[1], st[2], st[3], st[4], st[5], st[6], st[12]
    L, ncell = geo[0], geo[1]
    _advance(p, now, pos, vel, tloc)
    d = xdir[p]
    cx, cy = cell[p] % ncell + _DX[d], cell[p] // ncell + _DY[d]
    if cx == ncell or cy == ncell:
        pos[p, d // 2] -= L
    elif cx < 0 or cy < 0:
        pos[p, d // 2] += L
    _cell_remove(p, cell[p], head, nxt, prv)
    cell[p] = (cx % ncell) + ncell * (cy % ncell)
    _cell_insert(p, cell[p], head, nxt, prv)
    # newly adjacent row or column of cells: 2 cells ahead of the old one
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
    disks at rest); ``done`` is the number of collisions processed. Collision ``k`` is logged
    in ``log_*[k]`` when the log arrays are long enough (pass length-0 arrays for no log).
    """
    pos, vel, tloc, count, tc, partner, pcount, tx, tev, tree = st[0], st[1], st[2], st[7], st[8], st[9], st[10], st[11], st[13], st[14]
    L = geo[0]
    n = pos.shape[0]
    energy = 0.5 * np.sum(vel * vel) if collapse_tol > 0.0 else 0.0
    done = 0
    while done < n_coll:
        p = tree[1]
        now = tev[p]
        if now == INF:
            return 2, now, done, -1, -1, 0.0  # nothing will ever happen (all particles at rest)
        if tx[p] <= tc[p]:
            _cross(p, now, st, geo)
            update_tree(p, st)
            continue
        q = partner[p]
        if count[q] != pcount[p]:  # stale: the partner has collided since the prediction
            tc[p] = INF
            scan(p, now, st, geo, -1, 1, -1, 1)
            update_tree(p, st)
            continue
        _advance(p, now, pos, vel, tloc)
        _advance(q, now, pos, vel, tloc)
        dx = _min_image(pos[p, 0] - pos[q, 0], L)
        dy = _min_image(pos[p, 1] - pos[q, 1], L)
        r = math.sqrt(dx * dx + dy * dy)
        e_before = vel[p, 0] ** 2 + vel[p, 1] ** 2 + vel[q, 0] ** 2 + vel[q, 1] ** 2
        g_n = collide(vel, p, q, dx / r, dy / r, alpha, delta)
        energy += 0.5 * (vel[p, 0] ** 2 + vel[p, 1] ** 2 + vel[q, 0] ** 2 + vel[q, 1] ** 2 - e_before)
        if done < log_t.shape[0]:
            log_t[done], log_i[done], log_j[done], log_gn[done] = now, min(p, q), max(p, q), g_n
        done += 1
        count[p] += 1
        count[q] += 1
        if g_n * g_n < collapse_tol * collapse_tol * 2.0 * energy / n:
            return 1, now, done, min(p, q), max(p, q), g_n
        for s in (p, q):
            tc[s] = INF
            scan(s, now, st, geo, -1, 1, -1, 1)
            predict_crossing(s, now, st, geo)
            update_tree(s, st)
    return 0, now, done, -1, -1, 0.0
