"""Running the PDE: :func:`run` (objects in, HDF5 file out) and :func:`run_scene` (a scene dict).

Scene keys (the ``[pde]`` table of a scene; ``alpha`` and ``delta_star0`` may also sit at the top
level or in the project scene's ``[model]`` and ``[initial]`` tables).  Amplitudes are a number or ``[re, im]``; lengths in l = 1/(n_H sigma), time in s.

=================  =========================================================================
``alpha``           restitution coefficient, 0 < alpha <= 1 (required)
``delta_star0``     Delta*_H(0) (required)
``t_end``           final time s (required)
``box``             ``[Lx, Ly]``; or ``k0`` (L = 2 pi/k0 on both axes); default: L = 2 pi/|k|
                    of the first mode on both axes
``grid``            ``[nx, ny]`` cells (default ``[32, 32]``)
``scheme``          ``"spectral"`` (default), ``"fd"`` (2nd-order finite volume, Rhie–Chow),
                    ``"fv"`` (shock-capturing finite volume, MUSCL/Rusanov; explicit solvers only) or
                    ``"weno"`` (4th-order shock-capturing, WENO5-Z/HLLC, positivity-limited)
``solver``          ``"imex"`` (default for schemes with a linearisation: ``spectral``, ``fd``),
                    ``"ssp-rk3"`` (default and only positivity-preserving one for ``weno``, :mod:`.ssp`;
                    step from its time-step condition, ``tolerance`` unused) or
                    ``"runge-kutta"`` (py-pde RK45; the only one for ``fv``);
                    ``imex_scheme``: a tableau of :data:`confgas.pde.imex.TABLEAUX`, default
                    :data:`~confgas.pde.imex.DEFAULT_TABLEAU`
``tolerance``       absolute error per step of adaptive stepping (default 1e-8; the fields are
                    O(1), so use ~1e-6 x the perturbation amplitude for 1e-6 relative error)
``adaptive``        adaptive steps (default true); ``dt``: initial or fixed step
``modes``           list of ``{k = [kx, ky] | kx, rho, w_par, w_perp, theta}``; with ``spectral``
                    these and ``track`` must lie in the dealiased band |k_a| < (2/3) k_Nyquist
``random``          ``{amplitude, k_max, seed}``: smooth random fields added to the modes
``fields``          ``.npz`` file with arrays ``rho, w_x, w_y, theta`` (not with modes/random)
``track``           wavevectors to record (default: those of ``modes``, else ``[2 pi/Lx, 0]``)
``sample_interval`` s between samples (default 1)
``snapshot_every``  store the fields every n-th sample in ``pde_fields.h5`` (default 0: never)
``progress``        show a progress bar (default true)
=================  =========================================================================
"""

import logging
import math
from pathlib import Path

import numpy as np
from pde import trackers

from ..errors import UnphysicalStateError
from ..io import open_run_file, write_parameters
from ..params import check_int, check_positive, complex_amplitude
from ..theory.linear import MODE_FIELDS
from . import initial, schemes
from .model import ConfinedGasPDE, make_grid
from .storage import UNITS, H5Tracker, snapshots_path

SCENE_KEYS = {"alpha", "delta_star0", "t_end", "box", "k0", "grid", "scheme", "solver", "imex_scheme",
              "tolerance", "adaptive", "dt", "modes", "random", "fields", "track", "sample_interval",
              "snapshot_every", "progress"}


def run(pde: ConfinedGasPDE, state, t_end, path, *, solver=None, tolerance=1e-8, adaptive=True,
        dt=None, imex_scheme=None, track=None, sample_interval=1.0, snapshot_every=0, progress=True,
        parameters=None, trackers_extra=()):
    """Evolve ``state`` to ``t_end`` and write ``path`` (see :mod:`confgas.pde.storage`).

    ``trackers_extra`` are further py-pde trackers, e.g. ``pde.MemoryStorage().tracker(1.0)``.

    Returns ``(path, final_state, info)``.  On an unphysical state the
    :class:`~confgas.errors.UnphysicalStateError` propagates and ``path.part`` keeps every sample
    taken until then (its ``pde`` attributes ``status``/``error`` say why).
    """
    t_end = float(check_positive("t_end", t_end))
    solver = schemes.solver_for(pde.scheme, solver)
    sample_interval = float(check_positive("sample_interval", sample_interval))
    snapshot_every = check_int("snapshot_every", snapshot_every, 0)
    grid = state.grid
    track = track if track is not None else [(2 * math.pi / (grid.axes_bounds[0][1] - grid.axes_bounds[0][0]), 0.0)]
    track = [pde.check_resolved(grid, k, "tracked wavevector") for k in track]
    kwargs = dict(adaptive=adaptive, tolerance=float(check_positive("tolerance", tolerance)))
    if solver == "imex" and imex_scheme is not None:
        kwargs["tableau"] = imex_scheme
    path = Path(path)
    with open_run_file(path) as h5:
        write_parameters(h5, parameters or {})
        group = h5.require_group("pde")
        group.attrs.update(units=UNITS, scheme=pde.scheme, solver=solver, alpha=pde.alpha,
                           delta_star0=pde.delta_star0, box=[b[1] - b[0] for b in grid.axes_bounds],
                           shape=list(grid.shape), tolerance=kwargs["tolerance"], adaptive=adaptive,
                           status="running")
        writer = H5Tracker(group, pde, grid, track, interrupts=sample_interval, snapshots=snapshot_every,
                           snapshot_path=snapshots_path(path))
        tracker_list = [writer, *trackers_extra]
        if progress:
            tracker_list.append(trackers.ProgressTracker(interrupts=sample_interval))
        try:
            final, info = pde.solve(pde.project(state), t_end, dt=dt, tracker=tracker_list, solver=solver,
                                    ret_info=True, **kwargs)
        except (UnphysicalStateError, RuntimeError) as err:
            error = err if isinstance(err, UnphysicalStateError) else _as_unphysical(pde, err)
            group.attrs.update(status="failed", error=str(error))
            h5.flush()
            if error is err:
                raise
            raise error from err
        group.attrs.update(status="complete", steps=int(info["solver"]["steps"]),
                           compile_time=float(info["controller"]["profiler"]["compilation"]),
                           solver_time=float(info["controller"]["profiler"]["solver"]))
        writer.finish()
    return path, final, info


