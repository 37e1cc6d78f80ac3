"""Running the PDE: :func:`run` (objects in, HDF5 file out) and :func:`run_scene` (a scene dict).

Scene keys (the ``[pde]`` table of a scene; ``alpha`` and ``delta_star0`` may also sit at the top
level or in the project scene's ``[model]`` and ``[initial]`` tables): :data:`SCENE_KEYS`, rendered
with their types, ranges and defaults in docs/scenes.md.  Lengths in l = 1/(n_H sigma), time in s.
"""

import copy
import dataclasses
import json
import logging
import math
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from annotated_types import Ge, Gt, Interval, Len
from pde import trackers

from ..errors import UnphysicalStateError
from ..io import open_run_file, write_parameters
from ..locks import locks_folder
from ..params import check_int, check_positive, complex_amplitude
from ..theory import D_FAR, TransportTable
from ..theory.enskog import CONTACT_VALUES, DEFAULT_CONTACT, PHI_MAX
from ..theory.linear import MODE_FIELDS
from ..theory.table import SONINE_MAX
from . import checkpoint, initial, solvers
from .model import ConfinedGasPDE, make_grid
from .noise import CLOSE_PACKING, Noise
from .storage import UNITS, H5Tracker, snapshots_path

POSITIVE = Annotated[float, Gt(0)]
PAIR = Annotated[list[float], Len(2, 2)]
WAVEVECTOR = (float | PAIR, ..., "wavevector [kx, ky], or kx")
# The [pde] table: key -> (type, default, meaning); default ... = required, None = optional (absent
# unless given); a dict is a sub-table, [dict] a list of them; ``complex`` is a complex amplitude, a
# number or [re, im].  confgas.analysis builds the scene schema and docs/scenes.md from it.
SCENE_KEYS = {
    "alpha": (Annotated[float, Interval(gt=0, le=1)], None, "restitution coefficient (required, here or in [model])"),
    "delta_star0": (POSITIVE, None, "Delta*_H(0) (required, here or in [initial])"),
    "density": (Annotated[float, Interval(ge=0, le=4 * PHI_MAX / math.pi)], None,
                "n_H sigma^2 of the Enskog equations (docs/enskog.md#nonlinear-equations; here or in [model]); "
                "absent or 0: the dilute gas. Schemes spectral and weno"),
    "contact": (Literal[tuple(CONTACT_VALUES)], None,
                "closure chi(phi) of the Enskog equations (confgas.theory.enskog.CONTACT_VALUES; default henderson, "
                "cells up to phi = 0.5; torquato: diverging at random close packing, for collapsing clusters)"),
    "sonine": (Annotated[int, Interval(ge=1, le=SONINE_MAX)], None,
               "Sonine terms of the transport coefficients (confgas.theory.sonine_transport; absent or 1: the seed's "
               "first Sonine)"),
    "t_end": (POSITIVE, ..., "final time s"),
    "box": (Annotated[list[POSITIVE], Len(2, 2)], None,
            "[Lx, Ly]; or `k0` (L = 2 pi/k0 on both axes); default: L = 2 pi/|k| of the first mode on both axes"),
    "k0": (POSITIVE, None, "fundamental wavenumber: L = 2 pi/k0 on both axes"),
    "grid": (Annotated[list[Annotated[int, Ge(1)]], Len(2, 2)], [32, 32], "[nx, ny] cells"),
    "scheme": (str, "spectral",
               "spectral; fd (2nd-order finite volume, Rhie-Chow); fv (shock-capturing finite volume, "
               "MUSCL/Rusanov; explicit solvers only); weno (4th-order shock-capturing, WENO5-Z/HLLC, "
               "positivity-limited)"),
    "solver": (Literal[solvers.NAMES], None,
               "; ".join(f"{s.name}: {s.doc}" for s in solvers.SOLVERS.values())),
    "imex_scheme": (str, None, "tableau of confgas.pde.imex.TABLEAUX (default: DEFAULT_TABLEAU)"),
    "tolerance": (POSITIVE, 1e-8, "absolute error per step of adaptive stepping (the fields are O(1): use ~1e-6 "
                                  "x the perturbation amplitude for 1e-6 relative error)"),
    "adaptive": (bool, True, "adaptive steps"),
    "dt": (POSITIVE, None, "initial or fixed step"),
    "modes": ([{"k": WAVEVECTOR, **{f: (complex, None, f"amplitude of {f}") for f in MODE_FIELDS}}], [],
              "initial Fourier modes; with spectral these and `track` must lie in the dealiased band "
              "|k_a| < (2/3) k_Nyquist"),
    "random": ({"amplitude": (POSITIVE, ..., "amplitude"), "k_max": (POSITIVE, ..., "largest |k|"),
                "seed": (Annotated[int, Ge(0)], 0, "RNG seed")}, None,
               "smooth random fields added to the modes"),
    "noise": ({"density": (Annotated[float, Interval(gt=0, le=CLOSE_PACKING)], ...,
                           "n* = n_H sigma^2: 1/n* particles per l^2"),
               "stress": (Annotated[float, Ge(0)], 1.0, "factor of the stress-noise covariance (1: local equilibrium)"),
               "heat": (Annotated[float, Ge(0)], 1.0,
                        "factor of the heat-flux-noise covariance (1: local equilibrium)"),
               "cooling": (Annotated[float, Ge(0)], 0.0, "factor of the cooling-rate noise (0: none)"),
               "seed": (Annotated[int, Ge(0)], 0, "seed of the noise (same seed: same run bit for bit)"),
               "k_max": (POSITIVE, None, "noise only in the modes |k| <= k_max (1/l; default: every resolved mode)")},
              None,
              "fluctuating hydrodynamics (docs/fluctuations.md): spectral scheme with solver fluctuating (fixed dt, "
              "default CFL 0.5 of the sound at the grid scale), or weno with ssp-rk3-rkl2 (positive, adaptive); "
              "at least 1 particle per cell"),
    "fields": (str, None, ".npz file with arrays rho, w_x, w_y, theta (not with modes or random); "
                          "relative to the scene file"),
    "track": (list[PAIR], None, "wavevectors to record (default: those of `modes`, else [2 pi/Lx, 0])"),
    "sample_interval": (POSITIVE, 1.0, "s between samples"),
    "snapshot_every": (Annotated[int, Ge(0)], 0, "store the fields every n-th sample in pde_fields.h5 (0: never)"),
    "progress": (bool, True, "show a progress bar"),
}


