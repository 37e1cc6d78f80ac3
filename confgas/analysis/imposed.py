"""Imposed-perturbation comparison: an MD ensemble, the nonlinear PDE and the linear theory, all
started from the same macroscopic Fourier mode (issue: "mode by mode, against MD").

Scene table ``[imposed]`` (with ``[model] alpha`` and ``[initial] delta_star0``)::

    N = 4000            disks per MD run          density = 0.05
    field = "w_perp"    rho, w_par, w_perp or theta: the imposed mode, amplitude * cos(k.r)
    amplitude = 0.1     (velocity in units v0(0); rho, theta relative)
    direction = "x"     k along x or y; k = 2 pi l/L = k_min (units 1/l), where the MD records
                        its modes
    seeds = 8           MD ensemble size (seeds 0 .. seeds-1)
    time_axis = "collisions"   or "temperature": map MD samples to s by collision count or by
                        the measured T(tau)/T(0) (see :mod:`confgas.analysis.md_data`)
    antithetic = true   each seed runs with +amplitude and -amplitude from the same thermal state;
                        the member is (run+ - run-)/2, which cancels the spontaneous fluctuation
                        already present in the initial state (and every even-order term)
    tau_max = 60        MD run length, collisions per particle;  sample_every = 0.5
    executor = "local"  or "serial", "dask" (+ scheduler = "tcp://..." for a running cluster)
    pde = {grid = [32, 32], scheme = "spectral", solver = "runge-kutta", tolerance = 1e-9}
    pde_models = ["dilute", "enskog"]   the PDE's transport model: dilute (curve "pde"), Enskog at the MD's
                        density (curve "pde_enskog", on the clock s/chi, docs/enskog.md#nonlinear-equations)

The MD time axis is mapped to s by the collision count or by the temperature (``time_axis``,
:mod:`confgas.analysis.md_data`).
"""

import math
import warnings

import numpy as np

from ..io import labelled, scales
from ..params import HydrodynamicsWarning, check_hydrodynamic_box, check_int, check_positive, check_range
from ..theory import TransportTable, linear_modes
from ..theory.enskog import density_factors
from . import compare_plots
from .executor import Task, run_tasks
from .md_data import read_md, s_of_tau, s_of_temperature
from .modes import AMPLITUDE_UNITS, FIELDS, mode_noise
from .pde_data import PDE_MODELS, check_models, model_run, pde_options, read_modes, resample
from .tasks import md_task

DEFAULTS = dict(N=4000, density=0.05, field="w_perp", amplitude=0.1, direction="x", seeds=8, antithetic=True,
                time_axis="collisions",
                tau_max=60.0, sample_every=0.5, executor="local", scheduler=None, workers=None,
                pde_models=["dilute", "enskog"],
                pde=dict(grid=[32, 32], scheme="spectral", solver="runge-kutta", tolerance=1e-9))


def check(sec):
    """Refuse bad [imposed] values before anything runs."""
    sec = {**DEFAULTS, **sec}
    if sec["field"] not in FIELDS:
        raise ValueError(f"imposed.field = {sec['field']!r}; allowed {FIELDS}")
    if sec["direction"] not in ("x", "y"):
        raise ValueError(f"imposed.direction = {sec['direction']!r}; allowed 'x' or 'y'")
    if sec["time_axis"] not in ("collisions", "temperature"):
        raise ValueError(f"imposed.time_axis = {sec['time_axis']!r}; allowed 'collisions' or 'temperature'")
    check_int("imposed.seeds", sec["seeds"], 1)
    check_int("imposed.N", sec["N"], 2)
    check_range("imposed.amplitude", abs(sec["amplitude"]), 0.0, 1.0, lo_open=True, hi_open=True)
    for key in ("density", "tau_max", "sample_every"):
        check_positive(f"imposed.{key}", sec[key])
    check_hydrodynamic_box("imposed", sec["N"], sec["density"])
    check_models(sec["pde_models"], "imposed")
    # the ensemble mean of the imposed mode must stand out of its noise (three standard errors)
    se = mode_noise(sec["N"])[FIELDS.index(sec["field"])] / math.sqrt(sec["seeds"])
    if abs(sec["amplitude"]) < 3 * se:
        need = math.ceil(sec["N"] * sec["seeds"] * (3 * se / abs(sec["amplitude"])) ** 2)
        warnings.warn(f"imposed: amplitude = {abs(sec['amplitude']):g} of {sec['field']} is below three standard "
                      f"errors ({3 * se:.3g}) of the mean of {sec['seeds']} runs of {sec['N']} disks: the mode cannot "
                      f"be measured; raise N x seeds to >= {need}", HydrodynamicsWarning, stacklevel=2)


