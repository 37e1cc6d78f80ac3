"""Spontaneous fluctuations (seed Figs. 5–8): one MD trajectory; at ``tau_start`` its particles
are coarse-grained into smooth fields (:mod:`confgas.analysis.coarse`) that start the nonlinear
PDE, run alongside the MD continuation; the linear theory starts from the same k_min amplitudes.

Scene table ``[spontaneous]`` (with ``[model] alpha`` and ``[initial] delta_star0``)::

    N = 2000  density = 0.05  seed = 1      the MD trajectory (seed Sec. 4: alpha = 0.7)
    tau_max = 150  sample_every = 0.5
    tau_start = 10                           where the PDE and the linear theory start
    harmonics = 3                            coarse-graining keeps |k| <= harmonics * k_min
    snapshots = [40, 80]                     tau of side-by-side MD particles / PDE density maps
    pde = {grid = [64, 64], scheme = "weno", solver = "ssp-rk3-rkl2"}   (positivity-preserving: the
                                             clusters' shocklets stop spectral runs; 64^2 within 0.55 % of 128^2)
                                             with noise = {density = 0.05, ...}: fluctuating hydrodynamics
                                             (docs/fluctuations.md), its seed by default the MD's
    pde_models = ["dilute", "enskog"]        the PDE's transport model: dilute (curve "pde"), and Enskog at the
                                             MD's density (curve "pde_enskog", docs/enskog.md#nonlinear-equations);
                                             "dense": Enskog with Torquato's closure (curve "pde_dense",
                                             docs/enskog.md#dense-clusters)
    sonine = 1                               Sonine terms of the PDE's transport coefficients
                                             (confgas.theory.sonine_transport; the linear theories stay first Sonine)
    time_axis = "collisions"                 how the MD's samples are put on a model's clock s: "collisions"
                                             (its collision count), "temperature" (its T(tau)/T(tau_start) through
                                             the homogeneous T_H(s), :mod:`.md_data`), or "energy": each model on
                                             its own clock, the s where its total kinetic energy per particle has
                                             fallen as the MD's (:func:`own_clock`; the linear theories' is T_H)

The Enskog models run on the seed's clock s (the dilute collision time) while the MD's collision count gives
``s_E = chi s`` (docs/enskog.md#homogeneous-state): their curves are sampled at ``s/chi`` of the MD's s.

Noise level: a mode of N particles fluctuates by ~2 sigma_f/sqrt(N) (sigma_f = 1 for rho and
theta, 1/sqrt 2 per velocity component); a description "follows" the MD while it stays within
twice that of the MD curve.
"""

import logging
import math
import os
from pathlib import Path

import h5py
import numpy as np

from ..errors import UnphysicalStateError
from ..io import labelled, scales
from ..params import check_hydrodynamic_box, check_int, check_positive, check_range
from ..theory import TransportTable, linear_modes
from ..theory.enskog import PHI_MAX, packing_fraction
from ..theory.table import SONINE_MAX
from . import compare_plots
from .coarse import coarse_grain
from .executor import Task, run_tasks
from .md_data import cooling_ratio, densest_cell, read_md, s_of_tau, s_of_temperature
from .modes import AMPLITUDE_UNITS, FIELDS, mode_noise
from .pde_data import PDE_MODELS, check_models, model_run, pde_options, read_modes, resample
from .tasks import md_task

DEFAULTS = dict(N=2000, density=0.05, seed=1, tau_max=150.0, sample_every=0.5, tau_start=10.0, harmonics=3,
                snapshots=[], pde_models=["dilute", "enskog"], sonine=1, time_axis="collisions",
                pde=dict(grid=[64, 64], scheme="weno", solver="ssp-rk3-rkl2"))
TIME_AXES = ("collisions", "temperature", "energy")
OWN_CLOCK_MARGIN = 1.5   # with time_axis = "energy" the PDE runs to 1.5 x the homogeneous state's s at the MD's end
SEED_DELTA_STAR = 1e-4 / math.sqrt(2)   # Delta*(0) of the seed's MD (Sec. 4: Delta = 1e-4 v0(0)/sqrt 2)


def noise_level(n_particles):
    """Twice the single-mode noise 2 sigma_f/sqrt(N) of each field (module docstring,
    :func:`~confgas.analysis.modes.mode_noise`)."""
    return 2 * mode_noise(n_particles)


