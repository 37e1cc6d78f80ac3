"""HDF5 output of a PDE run: a py-pde tracker that appends samples and flushes each one.

Run file ``pde.h5``, group ``pde/`` (every series is ``{step, time, value}``, time = s):

* attributes: units, scheme, solver, box, shape, alpha, delta_star0, status, ``snapshots`` (the
  name of the snapshot file, or ``""``); when complete ``steps``, ``compile_time``, ``solver_time`` and, for
  the weno scheme's noise, ``noise_limited`` of ``noise_faces`` (the limited faces, docs/fluctuations.md);
* ``wavevectors`` (K, 2), in units 1/l; ``x``, ``y``: cell centres (units l);
* ``modes``: value (K, 4) complex, amplitudes of ``MODE_FIELDS`` = (rho, w_par, w_perp, theta)
  (convention of :mod:`confgas.pde.modes`), at every sample;
* ``reference``: value (2,) = (Delta*_H(s), T_H(s)/T_H(0));
* ``totals``: value (4,) = integrals over the box of (N, M_x, M_y, E) (units n_H l^2 ...).

Snapshot file ``pde_fields.h5`` (only if snapshots are requested; :func:`snapshots_path`): a py-pde
:class:`pde.FileStorage` of the FieldCollection ``[rho, w, theta]`` (scalar, vector, scalar) at
every ``snapshots``-th sample, so ``pde.FileStorage(path)``, ``pde.movie`` and
``pde.plot_kymograph`` read it as it is; its attributes (JSON, py-pde's ``info``) hold ``units``,
``fields``, the ``pde/`` attributes of the run file and the run's ``parameters``.  It is written as
``pde_fields.h5.part``, closed after every snapshot, and renamed by :meth:`H5Tracker.finish`
together with the run file.
"""

import json
import os
from pathlib import Path

import h5py
import numpy as np
from pde import FieldCollection, FileStorage, ScalarField, VectorField
from pde.trackers.base import TrackerBase

from ..io import Series
from .modes import MODE_FIELDS, check_wavevector, mode_amplitudes, primitive_fields

UNITS = ("lengths in l = 1/(n_H sigma), wavevectors in 1/l, time s with ds = (v0_H/l) dt (seed (2.15); "
         "about 2.51 collisions per particle per unit s); "
         "fields scaled by the homogeneous reference: rho = n/n_H - 1, omega = u/v0_H(s), "
         "theta = T/T_H(s) - 1 (seed (2.12)-(2.14))")
SNAPSHOT_FIELDS = {"rho": "n/n_H - 1", "w": "u/v0_H(s), components (w_x, w_y)", "theta": "T/T_H(s) - 1"}


def snapshots_path(run_path) -> Path:
    """The snapshot file beside a run file: ``pde.h5`` -> ``pde_fields.h5`` (``.part`` kept)."""
    run_path = Path(run_path)
    name, part = run_path.name.removesuffix(".part"), run_path.name.endswith(".part")
    return run_path.with_name(f"{Path(name).stem}_fields.h5" + (".part" if part else ""))


def snapshot_fields(grid, u) -> FieldCollection:
    """The FieldCollection ``[rho, w, theta]`` of the conservative state array ``u`` (4, nx, ny)."""
    rho, wx, wy, theta = primitive_fields(u)
    return FieldCollection([ScalarField(grid, rho, label="rho"), VectorField(grid, np.array([wx, wy]), label="w"),
                            ScalarField(grid, theta, label="theta")])


def attr_value(value):
    """An HDF5 attribute as a plain Python value (numpy scalars and arrays converted; the JSON text
    that :func:`confgas.io.write_attrs` stores for nested dicts and lists decoded)."""
    if isinstance(value, str) and value[:1] in "{[":
        try:
            return json.loads(value)
        except ValueError:
            return value
    return value.tolist() if isinstance(value, (np.ndarray, np.generic)) else value