def geometry(sec):
    """Box side L (sigma), length unit l = 1/n, box in l, and the wavevector k_min (units 1/l)."""
    box = math.sqrt(sec["N"] / sec["density"])
    length = 1 / sec["density"]
    k = 2 * math.pi * length / box
    kvec = [k, 0.0] if sec["direction"] == "x" else [0.0, k]
    return box, length, box / length, k, kvec


def md_scene(sec, alpha, delta_star0, seed, sign=1):
    """The MD scene of one ensemble member (``sign`` flips the imposed amplitude; no checkpoint:
    a short member is simply rerun)."""
    return {"md": dict(N=sec["N"], density=sec["density"], T0=1.0, alpha=alpha, delta_star0=delta_star0, seed=seed,
                       tau_max=sec["tau_max"], sample_every=sec["sample_every"], checkpoint_every=0,
                       mode=dict(field=sec["field"], amplitude=sign * sec["amplitude"], direction=sec["direction"]))}


def run_md_ensemble(sec, alpha, delta_star0, outdir):
    """Run the ensemble; return (members' amplitudes (M, n, 4), tau, mean T(tau)/T(0), outcomes).

    A member is one run, or with ``antithetic`` the half-difference of the +/- pair of a seed.
    Members with a failed run are left out (and reported in the outcomes).
    """
    signs = (1, -1) if sec["antithetic"] else (1,)
    tasks = [Task(f"seed{i}{'+-'[j]}", md_task, outdir / "md" / f"seed{i}{'+-'[j]}",
                  dict(scene=md_scene(sec, alpha, delta_star0, i, sign)), expect="md.h5")
             for i in range(sec["seeds"]) for j, sign in enumerate(signs)]
    outcomes = run_tasks(tasks, executor=sec["executor"], scheduler=sec["scheduler"], workers=sec["workers"],
                         report=outdir / "md" / "tasks.json")
    by_key = {o.key: read_md(o.path) for o in outcomes if o.status in ("ok", "skipped")}
    members, temps, tau = [], [], None
    for i in range(sec["seeds"]):
        runs = [by_key.get(f"seed{i}{'+-'[j]}") for j in range(len(signs))]
        if any(r is None for r in runs):
            continue
        n = min(len(r.tau) for r in runs)
        modes = [r.modes(sec["direction"])[:n] for r in runs]
        members.append(modes[0] if len(modes) == 1 else (modes[0] - modes[1]) / 2)
        temps += [r.temperature[:n] / r.temperature[0] for r in runs]
        tau = runs[0].tau[:n] if tau is None or len(tau) > n else tau
    if not members:
        return None, None, None, outcomes
    n = min(len(m) for m in members)
    return (np.stack([m[:n] for m in members]), tau[:n], np.mean([t[:n] for t in temps], axis=0), outcomes)


def run_pde(sec, alpha, delta_star0, s_max, outdir, model="dilute"):
    """The PDE with the transport ``model`` from the same mode to the MD's ``s_max``; returns (s on the MD's
    clock, canonical amplitudes (n, 4))."""
    from ..pde.run import run_scene as pde_run_scene  # imported only when a scene compares with the PDE

    _, _, box_l, _, kvec = geometry(sec)
    table_keys, clock = model_run(model, sec["density"])
    t_end = s_max / clock
    cfg = dict(alpha=alpha, delta_star0=delta_star0, t_end=t_end, box=[box_l, box_l], track=[kvec],
               modes=[{"k": kvec, sec["field"]: sec["amplitude"]}], sample_interval=min(0.25, t_end / 200),
               progress=False, **table_keys, **pde_options(sec["pde"], "imposed"))
    s_pde, modes = read_modes(pde_run_scene({"pde": cfg}, outdir / PDE_MODELS[model]))
    return s_pde * clock, modes[:, 0, :]


def ensemble_stats(members):
    """Mean and standard error over the members (M, n, 4), per sample (complex: SE of re, im)."""
    mean = members.mean(axis=0)
    if len(members) < 2:
        return mean, np.full(mean.shape, np.nan, dtype=complex)
    se = (members.real.std(axis=0, ddof=1) + 1j * members.imag.std(axis=0, ddof=1)) / math.sqrt(len(members))
    return mean, se


