"""The :class:`EDMD` simulation object: validated input, the event loop, state and checkpoints.

Units m = sigma = 1. The clock of the event loop restarts at 0 at every synchronisation
(every ``sync_every`` collisions, a fixed schedule, so chunking ``run`` calls never changes the
trajectory); the absolute time is kept apart as ``offset + clock``. This keeps event times of the
order of the time since the last synchronisation even after ``T`` has dropped 1e7-fold.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..errors import UnphysicalStateError
from ..params import check_alpha, check_int, check_nonnegative, check_range
from . import initial, kernels, observables

COLLAPSE_TOL = 1e-7
# default cell side CELL_DENSITY/n: the fastest within ~5 % at n = 0.05-0.5, N = 2e3-1e5 (1/sqrt(n), the
# earlier default, was 4-25 % slower at n >= 0.1); it balances the cell crossings (~ lambda/w per free
# path) against the disks scanned (~ n w^2)
CELL_DENSITY = 0.2


@dataclass(frozen=True)
class EventLog:
    """Collisions of one :meth:`EDMD.run`: absolute ``time``, pair ``i < j`` and the normal
    relative velocity ``g_n < 0`` before the collision (``n_hat`` from j to i)."""

    time: np.ndarray
    i: np.ndarray
    j: np.ndarray
    g_n: np.ndarray


class EDMD:
    """Event-driven MD of inelastic hard disks with the Delta collision rule (2.1)-(2.2).

    Args:
        positions: array of shape (N, 2) in ``[0, box)``, no overlaps.
        velocities: array of shape (N, 2).
        box: side ``L`` of the periodic square (``L >= 4``: at least 4 x 4 cells of side >= 1).
        alpha: coefficient of normal restitution, ``0 < alpha <= 1``.
        delta: the speed ``Delta >= 0`` added to the normal relative velocity.
        cell_size: minimal cell side, in ``[1, box/4]``; default ``CELL_DENSITY / n`` (0.57 dilute
            mean free paths) clamped to that range, i.e. ``min(max(1, 0.2/n), box/4)``.
        sync_every: collisions between synchronisations of all particles (default ``20 N``).
        collapse_tol: for ``Delta = 0, alpha < 1``, a collision with ``|g_n|`` below
            ``collapse_tol * v_rms`` is taken as inelastic collapse and raises
            :class:`~confgas.errors.UnphysicalStateError` (a Maxwell gas does this with
            probability ~ collapse_tol^2 / 2 per collision).
    """

    def __init__(self, positions, velocities, box, alpha=1.0, delta=0.0, *, cell_size=None,
                 sync_every=None, collapse_tol=COLLAPSE_TOL):
        pos, vel, box = _checked_state(positions, velocities, box)
        n = len(pos)
        self.alpha = check_alpha(alpha)
        self.delta = float(check_nonnegative("delta", delta))
        density = n / box**2
        if cell_size is None:
            cell_size = min(max(1.0, CELL_DENSITY / density), box / 4)
        cell_size = float(check_range("cell_size", cell_size, 1.0, box / 4))
        self.sync_every = check_int("sync_every", 20 * n if sync_every is None else sync_every, 1)
        self.collapse_tol = float(check_nonnegative("collapse_tol", collapse_tol))
        ncell = int(box // cell_size)
        self._geo = (box, ncell, box / ncell)
        self._st = kernels.allocate_state(n, ncell)
        self._st[0][:, kernels.X:kernels.Y + 1], self._st[0][:, kernels.VX:kernels.VY + 1] = pos, vel
        self._ids = np.arange(n)  # internal slot -> disk number given by the caller
        self._clock, self._offset, self._collisions = 0.0, 0.0, 0
        self._rebuild()

    @classmethod
    def random(cls, N, density, T0=1.0, seed=0, *, mode=None, **kwargs):
        """Random initial state (:func:`~confgas.md.initial.random_state`): uniform disks,
        Gaussian velocities at ``T0`` with zero momentum, an optional
        :class:`~confgas.md.initial.ImposedMode`; ``kwargs`` go to the constructor."""
        pos, vel, box = initial.random_state(N, density, T0, seed, mode)
        return cls(pos, vel, box, **kwargs)

    # ---- state -------------------------------------------------------------------------------
    @property
    def N(self):
        return self._st[0].shape[0]

    @property
    def box(self):
        return self._geo[0]

    @property
    def time(self):
        """Absolute time since the start of the run."""
        return self._offset + self._clock

    @property
    def collisions(self):
        """Number of collisions so far."""
        return self._collisions

    @property
    def tau(self):
        """Collisions per particle, ``2 collisions / N``."""
        return 2.0 * self._collisions / self.N

    @property
    def positions(self):
        """Positions at the current time, wrapped into ``[0, box)`` (a copy)."""
        return self.state()[0]

    def state(self):
        """Positions at the current time (wrapped into ``[0, box)``) and velocities, copies in the
        caller's numbering, from one pass over the disks."""
        pos, vel = np.empty((self.N, 2)), np.empty((self.N, 2))
        kernels.current_state(self._st[0], self.box, self._clock, self._ids, pos, vel)
        return pos, vel

    @property
    def nbytes(self):
        """Memory held by the simulation state (O(N): a 64- and a 32-byte row per disk, cells, calendar)."""
        return sum(a.nbytes for a in self._st) + self._ids.nbytes

    @property
    def event_counts(self):
        """Events of the run so far besides the collisions: cell crossings, stale predictions
        (re-predicted when they came up), overflow disks filed again and re-timings of the calendar
        (docs/md.md#event-loop), as a dict of ints."""
        cal = self._st[4]
        return {name: int(cal[i]) for name, i in kernels.EVENT_COUNTS.items()}

    @property
    def velocities(self):
        """Velocities (a copy)."""
        return self.state()[1]

    def observables(self):
        """All observables of the current state in one pass, as the flat vector of
        :func:`~confgas.md.observables.sample_flat` (:func:`~confgas.md.observables.unpack` gives
        the dict)."""
        f, out = self._st[0], np.empty(observables.SIZE)
        observables.sample_flat(f[:, kernels.X], f[:, kernels.Y], f[:, kernels.VX], f[:, kernels.VY],
                                f[:, kernels.TLOC], self._clock, self.box, out)
        return out

    # ---- dynamics ----------------------------------------------------------------------------
    def run(self, collisions, record_events=False):
        """Advance by ``collisions`` collisions; return an :class:`EventLog` (empty unless
        ``record_events``). The state then sits at the time of the last collision."""
        collisions = check_int("collisions", collisions, 0)
        size = collisions if record_events else 0
        log = EventLog(np.empty(size), np.empty(size, np.int64), np.empty(size, np.int64), np.empty(size))
        tol = self.collapse_tol if (self.delta == 0.0 and self.alpha < 1.0) else 0.0
        done = 0
        while done < collisions:
            chunk = min(collisions - done, self.sync_every - self._collisions % self.sync_every)
            views = [a[done:] if record_events else a for a in (log.time, log.i, log.j, log.g_n)]
            status, clock, ran, i, j, g_n = kernels.run_events(
                *self._st, *self._geo, self.alpha, self.delta, self._clock, chunk, tol, *views
            )
            if record_events:
                log.time[done:done + ran] += self._offset
                i_log, j_log = self._ids[log.i[done:done + ran]], self._ids[log.j[done:done + ran]]
                log.i[done:done + ran], log.j[done:done + ran] = np.minimum(i_log, j_log), np.maximum(i_log, j_log)
            self._clock = clock
            self._collisions += ran
            done += ran
            if status == 2:
                raise UnphysicalStateError("no further event: every disk is at rest", self.time)
            if status == 1:
                i, j = sorted((int(self._ids[i]), int(self._ids[j])))
                raise UnphysicalStateError(
                    f"inelastic collapse: disks {i} and {j} collided with normal relative speed "
                    f"|g_n| = {abs(g_n):.3g} < {self.collapse_tol:g} v_rms (with Delta = 0 and "
                    f"alpha < 1 a cluster can collide infinitely often in finite time; use "
                    f"delta > 0 or alpha = 1)",
                    self.time, f"disks {i}, {j} after {self._collisions} collisions",
                )
            if self._collisions % self.sync_every == 0:
                self.synchronize()
        return log

    def synchronize(self):
        """Advance all disks to the current time, restart the clock at 0, re-predict all events.

        Called on the fixed schedule of ``sync_every`` collisions by :meth:`run`."""
        kernels.advance_all(self._st[0], self.box, self._clock)
        self._offset += self._clock
        self._clock = 0.0
        self._rebuild()

    def _rebuild(self):
        """Predict all events from the positions at clock 0, then number the disks in cell order
        (neighbours next to each other in memory; the events to come unchanged, bit for bit).
        Renumbering every N collisions as well did not change the cost at N = 2e3-1e6 beyond the
        run-to-run noise (+4 % at 2e3 for the calls, -3 to +2 % at 1e4-1e6)."""
        kernels.rebuild(*self._st, *self._geo)
        self.renumber(kernels.cell_order(self._st[2], self.N))

    def renumber(self, order):
        """Move the disk in slot ``order[i]`` to slot ``i`` (:func:`~confgas.md.kernels.renumber`);
        the trajectory and everything the caller sees are unchanged."""
        f, k, cells, bucket = self._st[:4]
        kernels.renumber(f, k, cells, bucket, np.asarray(order, np.int64))
        self._ids = self._ids[order]

    # ---- checkpoints ---------------------------------------------------------------------------
    def get_state(self):
        """Everything needed to continue the trajectory bit for bit, as a dict of arrays."""
        state = dict(zip(kernels.STATE_FIELDS, (a.copy() for a in self._st)), ids=self._ids.copy())
        state.update(box=self.box, ncell=self._geo[1], alpha=self.alpha, delta=self.delta,
                     clock=self._clock, offset=self._offset, collisions=self._collisions,
                     sync_every=self.sync_every, collapse_tol=self.collapse_tol)
        return state

    @classmethod
    def from_state(cls, state):
        """Rebuild a simulation from :meth:`get_state` output (no re-prediction: bit for bit)."""
        missing = [name for name in kernels.STATE_FIELDS if name not in state]
        if missing:
            raise ValueError(f"state: no {missing} (a checkpoint of an older event-loop layout?); "
                             f"expected {list(kernels.STATE_FIELDS)}")
        if np.shape(state["k"])[1:] != (kernels.K_COLUMNS,):
            raise ValueError(f"state: k has shape {np.shape(state['k'])}, the event loop keeps "
                             f"{kernels.K_COLUMNS} columns (a checkpoint of an older event-loop layout?)")
        if np.shape(state["cal"]) != (kernels.CAL_ENTRIES,):
            raise ValueError(f"state: cal has shape {np.shape(state['cal'])}, the calendar keeps "
                             f"{kernels.CAL_ENTRIES} entries (a checkpoint of an older event-loop layout?)")
        self = cls.__new__(cls)
        self.alpha, self.delta = float(state["alpha"]), float(state["delta"])
        self.sync_every, self.collapse_tol = int(state["sync_every"]), float(state["collapse_tol"])
        box, ncell = float(state["box"]), int(state["ncell"])
        self._geo = (box, ncell, box / ncell)
        self._st = tuple(np.array(state[name]) for name in kernels.STATE_FIELDS)
        self._ids = np.array(state["ids"])
        self._clock, self._offset = float(state["clock"]), float(state["offset"])
        self._collisions = int(state["collisions"])
        return self


