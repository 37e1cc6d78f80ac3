"""The PDE side of the comparisons: options a comparison may pass on, and reading its modes."""

import h5py
import numpy as np

from .modes import from_pde

OPTIONS = {"grid", "scheme", "solver", "imex_scheme", "tolerance", "noise", "dt"}


def pde_options(options: dict, where: str) -> dict:
    """The ``pde = {...}`` options of a comparison table, checked before anything runs: unknown
    keys, an unknown scheme or solver, and a solver the scheme cannot run are refused."""
    from ..pde import schemes  # comparisons run the PDE anyway

    unknown = set(options) - OPTIONS
    if unknown:
        raise ValueError(f"{where}.pde: unknown keys {sorted(unknown)}; allowed {sorted(OPTIONS)}")
    try:
        schemes.solver_for(options.get("scheme", "spectral"), options.get("solver"), "noise" in options)
    except ValueError as err:
        raise ValueError(f"{where}.pde: {err}") from None
    return dict(options)


def read_modes(path):
    """(s, canonical amplitudes (n, K, 4)) of a PDE run file (:func:`modes.from_pde`)."""
    with h5py.File(path, "r") as h5:
        return h5["pde/modes/time"][()], from_pde(h5["pde/modes/value"][()], h5["pde/totals/value"][()])


def resample(s, s_src, values):
    """Complex ``values`` (n_src, ...) sampled at ``s_src``, linearly interpolated to ``s``."""
    flat = values.reshape(len(s_src), -1)
    out = np.stack([np.interp(s, s_src, f.real) + 1j * np.interp(s, s_src, f.imag) for f in flat.T], axis=-1)
    return out.reshape(len(s), *values.shape[1:])