def discrepancy_table(curves: dict, md_se, amplitude):
    """Per field and pair of curves: RMS over time of |difference| relative to the imposed
    amplitude, and for MD the mean squared z-score |diff|^2/|SE|^2 (about 1 when the difference
    is noise; samples are correlated in time, so read it as a typical size, not a chi^2 test)."""
    rows = []
    names = list(curves)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            diff = curves[a] - curves[b]
            rms = np.sqrt(np.mean(np.abs(diff) ** 2, axis=0)) / abs(amplitude)
            z2 = None
            if "md" in (a, b) and np.all(np.isfinite(md_se)):
                var = np.abs(md_se) ** 2
                z2 = np.mean(np.abs(diff) ** 2 / np.where(var > 0, var, np.inf), axis=0)
            rows.append((a, b, rms, z2))
    return rows


def run_imposed(sec, alpha, delta_star0, h5, outdir, name):
    """Run the three descriptions, write ``compare/imposed/`` into ``h5``, a figure and a table."""
    sec = {**DEFAULTS, **sec, "pde": {**DEFAULTS["pde"], **sec.get("pde", {})}}
    check(sec)
    box, length, box_l, k, kvec = geometry(sec)
    members, tau, t_ratio, outcomes = run_md_ensemble(sec, alpha, delta_star0, outdir)
    if members is None:
        raise RuntimeError(f"no complete MD ensemble member: {next(o.error for o in outcomes if o.error)}")
    md_mean, md_se = ensemble_stats(members)
    if sec["time_axis"] == "temperature":
        s = s_of_temperature(alpha, delta_star0, t_ratio)
    else:
        s = s_of_tau(alpha, delta_star0, tau)
    lin = linear_modes(alpha, delta_star0, k, s, **{sec["field"]: sec["amplitude"]})
    linear = lin.amplitudes()
    # the Enskog theory at the MD's density (docs/enskog.md#linear-equations): the same MD samples are at
    # seed time s/chi, since its collisions (and cooling) run chi times faster
    chi = density_factors(sec["density"]).chi
    enskog = linear_modes(alpha, delta_star0, k, s / chi, table=TransportTable(alpha, density=sec["density"]),
                          **{sec["field"]: sec["amplitude"]}).amplitudes()
    pde = {PDE_MODELS[m]: resample(s, *run_pde(sec, alpha, delta_star0, s[-1], outdir, m)) for m in sec["pde_models"]}
    curves = {"md": md_mean, **pde, "linear": linear, "linear_enskog": enskog}
    table = discrepancy_table(curves, md_se, sec["amplitude"])
    grp = h5.create_group("compare/imposed")
    grp.attrs.update(alpha=alpha, delta_star0=delta_star0, k=k, box_sigma=box, length_unit_sigma=length,
                     field=sec["field"], amplitude=sec["amplitude"], direction=sec["direction"],
                     members=len(members), antithetic=sec["antithetic"],
                     runs_failed=sum(o.status == "failed" for o in outcomes),
                     enskog_chi=density_factors(sec["density"]).chi, fields=",".join(FIELDS),
                     time_axis=sec["time_axis"], time_axis_note=(
                         "s from MD collisions per particle via the dilute theory's tau(s); the seed's (2.15) "
                         "time is s/enskog_chi" if sec["time_axis"] == "collisions" else
                         "s where the theory's T_H(s)/T_H(0) equals the MD ensemble's T(tau)/T(0)"))
    ax = scales(grp, tau=tau, field=list(FIELDS))
    labelled(grp, "s", s, [ax["tau"]], units=f"s of the models' clock ({sec['time_axis']} axis)")
    labelled(grp, "md_T_ratio", t_ratio, [ax["tau"]], units="T(tau)/T(0)")
    for key, value in dict(md_mean=md_mean, md_se=md_se, **pde, linear=linear, linear_enskog=enskog).items():
        labelled(grp, key, value, [ax["tau"], ax["field"]], units=AMPLITUDE_UNITS)
    for a, b, rms, z2 in table:
        labelled(grp, f"rms_{a}_vs_{b}", rms, [ax["field"]], units="fraction of the imposed amplitude")
        if z2 is not None:
            labelled(grp, f"z2_{a}_vs_{b}", z2, [ax["field"]])
    fig = outdir / f"{name}_imposed.png"
    compare_plots.plot_comparison(s, curves, md_se, fig, title=(
        f"alpha={alpha}, Delta*(0)={delta_star0:g}, k={k:.4g}, {sec['field']}(0)={sec['amplitude']:g}, "
        f"MD: {len(members)} {'antithetic pairs' if sec['antithetic'] else 'runs'} x N={sec['N']}"))
    md_table = compare_plots.table_markdown(table, k, len(members))
    (outdir / f"{name}_imposed.md").write_text(md_table)
    return [fig]