def _checked_state(positions, velocities, box):
    """Validated float copies of the initial state (ValueError naming what is wrong)."""
    pos = np.array(positions, dtype=float)
    vel = np.array(velocities, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"positions must have shape (N, 2), got {pos.shape}")
    check_int("N (number of disks)", pos.shape[0], 2)
    if vel.shape != pos.shape:
        raise ValueError(f"velocities must have shape {pos.shape}, got {vel.shape}")
    for name, arr in (("positions", pos), ("velocities", vel)):
        if not np.all(np.isfinite(arr)):
            k = int(np.argmin(np.all(np.isfinite(arr), axis=1)))
            raise ValueError(f"{name} of disk {k} = {arr[k]} are not finite")
    box = float(check_range("box", box, 4.0, math.inf, hi_open=True))
    check_range("positions", pos, 0.0, box, hi_open=True)
    _check_no_overlap(pos, box)
    return pos, vel, box


def _check_no_overlap(pos, box):
    """Raise a ValueError naming the first disk that overlaps an earlier one."""
    n = pos.shape[0]
    ncell = max(1, int(box))
    out = np.empty_like(pos)
    head, nxt = np.full(ncell * ncell, -1, np.int64), np.empty(n, np.int64)
    placed = initial._place(pos, box, n, out, 0, head, nxt, ncell)
    if placed < n:
        moved = np.any(out[:placed] != pos[:placed], axis=1)  # accepted disks shift past a rejected one
        k = int(np.argmax(moved)) if moved.any() else placed
        d = pos[:k] - pos[k]
        d -= box * np.round(d / box)
        dist = np.hypot(d[:, 0], d[:, 1])
        j = int(np.argmin(dist))
        raise ValueError(
            f"positions: disks {j} and {k} overlap (distance {dist[j]:.6g} < sigma = 1)"
        )