@locks_folder("path", parent=True)
def run(pde: ConfinedGasPDE, state, t_end, path, *, solver=None, tolerance=1e-8, adaptive=True,
        dt=None, imex_scheme=None, track=None, sample_interval=1.0, snapshot_every=0, progress=True,
        parameters=None, trackers_extra=(), restart=False):
    """Evolve ``state`` to ``t_end`` and write ``path`` (see :mod:`confgas.pde.storage`).

    ``trackers_extra`` are further py-pde trackers, e.g. ``pde.MemoryStorage().tracker(1.0)``.
    Every sample also replaces the checkpoint ``<path>_checkpoint.h5`` (:mod:`.checkpoint`); with
    ``restart=True`` an interrupted run (``path.part`` and its checkpoint) continues from it (``state`` then
    only gives the grid), with the same ``t_end`` to the files of an uninterrupted run bit for bit; the
    ``parameters`` must be those of the checkpoint except ``t_end``. A finished run, or none, is refused
    (ValueError).  Ctrl-C (which py-pde returns from) leaves ``path.part`` with status ``interrupted``
    and raises KeyboardInterrupt.

    Returns ``(path, final_state, info)``.  On an unphysical state the
    :class:`~confgas.errors.UnphysicalStateError` propagates and ``path.part`` keeps every sample
    taken until then (its ``pde`` attributes ``status``/``error`` say why).
    """
    t_end = float(check_positive("t_end", t_end))
    solver = solvers.solver_for(pde.scheme, solver, pde.fluctuations is not None)
    sample_interval = float(check_positive("sample_interval", sample_interval))
    snapshot_every = check_int("snapshot_every", snapshot_every, 0)
    grid = state.grid
    track = track if track is not None else [(2 * math.pi / (grid.axes_bounds[0][1] - grid.axes_bounds[0][0]), 0.0)]
    track = [pde.check_resolved(grid, k, "tracked wavevector") for k in track]
    kwargs = dict(adaptive=adaptive, tolerance=float(check_positive("tolerance", tolerance)))
    if solver == "imex" and imex_scheme is not None:
        kwargs["tableau"] = imex_scheme
    path = Path(path)
    parameters = parameters or {}
    settings = json.loads(json.dumps(parameters, default=str))   # as the checkpoint stores them
    ckpt_path = checkpoint.checkpoint_path(path)
    ckpt = _restart_point(path, ckpt_path, settings, t_end, state) if restart else None
    interrupts = (sample_interval if ckpt is None
                  else checkpoint.ResumedInterrupts(sample_interval, ckpt.t_next))
    with open_run_file(path, resume=restart) as h5:
        group = h5.require_group("pde")
        if ckpt is None:
            write_parameters(h5, parameters)
            group.attrs.update(units=UNITS, scheme=pde.scheme, solver=solver, alpha=pde.alpha,
                               delta_star0=pde.delta_star0, density=pde.table.density, sonine=pde.table.sonine,
                               box=[b[1] - b[0] for b in grid.axes_bounds],
                               shape=list(grid.shape), tolerance=kwargs["tolerance"], adaptive=adaptive)
            if pde.fluctuations is not None:
                group.attrs.update({f"noise_{k}": v for k, v in dataclasses.asdict(pde.fluctuations).items()
                                    if v is not None})
        group.attrs["status"] = "running"
        writer = H5Tracker(group, pde, grid, track, interrupts=interrupts, snapshots=snapshot_every,
                           snapshot_path=snapshots_path(path),
                           resume=None if ckpt is None else (ckpt.samples, ckpt.snapshots))
        saver = checkpoint.CheckpointTracker(ckpt_path, writer, settings, interrupts,
                                             steps_before=0 if ckpt is None else ckpt.steps)
        tracker_list = [writer, saver, *trackers_extra]
        if progress:
            tracker_list.append(trackers.ProgressTracker(interrupts=interrupts))
        if ckpt is None:
            start, t_range = pde.project(state), t_end
        else:
            start, t_range = state.copy(), (ckpt.t, t_end)
            start.data[...] = ckpt.data
            dt = ckpt.dt if adaptive and ckpt.dt is not None else dt
            if ckpt.rng is not None:
                kwargs["rng_state"] = ckpt.rng
        try:
            final, info = pde.solve(start, t_range, dt=dt, tracker=tracker_list, solver=solver,
                                    ret_info=True, **kwargs)
        except (UnphysicalStateError, RuntimeError) as err:
            error = err if isinstance(err, UnphysicalStateError) else _as_unphysical(pde, err)
            group.attrs.update(status="failed", error=str(error))
            h5.flush()
            if error is err:
                raise
            raise error from err
        if not info["controller"].get("successful", True):   # py-pde returns on Ctrl-C: keep the .part file
            group.attrs.update(status="interrupted", error=str(info["controller"].get("stop_reason")))
            h5.flush()
            raise KeyboardInterrupt(f"{path}: {info['controller'].get('stop_reason')}; --restart continues it")
        group.attrs.update(status="complete", steps=saver.steps_before + int(info["solver"]["steps"]),
                           compile_time=float(info["controller"]["profiler"]["compilation"]),
                           solver_time=float(info["controller"]["profiler"]["solver"]),
                           **{k: int(v) for k, v in info["solver"].items() if k in ("noise_limited", "noise_faces")})
        writer.finish()
    ckpt_path.unlink(missing_ok=True)
    return path, final, info


