"""HDF5 output of MD runs in H5MD layout, and checkpoints.

Run file (one per run; samples appended in blocks, see :class:`H5MDWriter`)::

    h5md/                      attrs version = [1, 1]; author/ and creator/ with name (and version),
                               fixed-length strings as the specification requires
    parameters/                the scene (attributes) and package versions
    particles/all/box          attrs dimension = 2, boundary = [periodic, periodic]; edges = [L, L]
    particles/all/position     {step, time, value (n_snapshots, N, 2)}   only if snapshots were asked
    particles/all/velocity     idem
    observables/temperature, a2, a3, collisions_per_particle   {step, time, value}
                               (one step and one time dataset, hard-linked into every series)
    observables/momentum       value (n_samples, 2)
    observables/modes/<name>   value (n_samples, 2) = (cos, sin) components, see observables.MODES

``step`` is the number of collisions, ``time`` the absolute time.

Checkpoint file: every state array of :meth:`EDMD.get_state` as a dataset, the scalars as
attributes, plus the number of samples already written and the scene's md section (attribute
``scene``, JSON); written whole and renamed atomically.
"""

import json

import h5py
import numpy as np

from .. import __version__
from ..io import Series, atomic_h5, write_parameters
from ..params import check_int
from . import observables
from .engine import EDMD

SCENE_ATTR = "scene"


class H5MDWriter:
    """Appends samples of an :class:`EDMD` run to an open HDF5 file in H5MD layout.

    Samples are buffered and written (and the file flushed) ``flush_every`` at a time, and by
    :meth:`flush`: a run killed hard (no Python cleanup) loses at most its last ``flush_every``
    samples; the scene runner flushes before every checkpoint and on any exception.
    With ``resume_samples`` / ``resume_snapshots`` the series already in the file are reopened
    and truncated to that many entries (restart from a checkpoint).
    """

    def __init__(self, h5, sim, parameters, *, resume_samples=None, resume_snapshots=0, flush_every=256):
        self.h5 = h5
        if resume_samples is None:
            _write_header(h5, sim, parameters)
            make = lambda group, name, shape=(): Series(h5.require_group(group), name, shape)  # noqa: E731
        else:
            make = lambda group, name, shape=(): Series.reopen(  # noqa: E731
                h5[group], name, resume_snapshots if group == "particles/all" else resume_samples)
        # (series, columns of the flat sample): tau first, then observables.sample_flat's layout
        names = ("collisions_per_particle", *observables.SCALARS)
        self._series = [(make("observables", name), 1 + observables.SCALARS.index(name) if i else 0)
                        for i, name in enumerate(names)]
        momentum = slice(1 + observables.MOMENTUM, 3 + observables.MOMENTUM)
        self._series.append((make("observables", "momentum", (2,)), momentum))
        for m, name in enumerate(observables.MODES):
            start = 1 + observables.FIRST_MODE + 2 * m
            self._series.append((make("observables/modes", name, (2,)), slice(start, start + 2)))
        if resume_samples is None:  # one step and one time dataset, hard-linked into every series (H5MD 1.1)
            clock = self._series[0][0]
            for series, _ in self._series[1:]:
                for name in ("step", "time"):
                    del series.group[name]
                    series.group[name] = getattr(clock, name)
                series.step, series.time = clock.step, clock.time
        self._buffer = np.empty((check_int("flush_every", flush_every, 1), 1 + observables.SIZE))
        self._steps, self._times = np.empty(len(self._buffer), np.int64), np.empty(len(self._buffer))
        self._pending = 0
        self._snapshots = None
        if resume_snapshots or "particles/all/position" in h5:
            self._snapshots = [make("particles/all", name, (sim.N, 2)) for name in ("position", "velocity")]

    @property
    def n_samples(self):
        """Samples taken so far (on disk and buffered)."""
        return len(self._series[0][0]) + self._pending

    @property
    def n_snapshots(self):
        return 0 if self._snapshots is None else len(self._snapshots[0])

    def sample(self, sim):
        """Buffer tau, T, a2, a3, momentum and every mode at the current state."""
        row = self._pending
        self._buffer[row, 0] = sim.tau
        self._buffer[row, 1:] = sim.observables()
        self._steps[row], self._times[row] = sim.collisions, sim.time
        self._pending += 1
        if self._pending == len(self._buffer):
            self.flush()

    def flush(self):
        """Write the buffered samples and flush the file."""
        m = self._pending
        if m:
            (clock, columns), *others = self._series
            n = len(clock)
            clock.extend(self._steps[:m], self._times[:m], self._buffer[:m, columns])
            for series, columns in others:  # their step and time are the clock's
                series.value.resize(n + m, axis=0)
                series.value[n:] = self._buffer[:m, columns]
            self._pending = 0
        self.h5.flush()

    def snapshot(self, sim):
        """Append positions and velocities (particles/all)."""
        if self._snapshots is None:
            group = self.h5.require_group("particles/all")
            self._snapshots = [Series(group, name, (sim.N, 2)) for name in ("position", "velocity")]
        for series, value in zip(self._snapshots, sim.state()):
            series.append(sim.collisions, sim.time, value)


def _write_header(h5, sim, parameters):
    meta = h5.require_group("h5md")
    meta.attrs["version"] = np.array([1, 1])
    meta.require_group("author").attrs["name"] = np.bytes_("confgas")   # bytes: fixed-length strings (H5MD)
    creator = meta.require_group("creator")
    creator.attrs["name"], creator.attrs["version"] = np.bytes_("confgas.md"), np.bytes_(__version__)
    write_parameters(h5, parameters)
    box = h5.require_group("particles/all/box")
    box.attrs["dimension"] = 2
    box.attrs["boundary"] = np.array([b"periodic", b"periodic"])
    box.create_dataset("edges", data=[sim.box, sim.box])


def write_checkpoint(path, sim, *, scene=None, **counters):
    """Save the complete simulation state, integer ``counters`` and, if given, the ``scene``
    dict (as JSON, read back by :func:`checkpoint_scene`); atomic rename."""
    with atomic_h5(path) as h5:
        if scene is not None:
            h5.attrs[SCENE_ATTR] = json.dumps(scene, sort_keys=True)
        for name, value in sim.get_state().items():
            if isinstance(value, np.ndarray):
                h5.create_dataset(name, data=value)
            else:
                h5.attrs[name] = value
        for name, value in counters.items():
            h5.attrs["counter_" + name] = int(value)


def read_checkpoint(path):
    """Return ``(sim, counters)`` saved by :func:`write_checkpoint`."""
    with h5py.File(path, "r") as h5:
        state = {name: h5[name][()] for name in h5}
        state.update((k, v) for k, v in h5.attrs.items() if not k.startswith("counter_") and k != SCENE_ATTR)
        counters = {k[len("counter_"):]: int(v) for k, v in h5.attrs.items() if k.startswith("counter_")}
    return EDMD.from_state(state), counters


def checkpoint_scene(path):
    """The scene dict stored by :func:`write_checkpoint`, or None if the checkpoint has none."""
    with h5py.File(path, "r") as h5:
        text = h5.attrs.get(SCENE_ATTR)
    return None if text is None else json.loads(text)
