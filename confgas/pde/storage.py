"""HDF5 output of a PDE run: a py-pde tracker that appends samples and flushes each one.

Layout (group ``pde/`` of the run file; every series is ``{step, time, value}``, time = s):

* attributes: units, scheme, solver, box, shape, alpha, delta_star0, status;
* ``wavevectors`` (K, 2), in units 1/l; ``x``, ``y``: cell centres (units l);
* ``modes``: value (K, 4) complex, amplitudes of ``MODE_FIELDS`` = (rho, w_par, w_perp, theta)
  (convention of :mod:`confgas.pde.modes`), at every sample;
* ``reference``: value (2,) = (Delta*_H(s), T_H(s)/T_H(0));
* ``totals``: value (4,) = integrals over the box of (N, M_x, M_y, E) (units n_H l^2 ...);
* ``fields`` (only if snapshots are requested): value (4, nx, ny) = (rho, w_x, w_y, theta).
"""

import numpy as np
from pde.trackers.base import TrackerBase

from ..io import Series
from .modes import MODE_FIELDS, check_wavevector, mode_amplitudes, primitive_fields

UNITS = ("lengths in l = 1/(n_H sigma), wavevectors in 1/l, time s = collisions (seed (2.15)); "
         "fields scaled by the homogeneous reference: rho = n/n_H - 1, omega = u/v0_H(s), "
         "theta = T/T_H(s) - 1 (seed (2.12)-(2.14))")


class H5Tracker(TrackerBase):
    """Append mode amplitudes (and optionally field snapshots) to ``group`` at each interrupt.

    Args:
        group: an open h5py group (``pde/``).
        pde: the :class:`~confgas.pde.model.ConfinedGasPDE` (for the reference state).
        grid: the simulation grid.
        wavevectors: list of wavevectors to project on.
        interrupts: py-pde interrupt specification for the samples.
        snapshots: also store the fields at every ``snapshots``-th sample (0: never).
    """

    def __init__(self, group, pde, grid, wavevectors, interrupts=1.0, snapshots=0):
        super().__init__(interrupts=interrupts)
        self.pde, self.grid = pde, grid
        self.wavevectors = [check_wavevector(grid, k) for k in wavevectors]
        self.snapshots = int(snapshots)
        group["wavevectors"] = np.array(self.wavevectors).reshape(-1, 2)
        x, y = np.moveaxis(grid.cell_coords, -1, 0)
        group["x"], group["y"] = x[:, 0], y[0]
        self.modes = Series(group, "modes", (len(self.wavevectors), 4), dtype=complex)
        self.modes.value.attrs["fields"] = ",".join(MODE_FIELDS)
        self.reference = Series(group, "reference", (2,))
        self.reference.value.attrs["fields"] = "delta_star_H,T_H/T_H(0)"
        self.totals = Series(group, "totals", (4,))
        self.totals.value.attrs["fields"] = "N,M_x,M_y,E"
        self.fields = Series(group, "fields", (4, *grid.shape)) if self.snapshots else None
        if self.fields is not None:
            self.fields.value.attrs["fields"] = "rho,w_x,w_y,theta"
        self.count = 0

    def handle(self, field, t):
        u = field.data
        d_h = self.pde.delta_h(t)
        self.modes.append(self.count, t, mode_amplitudes(u, self.grid, self.wavevectors))
        self.reference.append(self.count, t, [d_h, (self.pde.delta_star0 / d_h) ** 2])
        self.totals.append(self.count, t, u.sum(axis=(1, 2)) * float(np.prod(self.grid.discretization)))
        if self.fields is not None and self.count % self.snapshots == 0:
            self.fields.append(self.count, t, np.array(primitive_fields(u)))
        self.count += 1