def first_departures(model, md, noise):
    """First sample index per field (last axis) at which |model - md| > ``noise``; -1 where it
    never does."""
    dev = np.abs(model - md) > noise
    return np.where(dev.any(axis=0), np.argmax(dev, axis=0), -1)


def check(sec):
    """Refuse bad [spontaneous] values before anything runs."""
    sec = {**DEFAULTS, **sec}
    check_int("spontaneous.N", sec["N"], 2)
    check_int("spontaneous.harmonics", sec["harmonics"], 1)
    for key in ("density", "tau_max", "sample_every"):
        check_positive(f"spontaneous.{key}", sec[key])
    check_hydrodynamic_box("spontaneous", sec["N"], sec["density"])
    check_range("spontaneous.tau_start", sec["tau_start"], 0.0, sec["tau_max"], hi_open=True)
    ratio = sec["tau_start"] / sec["sample_every"]
    if abs(ratio - round(ratio)) > 1e-9:
        raise ValueError(f"spontaneous.tau_start = {sec['tau_start']} must be a multiple of sample_every = "
                         f"{sec['sample_every']} (the MD sample there starts the linear theory)")
    for tau in sec["snapshots"]:
        check_range("spontaneous.snapshots", tau, sec["tau_start"], sec["tau_max"], lo_open=True)
    check_models(sec["pde_models"], "spontaneous")
    check_int("spontaneous.sonine", sec["sonine"], 1, SONINE_MAX)
    if sec["time_axis"] not in TIME_AXES:
        raise ValueError(f"spontaneous.time_axis = {sec['time_axis']!r}; allowed {TIME_AXES}")


def run_md(sec, alpha, delta_star0, outdir):
    """The MD trajectory, with snapshots at tau_start and the requested taus (a task, so a rerun
    with the same settings reuses it)."""
    scene = {"md": dict(N=sec["N"], density=sec["density"], T0=1.0, alpha=alpha, delta_star0=delta_star0,
                        seed=sec["seed"], tau_max=sec["tau_max"], sample_every=sec["sample_every"],
                        snapshots=[sec["tau_start"], *sec["snapshots"]], checkpoint_every=0)}
    (out,) = run_tasks([Task("md", md_task, outdir / "md", dict(scene=scene), expect="md.h5")], executor="serial")
    if out.status == "failed":
        raise RuntimeError(f"the MD run failed: {out.error}")
    return Path(out.path)


def snapshot(h5, tau):
    """(positions, velocities) of the snapshot taken at ``tau`` (by its collision count)."""
    n = int(h5["parameters"].attrs["N"])
    steps = h5["particles/all/position/step"][()]
    i = int(np.flatnonzero(steps == int(round(tau * n / 2)))[0])
    return h5["particles/all/position/value"][i], h5["particles/all/velocity/value"][i]


def start_fields(md_path, sec, box_l):
    """Coarse-grained fields at tau_start, the MD temperature there and its Delta*."""
    with h5py.File(md_path, "r") as h5:
        pos, vel = snapshot(h5, sec["tau_start"])
        box = float(h5["particles/all/box/edges"][0])
        delta = float(h5["parameters"].attrs["delta"])
    fields = coarse_grain(pos, vel, box, sec["pde"]["grid"], sec["harmonics"])
    temperature = 0.5 * np.mean(np.sum(vel**2, axis=1))
    return fields, delta / math.sqrt(2 * temperature)


def own_clock(path, ratio):
    """The times of the PDE run file ``path`` (its own s) at which its total kinetic energy per particle, ``K(s)/K(0)
    = (T_H(s)/T_H(0)) sum E(s)/sum E(0)`` (flow and thermal, as the MD's ``sum |v|^2/(2N)``), has fallen to
    ``ratio`` (the MD's K(tau)/K(tau_start)); NaN where the run never gets that cold (it stopped, or ran short).
    K is made monotone by its running minimum."""
    with h5py.File(path, "r") as h5:
        t, t_ratio = h5["pde/reference/time"][()], h5["pde/reference/value"][:, 1]
        energy = h5["pde/totals/value"][:, 3]
    k = np.minimum.accumulate(t_ratio * energy / energy[0])
    return np.interp(ratio, k[::-1], t[::-1], left=np.nan)