class H5Tracker(TrackerBase):
    """Append mode amplitudes (and optionally field snapshots) to ``group`` at each interrupt.

    Args:
        group: an open h5py group (``pde/``) whose attributes are already set.
        pde: the :class:`~confgas.pde.model.ConfinedGasPDE` (for the reference state).
        grid: the simulation grid.
        wavevectors: list of wavevectors to project on.
        interrupts: py-pde interrupt specification for the samples.
        snapshots: also store the fields at every ``snapshots``-th sample (0: never).
        snapshot_path: the final name of the snapshot file (required if ``snapshots``).
    """

    def __init__(self, group, pde, grid, wavevectors, interrupts=1.0, snapshots=0, snapshot_path=None,
                 resume=None):
        super().__init__(interrupts=interrupts)
        self.pde, self.grid = pde, grid
        self.wavevectors = [check_wavevector(grid, k) for k in wavevectors]
        self.snapshots = int(snapshots)
        self.snapshot_path = Path(snapshot_path) if snapshot_path is not None else None
        if self.snapshots and self.snapshot_path is None:
            raise ValueError("H5Tracker: snapshots > 0 needs snapshot_path")
        if resume is None:
            self._start(group)
        else:
            self._resume(group, *resume)

    def _start(self, group):
        group["wavevectors"] = np.array(self.wavevectors).reshape(-1, 2)
        x, y = np.moveaxis(self.grid.cell_coords, -1, 0)
        group["x"], group["y"] = x[:, 0], y[0]
        self.modes = Series(group, "modes", (len(self.wavevectors), 4), dtype=complex)
        self.modes.value.attrs["fields"] = ",".join(MODE_FIELDS)
        self.reference = Series(group, "reference", (2,))
        self.reference.value.attrs["fields"] = "delta_star_H,T_H/T_H(0)"
        self.totals = Series(group, "totals", (4,))
        self.totals.value.attrs["fields"] = "N,M_x,M_y,E"
        group.attrs["snapshots"] = self.snapshot_path.name if self.snapshots else ""
        self.storage = None
        if self.snapshots:
            parameters = group.file["parameters"].attrs if "parameters" in group.file else {}
            info = {"units": UNITS, "fields": SNAPSHOT_FIELDS,
                    "run_file": Path(group.file.filename).name.removesuffix(".part"),
                    "pde": {k: attr_value(v) for k, v in group.attrs.items() if k not in ("status", "snapshots")},
                    "parameters": {k: attr_value(v) for k, v in parameters.items()}}
            # closed after every append, so an interrupted run keeps every snapshot taken
            self.storage = FileStorage(self._part(), info=info, keep_opened=False)
        self.count = self.snapshot_count = 0
        self._writing = self._skip = False

    def _resume(self, group, samples, snapshots):
        """Go on with the series of an interrupted run, cut back to its checkpoint's ``samples`` and
        ``snapshots`` (a kill between a sample and its checkpoint leaves one more on disk)."""
        self.modes, self.reference, self.totals = (Series.reopen(group, name, samples)
                                                   for name in ("modes", "reference", "totals"))
        self.storage = None
        if self.snapshots:
            with h5py.File(self._part(), "a") as h5:
                for name in ("times", "data"):
                    h5[name].resize(snapshots, axis=0)
            self.storage = FileStorage(self._part(), write_mode="append", keep_opened=False)
        self.count, self.snapshot_count = samples, snapshots
        self._writing, self._skip = False, True

    def _part(self):
        return self.snapshot_path.with_name(self.snapshot_path.name + ".part")

    def handle(self, field, t):
        if self._skip:   # a resumed run's first interrupt, at its checkpoint: that sample is on disk
            self._skip = False
            return
        u = field.data
        d_h = self.pde.delta_h(t)
        self.modes.append(self.count, t, mode_amplitudes(u, self.grid, self.wavevectors))
        self.reference.append(self.count, t, [d_h, (self.pde.delta_star0 / d_h) ** 2])
        self.totals.append(self.count, t, u.sum(axis=(1, 2)) * float(np.prod(self.grid.discretization)))
        if self.storage is not None and self.count % self.snapshots == 0:
            fields = snapshot_fields(self.grid, u)
            if not self._writing:   # the first snapshot of this process (py-pde then opens the file)
                self.storage.start_writing(fields)
                self._writing = True
            self.storage.append(fields, t)
            self.snapshot_count += 1
        self.count += 1

    def finish(self):
        """Rename the snapshot file to its final name (a run without snapshots removes a stale one).

        ``FileStorage.end_writing`` is not called: with ``keep_opened=False`` every append has
        already closed the file with all on disk (and py-pde 0.60's ``end_writing`` then fails).
        """
        if self.storage is None:
            if self.snapshot_path is not None:
                self.snapshot_path.unlink(missing_ok=True)
            return
        self.storage.close()
        os.replace(self.storage.filename, self.snapshot_path)