def _as_unphysical(pde, err):
    """py-pde's step-size controller gives up (RuntimeError) when every trial step is NaN."""
    if pde.last_rhs_failure is None:
        return err
    return pde.stage_failure(f"the step size control gave up: {err}")


def _scene_box(cfg, modes):
    if "box" in cfg:
        return [float(v) for v in cfg["box"]]
    if "k0" in cfg:
        return [2 * math.pi / float(check_positive("k0", cfg["k0"]))] * 2
    if modes:
        return [2 * math.pi / float(check_positive("|k| of the first mode", np.linalg.norm(modes[0]["k"])))] * 2
    raise ValueError("the scene needs box = [Lx, Ly], k0, or modes to set the box")


def scene_config(scene: dict) -> dict:
    """The PDE configuration of a scene: its ``[pde]`` table, with ``alpha`` and ``delta_star0``
    also taken from the top level or from the project scene tables ``[model]``/``[initial]``."""
    cfg = dict(scene.get("pde", scene))
    for key, table in (("alpha", "model"), ("delta_star0", "initial")):
        for source in (scene, scene.get(table, {})):
            if key not in cfg and key in source:
                cfg[key] = source[key]
    unknown = set(cfg) - SCENE_KEYS
    if unknown:
        raise ValueError(f"unknown PDE scene keys {sorted(unknown)}; allowed: {sorted(SCENE_KEYS)}")
    for key in ("alpha", "delta_star0", "t_end"):
        if key not in cfg:
            raise ValueError(f"the PDE scene needs '{key}'")
    return cfg


def run_scene(scene: dict, outdir) -> Path:
    """Run the PDE part of a parsed scene (keys: module docstring); write ``outdir/pde.h5`` and
    ``outdir/pde_modes.png``; return the HDF5 path."""
    cfg = scene_config(scene)
    if "fields" in cfg and ({"modes", "random"} & set(cfg)):
        raise ValueError(f"the PDE scene gives 'fields' together with {sorted({'modes', 'random'} & set(cfg))}: "
                         "the fields file is the whole initial state, so leave out modes and random")
    modes = [{**m, **{f: complex_amplitude(f"modes.{f}", m[f]) for f in MODE_FIELDS if f in m}}
             for m in cfg.get("modes", [])]
    grid = make_grid(_scene_box(cfg, modes), cfg.get("grid", [32, 32]))
    pde = ConfinedGasPDE(cfg["alpha"], cfg["delta_star0"], scheme=cfg.get("scheme", "spectral"))
    for mode in modes:
        pde.check_resolved(grid, mode["k"], "mode")
    if "fields" in cfg:
        data = np.load(cfg["fields"])
        state = initial.from_primitives(grid, data["rho"], data["w_x"], data["w_y"], data["theta"])
    else:
        fields = np.array(initial.modes_fields(grid, modes))
        if "random" in cfg:
            r = cfg["random"]
            noise = initial.random_primitives(grid, r["amplitude"], r["k_max"], r.get("seed", 0))
            fields += np.array(noise)
        state = initial.from_primitives(grid, *fields)
    track = cfg.get("track") or [m["k"] for m in modes] or None
    outdir = Path(outdir)
    path, _, _ = run(pde, state, cfg["t_end"], outdir / "pde.h5", solver=cfg.get("solver"),
                     tolerance=cfg.get("tolerance", 1e-8), adaptive=cfg.get("adaptive", True), dt=cfg.get("dt"),
                     imex_scheme=cfg.get("imex_scheme"), track=track,
                     sample_interval=cfg.get("sample_interval", 1.0), snapshot_every=cfg.get("snapshot_every", 0),
                     progress=cfg.get("progress", True), parameters={"pde": cfg})
    from .plots import plot_modes
    plot_modes(path, outdir / "pde_modes.png")
    logging.getLogger(__name__).info("PDE run written to %s", path)
    return path