def _restart_point(path, ckpt_path, parameters, t_end, state):
    """The checkpoint to continue ``path`` from; ValueError if there is no interrupted run, if it is
    finished, or if its parameters (other than ``t_end``) differ from these."""
    part = path.with_name(path.name + ".part")
    if path.exists() and not part.exists():
        raise ValueError(f"restart: {path} is a finished run, there is nothing to continue (a finished run is not "
                         "extended); run without restart to run it again")
    if not (part.exists() and ckpt_path.exists()):
        raise ValueError(f"restart: no interrupted run with a checkpoint at {path} ({part.name} and "
                         f"{ckpt_path.name}); run without restart to start it")
    ckpt = checkpoint.read(ckpt_path)

    def without_t_end(p):
        table = dict(p.get("pde", p))
        table.pop("t_end", None)
        return {**p, "pde": table} if "pde" in p else table

    if without_t_end(ckpt.parameters) != without_t_end(parameters):
        raise ValueError(f"restart: the parameters differ from those of {ckpt_path} (only t_end may change): "
                         f"checkpoint {ckpt.parameters}, now {parameters}")
    if t_end < ckpt.t:
        raise ValueError(f"restart: t_end = {t_end} is below the checkpoint's t = {ckpt.t}")
    if ckpt.data.shape != state.data.shape:
        raise ValueError(f"restart: the checkpoint's state has shape {ckpt.data.shape}, the grid {state.data.shape}")
    return ckpt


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
    also taken from the top level or from the project scene tables ``[model]`` (with ``density``)/``[initial]``."""
    cfg = dict(scene.get("pde", scene))
    for key, table in (("alpha", "model"), ("delta_star0", "initial"), ("density", "model")):
        for source in (scene, scene.get(table, {})):
            if key not in cfg and key in source:
                cfg[key] = source[key]
    unknown = set(cfg) - set(SCENE_KEYS)
    if unknown:
        raise ValueError(f"unknown PDE scene keys {sorted(unknown)}; allowed: {sorted(SCENE_KEYS)}")
    for key in ("alpha", "delta_star0", "t_end"):
        if key not in cfg:
            raise ValueError(f"the PDE scene needs '{key}'")
    both = [key for key in ("modes", "random") if cfg.get(key)]
    if "fields" in cfg and both:
        raise ValueError(f"the PDE scene gives 'fields' together with {both}: "
                         "the fields file is the whole initial state, so leave out modes and random")
    return cfg


@locks_folder("outdir")
def run_scene(scene: dict, outdir, *, restart=False) -> Path:
    """Run the PDE part of a parsed scene (keys: module docstring); write ``outdir/pde.h5`` and
    ``outdir/pde_modes.png``; return the HDF5 path. ``restart``: continue the interrupted run in
    ``outdir`` from its checkpoint (:func:`run`)."""
    cfg = scene_config(scene)
    for key, (_, default, _) in SCENE_KEYS.items():
        if default is not ... and default is not None and key not in cfg:
            cfg[key] = copy.deepcopy(default)
    modes = [{**m, **{f: complex_amplitude(f"modes.{f}", m[f]) for f in MODE_FIELDS if f in m}}
             for m in cfg["modes"]]
    grid = make_grid(_scene_box(cfg, modes), cfg["grid"])
    fluctuations = Noise(**cfg["noise"]) if "noise" in cfg else None
    if (fluctuations is not None and "adaptive" not in scene_config(scene)
            and solvers.get(solvers.solver_for(cfg["scheme"], cfg.get("solver"), True)).fixed_steps):
        cfg["adaptive"] = False               # the spectral stochastic solver's steps are fixed
    density, sonine = cfg.get("density", 0.0), cfg.get("sonine", 1)
    table = (TransportTable(cfg["alpha"], delta_range=(0.0, D_FAR), density=density, sonine=sonine,
                            contact=cfg.get("contact", DEFAULT_CONTACT))
             if density or sonine > 1 else None)
    pde = ConfinedGasPDE(cfg["alpha"], cfg["delta_star0"], scheme=cfg["scheme"], table=table,
                         fluctuations=fluctuations)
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
                     tolerance=cfg["tolerance"], adaptive=cfg["adaptive"], dt=cfg.get("dt"),
                     imex_scheme=cfg.get("imex_scheme"), track=track, sample_interval=cfg["sample_interval"],
                     snapshot_every=cfg["snapshot_every"], progress=cfg["progress"], parameters={"pde": cfg},
                     restart=restart)
    from .plots import plot_modes
    plot_modes(path, outdir / "pde_modes.png")
    logging.getLogger(__name__).info("PDE run written to %s", path)
    return path
