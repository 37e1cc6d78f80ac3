"""HDF5 helpers shared by all components.

Conventions (one file per run):

* a run writes ``<name>.h5.part`` and renames it to ``<name>.h5`` once complete
  (:func:`open_run_file`), so a finished file is never half-written;
* time series grow by appending one sample at a time and are flushed after each sample
  (:class:`Series`), so an interrupted run keeps everything it sampled;
* small self-contained files (tables, caches) are written whole to a temporary name and renamed
  atomically (:func:`atomic_h5`);
* ``parameters/`` holds the run's parameters (as attributes) and ``parameters/versions`` the
  package versions (:func:`write_parameters`).
"""

import contextlib
import json
import os
import tempfile
from importlib import metadata
from pathlib import Path

import h5py
import numpy as np


def package_versions() -> dict[str, str]:
    """Versions of confgas and of the packages whose behaviour its results depend on."""
    out = {}
    for pkg in ("confgas", "numpy", "scipy", "numba", "py-pde", "h5py", "matplotlib"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def write_attrs(group: h5py.Group, attrs: dict) -> None:
    """Store a flat or nested dict as attributes (nested dicts and lists as JSON strings)."""
    for key, value in attrs.items():
        if isinstance(value, (dict, list, tuple)) and not _is_numeric_sequence(value):
            group.attrs[key] = json.dumps(value)
        elif value is None:
            group.attrs[key] = "None"
        else:
            group.attrs[key] = value


def _is_numeric_sequence(value) -> bool:
    return isinstance(value, (list, tuple)) and all(
        isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in value
    )


def write_parameters(h5: h5py.File, parameters: dict) -> None:
    """Write ``parameters/`` (the run's settings) and ``parameters/versions``."""
    grp = h5.require_group("parameters")
    write_attrs(grp, parameters)
    write_attrs(grp.require_group("versions"), package_versions())


def write_text_atomic(path, text: str) -> None:
    """Write a small text file (JSON, Markdown) under a temporary name and rename it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


@contextlib.contextmanager
def atomic_h5(path, mode: str = "w"):
    """Write a whole HDF5 file under a temporary name, then rename it over ``path``.

    Readers never see a partial file; concurrent writers each produce a complete file and the
    last rename wins.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        with h5py.File(tmp, mode) as h5:
            yield h5
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


@contextlib.contextmanager
def open_run_file(path, resume: bool = False):
    """Open ``<path>.part`` for a run that appends samples; rename to ``path`` on success.

    On an exception the ``.part`` file stays, holding every sample flushed so far;
    ``resume=True`` reopens that file for appending (restart from a checkpoint) instead of
    starting it afresh.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    part = path.with_name(path.name + ".part")
    with h5py.File(part, "a" if resume else "w") as h5:
        yield h5
    os.replace(part, path)


def scales(group: h5py.Group, **axes) -> dict:
    """Write each ``name=values`` of ``axes`` into ``group`` as an HDF5 dimension scale (strings as UTF-8): the
    coordinates that :func:`labelled` datasets point to (netCDF/xarray style).  Returns the scale datasets."""
    out = {}
    for name, values in axes.items():
        values = np.asarray(values)
        if values.dtype.kind in "US":
            values = np.array([str(v) for v in values], dtype=h5py.string_dtype())
        out[name] = group.create_dataset(name, data=values)
        out[name].make_scale(name)
    return out


def labelled(group: h5py.Group, name: str, data, dims, units: str | None = None) -> h5py.Dataset:
    """``group[name] = data`` with its axes labelled by the dimension scales ``dims`` (datasets made by
    :func:`scales`, one per axis) and ``units``."""
    ds = group.create_dataset(name, data=data)
    for i, scale in enumerate(dims):
        ds.dims[i].attach_scale(scale)
        ds.dims[i].label = scale.name.rsplit("/", 1)[-1]
    if units is not None:
        ds.attrs["units"] = units
    return ds


class Series:
    """A growing H5MD-style time series: ``<group>/<name>/{step,time,value}``.

    ``append`` adds one sample and flushes the file; :meth:`reopen` continues a series already
    on disk.  Chunks hold up to ~1 MiB of values (whole snapshots of large systems one by one).
    """

    def __init__(self, group: h5py.Group, name: str, shape=(), dtype=float, unit: str | None = None):
        self.group = group.require_group(name)
        shape = tuple(shape)
        per_sample = max(1, int(np.prod(shape)) * np.dtype(dtype).itemsize)
        rows = int(min(256, max(1, 2**20 // per_sample)))
        self.step = self.group.create_dataset("step", (0,), maxshape=(None,), dtype=np.int64)
        self.time = self.group.create_dataset("time", (0,), maxshape=(None,), dtype=float)
        self.value = self.group.create_dataset(
            "value", (0, *shape), maxshape=(None, *shape), dtype=dtype, chunks=(rows, *shape))
        if unit is not None:
            self.value.attrs["unit"] = unit

    @classmethod
    def reopen(cls, group: h5py.Group, name: str, length: int) -> "Series":
        """The series ``group/name`` already on disk, cut back to its first ``length`` samples."""
        self = cls.__new__(cls)
        self.group = group[name]
        self.step, self.time, self.value = self.group["step"], self.group["time"], self.group["value"]
        for ds in (self.step, self.time, self.value):
            ds.resize(length, axis=0)
        return self

    def __len__(self) -> int:
        return self.step.shape[0]

    def append(self, step: int, time: float, value) -> None:
        n = len(self)
        for ds in (self.step, self.time, self.value):
            ds.resize(n + 1, axis=0)
        self.step[n], self.time[n], self.value[n] = step, time, value
        self.group.file.flush()

    def extend(self, steps, times, values) -> None:
        """Append several samples at once (``values`` of shape ``(len(steps), *shape)``) without
        flushing the file: the caller flushes once per block."""
        n, m = len(self), len(steps)
        for ds in (self.step, self.time, self.value):
            ds.resize(n + m, axis=0)
        self.step[n:], self.time[n:], self.value[n:] = steps, times, values
