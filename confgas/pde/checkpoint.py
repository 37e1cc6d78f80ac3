"""Checkpoints of a PDE run (docs/hydrodynamics.md#checkpoints-and-restart): what :func:`confgas.pde.run.run`
needs to continue an interrupted run bit for bit.

At every sample, after the samples are on disk, ``<run>_checkpoint.h5`` is replaced atomically (written
beside it, then renamed) by one holding the state, its time ``t``, the interrupt time ``t_next`` the sample
answered (the samples' clock: py-pde adds the interval to it), the solver's step proposal ``dt`` (the adaptive
solvers' only memory between samples), the state of the noise generator, the number of samples, snapshots
and steps so far, and the run's parameters (JSON).  A killed run thus loses at most one sample interval.
"""

import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
from pde.trackers.base import TrackerBase
from pde.trackers.interrupts import ConstantInterrupts

from ..io import atomic_h5

SUFFIX = "_checkpoint.h5"


def checkpoint_path(path) -> Path:
    """The checkpoint of the run file ``path`` (``pde.h5`` -> ``pde_checkpoint.h5``)."""
    path = Path(path)
    return path.with_name(path.name.removesuffix(".h5") + SUFFIX)


@dataclass(frozen=True)
class Checkpoint:
    """One checkpoint (module docstring); ``rng`` the noise generator's ``bit_generator.state`` or None."""

    data: np.ndarray
    t: float
    t_next: float
    dt: float | None
    samples: int
    snapshots: int
    steps: int
    rng: dict | None
    parameters: dict


def write(path, ckpt: Checkpoint):
    """Write ``ckpt`` to ``path`` atomically (a killed writer leaves the previous checkpoint)."""
    with atomic_h5(path) as h5:
        h5["data"] = ckpt.data
        h5.attrs.update(t=ckpt.t, t_next=ckpt.t_next, dt=np.nan if ckpt.dt is None else ckpt.dt,
                        samples=ckpt.samples, snapshots=ckpt.snapshots, steps=ckpt.steps,
                        rng=json.dumps(ckpt.rng), parameters=json.dumps(ckpt.parameters, sort_keys=True))


def read(path) -> Checkpoint:
    with h5py.File(path, "r") as h5:
        a = h5.attrs
        dt = float(a["dt"])
        return Checkpoint(h5["data"][()], float(a["t"]), float(a["t_next"]), None if np.isnan(dt) else dt,
                          int(a["samples"]), int(a["snapshots"]), int(a["steps"]), json.loads(a["rng"]),
                          json.loads(a["parameters"]))


class CheckpointTracker(TrackerBase):
    """Write a :class:`Checkpoint` at each interrupt; list it after the tracker that writes the samples
    (``samples``: that :class:`~confgas.pde.storage.H5Tracker`), so that a checkpoint never runs ahead of
    the run file."""

    def __init__(self, path, samples, parameters, interrupts, steps_before=0):
        super().__init__(interrupts=interrupts)
        self.path, self.samples, self.parameters, self.steps_before = Path(path), samples, parameters, steps_before
        self.solver_info = {}
        self.skip = isinstance(self.interrupt, ResumedInterrupts)

    def initialize(self, field, info=None):
        self.solver_info = (info or {}).get("solver", {})
        return super().initialize(field, info)

    def handle(self, field, t):
        if self.skip:   # the resumed run's first interrupt: this checkpoint is on disk
            self.skip = False
            return
        rng = self.solver_info.get("rng")
        write(self.path, Checkpoint(field.data, float(t), float(self.interrupt._t_next), self.solver_info.get("dt"),
                                    self.samples.count, self.samples.snapshot_count,
                                    self.steps_before + int(self.solver_info.get("steps", 0)),
                                    None if rng is None else rng.bit_generator.state, self.parameters))


class ResumedInterrupts(ConstantInterrupts):
    """Interrupts every ``dt`` that go on from a checkpoint's ``t_next``, to the last bit (py-pde's own would
    restart the sum at the resumed time). The first is the checkpoint's own, at the resumed time: py-pde's
    controller handles its trackers there before the first step (with a tolerance of half a step, which
    would otherwise fire the next interrupt early), and the trackers that write skip it (it is on disk)."""

    def __init__(self, dt, t_next):
        super().__init__(dt)
        self.resumed_from = float(t_next)

    def initialize(self, t):
        self._t_next = self.resumed_from
        return self._t_next

    def copy(self):
        return ResumedInterrupts(self.dt, self.resumed_from)