def reached(s, s_run, values, stopped):
    """``values`` sampled at ``s_run`` resampled to ``s``; if the run ``stopped``, NaN beyond its last sample (a
    complete run's last sample may sit up to one interval before the end: it is held there)."""
    out = resample(s, s_run, values)
    if stopped:
        out[s > s_run[-1] * (1 + 1e-9)] = np.nan
    return out


def run_spontaneous(sec, alpha, delta_star0, h5, outdir, name):
    """Run MD, PDE and linear theory; write ``compare/spontaneous/``, a figure and a table."""
    from pde import FileStorage

    from ..pde.run import run_scene as pde_run_scene  # imported only when a scene compares with the PDE
    from ..pde.storage import snapshots_path

    sec = {**DEFAULTS, **sec, "pde": {**DEFAULTS["pde"], **sec.get("pde", {})}}
    check(sec)
    md_path = run_md(sec, alpha, delta_star0, outdir)
    md = read_md(md_path)
    box_l = md.box * sec["density"]                 # box in units l = 1/n
    k = 2 * math.pi / box_l
    fields, d_start = start_fields(md_path, sec, box_l)
    after = md.tau >= sec["tau_start"] - 1e-9
    tau = md.tau[after]
    cooled = cooling_ratio(md.temperature[after])
    if sec["time_axis"] == "collisions":
        s = s_of_tau(alpha, d_start, tau - tau[0])
    else:                        # the homogeneous state's own clock; with "energy" the linear theories' only
        s = s_of_temperature(alpha, d_start, cooled)
    (outdir / "pde").mkdir(parents=True, exist_ok=True)
    npz = outdir / "pde" / "start_fields.npz"
    with open(npz.with_suffix(".tmp"), "wb") as f:       # atomic: the PDE never reads a partial file
        np.savez(f, **dict(zip(("rho", "w_x", "w_y", "theta"), fields)))
    os.replace(npz.with_suffix(".tmp"), npz)
    dense = TransportTable(alpha, density=sec["density"])
    options = pde_options(sec["pde"], "spontaneous")
    if "noise" in options:          # each member of an ensemble its own noise: by default the MD's seed
        options["noise"] = {"seed": sec["seed"], **options["noise"]}
    runs = {}
    for model in sec["pde_models"]:
        table_keys, clock = model_run(model, sec["density"])
        t_end = float(s[-1]) / clock * (OWN_CLOCK_MARGIN if sec["time_axis"] == "energy" else 1.0)
        interval = min(0.25, t_end / 200)
        cfg = dict(alpha=alpha, delta_star0=d_start, t_end=t_end, box=[box_l, box_l], fields=str(npz),
                   track=[[k, 0.0], [0.0, k]], sample_interval=interval, progress=False,
                   sonine=sec["sonine"], **table_keys,
                   snapshot_every=max(1, int(t_end / interval) // 100) if sec["snapshots"] else 0,
                   **options)
        try:
            path, stop = pde_run_scene({"pde": cfg}, outdir / PDE_MODELS[model]), ""
        except UnphysicalStateError as err:     # compared as far as it got (its samples are in pde.h5.part)
            path, stop = outdir / PDE_MODELS[model] / "pde.h5.part", str(err)
            logging.getLogger(__name__).warning("spontaneous: the %s PDE stopped: %s", model, err)
        s_pde, raw = read_modes(path)
        if sec["time_axis"] == "energy":       # the run at its own s of each MD sample
            on_axis = resample(own_clock(path, cooled), s_pde, raw)
        else:
            on_axis = reached(s, s_pde * clock, raw, stop)
        runs[PDE_MODELS[model]] = (path, clock, float(s_pde[-1] * clock), on_axis, stop)
    results, rows = {}, []
    noise = noise_level(sec["N"])
    grp = h5.create_group("compare/spontaneous")
    ax = scales(grp, tau=tau, field=list(FIELDS))
    labelled(grp, "s", s, [ax["tau"]], units=f"s of the models' clock ({sec['time_axis']} axis)")
    for j, direction in enumerate("xy"):
        md_modes = md.modes(direction)[after]
        start = dict(zip(FIELDS, md_modes[0]))
        linear = linear_modes(alpha, d_start, k, s, **start).amplitudes()
        # the Enskog theory at the MD's density, at seed time s/chi (docs/enskog.md#linear-equations)
        enskog = linear_modes(alpha, d_start, k, s / dense.factors.chi, table=dense, **start).amplitudes()
        results[direction] = {"md": md_modes, **{curve: on_axis[:, j] for curve, (*_, on_axis, _) in runs.items()},
                              "linear": linear, "linear_enskog": enskog}
        sub = grp.create_group(f"k_{direction}")
        for key, value in results[direction].items():
            labelled(sub, key, value, [ax["tau"], ax["field"]], units=AMPLITUDE_UNITS)
        for other in (*runs, "linear", "linear_enskog"):
            first = [float(s[i]) if i >= 0 else math.inf
                     for i in first_departures(results[direction][other], md_modes, noise)]
            rms = np.sqrt(np.nanmean(np.abs(results[direction][other] - md_modes) ** 2, axis=0))
            labelled(sub, f"first_departure_{other}", first, [ax["field"]], units="s")
            labelled(sub, f"rms_{other}", rms, [ax["field"]], units=AMPLITUDE_UNITS)
            rows.append((direction, other, first, rms))
    grp.attrs.update(alpha=alpha, delta_star_start=d_start, tau_start=sec["tau_start"], k=k, N=sec["N"],
                     harmonics=sec["harmonics"], noise_threshold=noise, fields=",".join(FIELDS),
                     density=sec["density"], chi=dense.factors.chi, pde_models=",".join(runs), sonine=sec["sonine"],
                     time_axis=sec["time_axis"])
    for curve, (_, _, s_end, _, stop) in runs.items():
        grp.attrs[f"{curve}_s_end"] = s_end          # the run's last time on the MD's clock; < s[-1] if it stopped
        grp.attrs[f"{curve}_stopped"] = stop
    fig = outdir / f"{name}_spontaneous.png"
    compare_plots.plot_spontaneous(s, tau, results, noise, fig, title=(
        f"alpha={alpha}, N={sec['N']}, PDE and linear theory from the MD at tau={sec['tau_start']:g} "
        f"(Delta*={d_start:.3g}), k_min={k:.4g}"))
    stops = "".join(f"\nThe {curve} run stopped at s = {s_end:.3g} (MD clock): {stop}\n"
                    for curve, (_, _, s_end, _, stop) in runs.items() if stop)
    clusters = ""
    if sec["snapshots"]:            # the MD's clusters at ~1 l, against the Enskog gas's limit PHI_MAX
        cells = max(1, round(box_l))
        with h5py.File(md_path, "r") as fm:
            densest = [densest_cell(snapshot(fm, t)[0], md.box, cells) for t in sec["snapshots"]]
        grp["md_snapshot_tau"], grp["md_densest_cell"] = np.asarray(sec["snapshots"], dtype=float), densest
        grp.attrs["md_densest_cell_side"] = box_l / cells
        packing = packing_fraction(sec["density"])
        clusters = (f"\nThe MD's densest cell of side {box_l / cells:.3g} l: " + "; ".join(
            f"tau = {t:g}: n/n_H = {d:.2f}, phi = {packing * d:.3f}" for t, d in zip(sec["snapshots"], densest))
            + f" (the Enskog gas ends at phi = {PHI_MAX})\n")
    (outdir / f"{name}_spontaneous.md").write_text(compare_plots.departure_markdown(rows, noise) + stops + clusters)
    if not sec["snapshots"]:
        return [fig]
    maps = outdir / f"{name}_snapshots.png"
    pde_path, clock, _, _, _ = next(iter(runs.values()))     # the maps of the first model
    with h5py.File(md_path, "r") as fm, FileStorage(snapshots_path(pde_path), write_mode="readonly") as fp:
        positions = [snapshot(fm, tau)[0] for tau in sec["snapshots"]]
        s_maps = np.interp(sec["snapshots"], tau, s)
        times = fp.times[()] * clock
        pick = [int(np.argmin(np.abs(times - x))) for x in s_maps]
        density = [1 + fp.data[i, 0] for i in pick]
        compare_plots.plot_snapshots(positions, md.box, density, sec["snapshots"],
                                     [float(np.interp(times[i], s, tau)) for i in pick], maps)
    return [fig, maps]
