"""Reading the comparisons of a scene's ``run.h5`` into xarray (needs the optional extra ``confgas[xarray]``).

``compare/spontaneous`` and ``compare/imposed`` store their curves as labelled datasets (HDF5 dimension scales
``tau`` and ``field``, :func:`confgas.io.labelled`, ``units`` attributes); :func:`open_comparison` reads either
into an :class:`xarray.Dataset` whose variables are the curves (MD, each PDE model, the linear theories) over
``(tau, field)``, or ``(direction, tau, field)`` for the spontaneous comparison, with ``s`` as a coordinate on
``tau`` and the group's attributes.
"""

import h5py
import numpy as np

KINDS = ("spontaneous", "imposed")


def _decode(values):
    return [v.decode() if isinstance(v, bytes) else str(v) for v in values]


def _variables(group):
    """{name: (dims, values, attrs)} of the labelled datasets of ``group`` (their dims from the scales)."""
    out = {}
    for name, ds in group.items():
        if not isinstance(ds, h5py.Dataset) or ds.is_scale or name == "s":
            continue
        dims = tuple(d.label for d in ds.dims)
        if not all(dims):        # an unlabelled dataset (snapshot lists and the like) is not a curve
            continue
        out[name] = (dims, ds[()], dict(ds.attrs))
    return out


def open_comparison(path, kind="spontaneous"):
    """The ``compare/<kind>`` group of ``path`` (a scene's ``run.h5``) as an ``xarray.Dataset`` (module
    docstring); ``kind`` one of :data:`KINDS`."""
    try:
        import xarray as xr
    except ImportError as err:
        raise ImportError("open_comparison needs xarray: pip install 'confgas[xarray]'") from err
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r} must be one of {KINDS}")
    with h5py.File(path, "r") as h5:
        if f"compare/{kind}" not in h5:
            raise ValueError(f"{path} holds no compare/{kind} (run a scene with the {kind} component)")
        g = h5[f"compare/{kind}"]
        coords = dict(tau=g["tau"][()], field=_decode(g["field"][()]), s=("tau", g["s"][()], dict(g["s"].attrs)))
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()}
        if kind == "imposed":
            data = {k: xr.Variable(*v) for k, v in _variables(g).items()}
        else:
            per = [_variables(g[f"k_{d}"]) for d in "xy"]
            data = {k: xr.Variable(("direction", *per[0][k][0]), np.stack([p[k][1] for p in per]), per[0][k][2])
                    for k in per[0]}
            coords["direction"] = ["x", "y"]
    return xr.Dataset(data, coords=coords, attrs=attrs)
