"""The PDE side of the comparisons: options a comparison may pass on, and reading its modes."""

import h5py
import numpy as np

from .modes import from_pde

OPTIONS = {"grid", "scheme", "solver", "imex_scheme", "tolerance", "noise", "dt"}


def pde_options(options: dict, where: str) -> dict:
    """The ``pde = {...}`` options of a comparison table, checked before anything runs: unknown
    keys, an unknown scheme or solver, and a solver the scheme cannot run are refused."""
    from ..pde import solvers  # comparisons run the PDE anyway

    unknown = set(options) - OPTIONS
    if unknown:
        raise ValueError(f"{where}.pde: unknown keys {sorted(unknown)}; allowed {sorted(OPTIONS)}")
    try:
        solvers.solver_for(options.get("scheme", "spectral"), options.get("solver"), "noise" in options)
    except ValueError as err:
        raise ValueError(f"{where}.pde: {err}") from None
    return dict(options)


# the PDE's transport model -> its curve (and run folder); "dense": Enskog with the closure that diverges at random
# close packing (docs/enskog.md#dense-clusters)
PDE_MODELS = {"dilute": "pde", "enskog": "pde_enskog", "dense": "pde_dense"}
CLOSURES = {"enskog": "henderson", "dense": "torquato"}   # the Enskog models' contact value


def check_models(models, where):
    """Refuse a ``pde_models`` list that is empty, repeats a model or names an unknown one."""
    if not models or set(models) - set(PDE_MODELS) or len(set(models)) < len(models):
        raise ValueError(f"{where}.pde_models = {models!r} must list each of {list(PDE_MODELS)} at most once, "
                         "and at least one")


def model_run(model, density):
    """``(the [pde] keys of the PDE's table, clock)`` of a transport ``model`` for an MD at ``density``: an Enskog
    model at the MD's density runs on the seed's s, the MD's collision count gives chi s
    (docs/enskog.md#homogeneous-state), so ``clock = chi`` converts the PDE's time to the MD's."""
    from ..theory.enskog import density_factors

    if model not in CLOSURES:
        return {"density": 0.0}, 1.0
    return {"density": density, "contact": CLOSURES[model]}, density_factors(density, CLOSURES[model]).chi


def read_modes(path):
    """(s, canonical amplitudes (n, K, 4)) of a PDE run file (:func:`modes.from_pde`)."""
    with h5py.File(path, "r") as h5:
        return h5["pde/modes/time"][()], from_pde(h5["pde/modes/value"][()], h5["pde/totals/value"][()])


def resample(s, s_src, values):
    """Complex ``values`` (n_src, ...) sampled at ``s_src``, linearly interpolated to ``s``."""
    flat = values.reshape(len(s_src), -1)
    out = np.stack([np.interp(s, s_src, f.real) + 1j * np.interp(s, s_src, f.imag) for f in flat.T], axis=-1)
    return out.reshape(len(s), *values.shape[1:])
