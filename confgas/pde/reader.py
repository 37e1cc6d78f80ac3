"""Reading a PDE run into xarray: :func:`open_run` (needs the optional extra ``confgas[xarray]``).

The layout read is that of :mod:`confgas.pde.storage`; the snapshots are read back through py-pde's
own :class:`pde.FileStorage`.  Every object carries the run's attributes (``units``, the scene as
JSON text in ``scene``, scheme, solver, alpha, delta_star0, status); coordinates carry ``units``.
"""

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import h5py

from .storage import attr_value, snapshots_path

if TYPE_CHECKING:          # the optional extra: imported by open_run only
    import xarray

TIME_UNITS = "s, with ds = (v0_H/l) dt (seed (2.15); about 2.51 collisions per particle per unit s)"
LENGTH_UNITS = "l = 1/(n_H sigma)"


@dataclass(frozen=True)
class PDERun:
    """A PDE run as xarray objects (``snapshots`` is None for a run without snapshots)."""

    modes: "xarray.DataArray"           # (time, wavevector, field) complex; coords kx, ky on wavevector
    reference: "xarray.DataArray"       # (time, quantity): delta_star_H, T_H/T_H(0)
    totals: "xarray.DataArray"          # (time, quantity): box integrals N, M_x, M_y, E
    snapshots: "xarray.Dataset | None"  # rho, w_x, w_y, theta over (time, x, y)
    attrs: dict


def _xarray():
    try:
        import xarray
    except ImportError as err:
        raise ImportError("confgas.pde.open_run needs xarray: pip install 'confgas[xarray]'") from err
    return xarray


def open_run(path) -> PDERun:
    """Load the run file ``path`` (``pde.h5``, a failed run's ``pde.h5.part``, or the folder
    holding ``pde.h5``) and its snapshot file; see :class:`PDERun`."""
    xr = _xarray()
    path = Path(path)
    if path.is_dir():
        path = path / "pde.h5"
    with h5py.File(path, "r") as h5:
        if "pde" not in h5:
            raise ValueError(f"path = {str(path)!r} is not a PDE run file (it has no 'pde' group)")
        g = h5["pde"]
        params = dict(h5["parameters"].attrs) if "parameters" in h5 else {}
        attrs = {k: attr_value(v) for k, v in g.attrs.items()}
        attrs["scene"] = json.dumps({k: attr_value(v) for k, v in params.items()})
        ks = g["wavevectors"][()]
        series = {name: (g[name]["time"][()], g[name]["step"][()], g[name]["value"][()],
                         g[name]["value"].attrs["fields"].split(",")) for name in ("modes", "reference", "totals")}

    def array(name, field_dim, long_name, extra_coords=None):
        time, step, value, labels = series[name]
        dims = ("time", "wavevector", field_dim) if value.ndim == 3 else ("time", field_dim)
        return xr.DataArray(value, dims=dims, name=name, attrs={**attrs, "long_name": long_name},
                            coords={"time": ("time", time, {"units": TIME_UNITS}), "step": ("time", step),
                                    field_dim: labels, **(extra_coords or {})})

    modes = array("modes", "field", "complex amplitude A of each field, f = Re(A exp(i k.l))",
                  {"kx": ("wavevector", ks[:, 0], {"units": "1/l"}), "ky": ("wavevector", ks[:, 1], {"units": "1/l"})})
    reference = array("reference", "quantity", "homogeneous reference state")
    totals = array("totals", "quantity", "integrals over the box (units n_H l^2 ...)")
    snapshots = _snapshots(xr, path, attrs) if attrs.get("snapshots") else None
    return PDERun(modes, reference, totals, snapshots, attrs)


def _snapshots(xr, run_path, attrs):
    """The snapshot file as a Dataset: one variable per scalar field or vector component."""
    from pde import FileStorage

    path = snapshots_path(run_path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: the snapshot file of {run_path} is missing")
    with FileStorage(path, write_mode="readonly") as storage:
        grid, times, data = storage.grid, storage.times[()], storage.data[()]
        collection = storage[0]
    names = [f"{f.label}_{c}" if f.rank else f.label
             for f in collection for c in (("x", "y") if f.rank else (None,))]
    x, y = (("xy"[a], grid.axes_coords[a], {"units": LENGTH_UNITS}) for a in range(2))
    coords = {"time": ("time", times, {"units": TIME_UNITS}), "x": x, "y": y}
    return xr.Dataset({name: (("time", "x", "y"), data[:, i]) for i, name in enumerate(names)}, coords=coords,
                      attrs={**attrs, "fields": json.dumps(storage.info.get("fields", {}))})
