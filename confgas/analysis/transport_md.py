"""Shear viscosity measured from the MD: decay of an imposed transverse mode in the steady state.

In the steady state (zeta* = 0) a transverse velocity mode obeys ``d omega_perp/ds = -eta* k^2
omega_perp`` (docs/hydrodynamics.md#linear-equations), so its decay rate per unit ``s = int v0 dt/l`` divided by
``k^2`` (k in
units 1/l) is eta*.  Per alpha and seed, one run:

1. random disks at T = 1 with ``Delta = Delta*_st sqrt(2)`` (first Sonine), so ``T_st ~ 1``;
   ``tau_equil`` collisions per particle reach the steady state, whose T, a2 and a3 are averaged
   over the second half of that stretch;
2. from that state two decay runs with ``v_x += +-amplitude v0 cos(k y)`` for every harmonic
   ``h`` at once (``k = 2 pi h/L``): a pure shear flow ``u_x(y)`` has no advection, so the
   harmonics stay independent at any amplitude (up to viscous heating; crossed waves
   ``u_x(y) + u_y(x)`` would couple through ``u.grad u`` at Reynolds numbers ~1).  The
   antithetic member ``(b+ - b-)/2`` of each projection ``b = (2/N) sum v_x cos(k y)/v0``
   cancels the thermal fluctuation already present at the start.  The run lasts ``efolds``
   first-Sonine decay times of the lowest harmonic;
3. a least-squares fit ``B exp(-lambda s)`` of each member over ``efolds`` decay times of its
   harmonic gives ``eta*(k) = lambda/k^2``.

Across seeds: mean and standard error; eta*(k) is extrapolated to k -> 0 by a weighted straight
line in k^2.  The MD is at finite density: eta* in units of the dilute ``m n l v0`` is divided by
the Enskog factor of the Delta model at its steady state (:func:`enskog_viscosity_factor`,
docs/enskog.md; 1.019 at alpha = 0.7, n = 0.05, and Gass's elastic 1.0235 at alpha -> 1) to compare
with the dilute theory; :mod:`.enskog_md` compares with the Enskog theory directly at several densities.

Scene table ``[transport_md]`` (defaults in :data:`DEFAULTS`)::

    alphas = [0.5, 0.7, 0.9]   N = 8000   density = 0.05   harmonics = [1, 2, 3]
    amplitude = 0.2            seeds = 8   tau_equil = 40   efolds = 2.0   samples = 90

Output below the scene folder: ``transport_md/alpha<a>_seed<s>.h5`` (one atomic file per run, so an
interrupted scene resumes where it stopped) and ``transport_md.h5`` with the table (layout in
:func:`write_summary`), ``transport_md.md`` (the table as text) and ``transport_md.png``.
"""

import json
import math
import time
from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure
from scipy.optimize import curve_fit
from tqdm import tqdm

from .. import reuse
from ..io import atomic_h5, write_parameters, write_text_atomic
from ..params import check_alpha, check_int, check_positive, check_range, with_defaults
from ..theory import closed_forms as cf
from ..theory.enskog import density_factors

DEFAULTS = dict(alphas=[0.5, 0.7, 0.9], N=8000, density=0.05, harmonics=[1, 2, 3], amplitude=0.2, seeds=8,
                tau_equil=40.0, efolds=2.0, samples=90, steady_densities=[], steady_N=4000, steady_seeds=4)
RUN_KEYS = ("N", "density", "harmonics", "amplitude", "tau_equil", "efolds", "samples")   # what a decay run depends on
STEADY_KEYS = ("steady_N", "tau_equil")
STRETCH = 1e-9


def check(sec) -> dict:
    """Validated ``[transport_md]`` with defaults filled in (ValueError naming the key)."""
    sec = with_defaults("transport_md", sec, DEFAULTS)
    for a in sec["alphas"]:
        check_range("transport_md.alphas", check_alpha(a), 0.0, 1.0, hi_open=True)
    for h in sec["harmonics"]:
        check_int("transport_md.harmonics", h, 1)
    check_int("transport_md.N", sec["N"], 16)
    check_int("transport_md.seeds", sec["seeds"], 2)
    check_int("transport_md.samples", sec["samples"], 4)
    check_int("transport_md.steady_N", sec["steady_N"], 16)
    check_int("transport_md.steady_seeds", sec["steady_seeds"], 2)
    for n in sec["steady_densities"]:
        check_range("transport_md.steady_densities", n, 0.0, 0.2, lo_open=True)
    check_range("transport_md.density", sec["density"], 0.0, 0.2, lo_open=True)
    check_range("transport_md.amplitude", sec["amplitude"], 0.0, 0.5, lo_open=True)
    for key in ("tau_equil", "efolds"):
        check_positive(f"transport_md.{key}", sec[key])
    return sec


def enskog_viscosity_factor(alpha, density) -> float:
    """eta*_Enskog/eta*_dilute of the Delta model at its steady state (docs/enskog.md#navier-stokes-coefficients);
    for alpha = 1 (Delta* -> 0) the elastic factor of Gass (1971)."""
    from ..theory import TransportTable

    d = max(_first_sonine_steady(alpha).delta_star, 1e-13)
    return float(TransportTable(alpha, density=density)(d).eta / TransportTable(alpha)(d).eta)


def mode_projections(pos, vel, ks, v0):
    """b[harmonic] = (2/N) sum_i v_x,i cos(k y_i)/v0 for every wavenumber in ``ks``."""
    return np.array([2 * float(np.cos(k * pos[:, 1]) @ vel[:, 0]) / (len(pos) * v0) for k in ks])


def equilibrate(alpha, N, density, seed, tau_equil):
    """Random disks at T = 1 with Delta = Delta*_st sqrt(2) run for ``tau_equil`` collisions per
    particle; returns the simulation and (T, a2, a3) at 40 instants of the second half."""
    from ..md import EDMD  # the MD kernels are compiled only when a scene needs them
    from ..md.observables import sample

    d_st = _first_sonine_steady(alpha).delta_star
    sim = EDMD.random(N, density, T0=1.0, seed=seed, alpha=alpha, delta=d_st * math.sqrt(2))
    per_tau = sim.N // 2
    sim.run(int(tau_equil / 2 * per_tau))
    stats = []
    for _ in range(40):
        sim.run(int(tau_equil / 80 * per_tau))
        s = sample(*sim.state(), sim.box)
        stats.append((s["temperature"], s["a2"], s["a3"]))
    return sim, np.array(stats)


def steady_run(alpha, sec, seed):
    """One seed: the steady state (T, a2, a3) and the antithetic decay members.

    Every harmonic is imposed at once (module docstring).  ``s = int v0(t)/l dt`` uses the
    peculiar temperature (the modes' kinetic energy ``b^2 v0^2/4`` per disk removed), so viscous
    heating does not bias the rates.
    """
    from ..md import EDMD

    sim, stats = equilibrate(alpha, sec["N"], sec["density"], seed, sec["tau_equil"])
    n, box = sim.N, sim.box
    per_tau = n // 2
    T = float(stats[:, 0].mean())
    v0, ell = math.sqrt(2 * T), 1 / sec["density"]
    eta1 = _first_sonine_steady(alpha).y[2]
    ks = np.array([2 * math.pi * h / box for h in sec["harmonics"]])
    s_end = sec["efolds"] / (eta1 * (ks.min() * ell) ** 2)
    # collisions per unit s: sqrt(2 pi)(1 - a2/16) times the Enskog factor chi of the collision rate
    step = max(1, int(s_end * cf.collision_rate(float(stats[:, 1].mean())) * density_factors(sec["density"]).chi
                      * per_tau / sec["samples"]))
    pos0, vel0 = sim.state()
    records = []
    for sign in (1.0, -1.0):
        vel = vel0.copy()
        for k in ks:
            kick = sign * sec["amplitude"] * v0 * np.cos(k * pos0[:, 1])
            vel[:, 0] += kick - kick.mean()
        # disks that just collided touch (distance 1 up to rounding), which the constructor
        # refuses as overlap: restart in a box larger by 1e-9 relative (density change 2e-9)
        run = EDMD(pos0 * (1 + STRETCH), vel, box * (1 + STRETCH), alpha=alpha, delta=sim.delta)
        t, b, temp = [], [], []
        for i in range(sec["samples"] + 1):
            if i:
                run.run(step)
            p, v = run.state()
            t.append(run.time)
            b.append(mode_projections(p, v, ks, v0))
            temp.append(0.5 * np.mean(np.sum(v * v, axis=1)) - np.sum(b[-1] ** 2) * v0**2 / 4)
        t, temp = np.array(t), np.array(temp)
        speed = np.sqrt(2 * temp)    # s = int v0(t) dt / l, trapezoidal
        s_axis = np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5 * (speed[1:] + speed[:-1]))]) / ell
        records.append((s_axis, np.array(b)))
    # both runs share the event count, not the clock: put the minus run on the plus run's s axis
    (s_p, b_p), (s_m, b_m) = records
    b_m = np.stack([np.interp(s_p, s_m, b_m[:, j]) for j in range(len(ks))], axis=1)
    out = dict(T=stats[:, 0], a2=stats[:, 1], a3=stats[:, 2], harmonics={})
    for j, h in enumerate(sec["harmonics"]):
        out["harmonics"][h] = dict(k_star=ks[j] * ell, s=s_p, member=(b_p[:, j] - b_m[:, j]) / 2)
    return out


def member_rate(alpha, efolds, rec):
    """eta*(k) of one seed and harmonic: the fit over the first ``efolds`` first-Sonine decay
    times of that harmonic (at least 4 samples)."""
    s, member = rec["s"], rec["member"]
    k2 = rec["k_star"] ** 2
    keep = s <= 1.05 * efolds / (_first_sonine_steady(alpha).y[2] * k2)
    keep[:4] = True
    return decay_rate(s[keep], member[keep]) / k2


def _first_sonine_steady(alpha):
    from ..theory import steady_state

    return steady_state(alpha)


def decay_rate(s, b):
    """lambda of the least-squares fit b = B exp(-lambda s)."""
    guess = (b[0], max(-np.polyfit(s[:len(s) // 2], np.log(np.abs(b[:len(s) // 2]) + 1e-12), 1)[0], 1e-6))
    (B, lam), _ = curve_fit(lambda x, B, lam: B * np.exp(-lam * x), s, b, p0=guess, maxfev=10000)
    return float(lam)


def extrapolate(x, y, err):
    """Weighted straight line y = y0 + c x (x = k^2 or the density): (y0, its standard error, c)."""
    x = np.asarray(x, dtype=float)
    w = 1 / np.asarray(err) ** 2
    A = np.stack([np.ones_like(x), x], axis=1)
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * np.asarray(y)))
    return float(coef[0]), float(math.sqrt(cov[0, 0])), float(coef[1])


def run_file(outdir, alpha, seed, density=None) -> Path:
    """A decay run's file, or (``density`` given) a steady-state-only run's file."""
    name = f"alpha{alpha:g}_seed{seed}.h5" if density is None else f"steady_alpha{alpha:g}_n{density:g}_seed{seed}.h5"
    return Path(outdir) / "transport_md" / name


def run_fingerprint(alpha, seed, sec, keys) -> str:
    """:func:`confgas.reuse.fingerprint` of a run: alpha, seed, the settings ``keys`` and the code of the runs."""
    return reuse.fingerprint(dict(alpha=alpha, seed=seed, **{k: sec[k] for k in keys}), code=[steady_run])


def write_run(path, alpha, seed, sec, res, seconds, keys=RUN_KEYS):
    """One run file: attrs alpha, seed, scene (JSON), fingerprint, seconds (its wall time); datasets T, a2, a3
    (steady samples); groups h<harmonic>/ with attr k_star and datasets s, member."""
    with atomic_h5(path) as h5:
        h5.attrs.update(alpha=alpha, seed=seed, scene=json.dumps({k: sec[k] for k in keys}), seconds=seconds,
                        fingerprint=run_fingerprint(alpha, seed, sec, keys))
        for key in ("T", "a2", "a3"):
            h5[key] = res[key]
        for h, rec in res.get("harmonics", {}).items():
            g = h5.create_group(f"h{h}")
            g.attrs["k_star"] = rec["k_star"]
            g["s"], g["member"] = rec["s"], rec["member"]


def run_scene(scene, outdir) -> Path:
    """Run (or resume) every missing (alpha, seed) and write the summary; return its path."""
    sec = check(scene.get("transport_md", {}))
    outdir = Path(outdir)
    jobs = [(a, s, None) for a in sec["alphas"] for s in range(sec["seeds"])]
    jobs += [(a, s, n) for a in sec["alphas"] for n in sec["steady_densities"] for s in range(sec["steady_seeds"])]
    run_time = 0.0
    for alpha, seed, density in tqdm(jobs, desc="transport_md", unit="run"):
        path = run_file(outdir, alpha, seed, density)
        keys = RUN_KEYS if density is None else STEADY_KEYS
        if not _done(path, alpha, seed, sec, keys):
            start = time.perf_counter()
            if density is None:
                res = steady_run(alpha, sec, seed)
            else:
                stats = equilibrate(alpha, sec["steady_N"], density, seed, sec["tau_equil"])[1]
                res = dict(T=stats[:, 0], a2=stats[:, 1], a3=stats[:, 2])
            write_run(path, alpha, seed, sec, res, time.perf_counter() - start, keys)
        with h5py.File(path, "r") as h5:
            run_time += float(h5.attrs.get("seconds", np.nan))
    return write_summary(outdir, sec, run_time)


def _done(path, alpha, seed, sec, keys) -> bool:
    """A run file of the same settings (``keys`` of ``sec``) and code exists; other files are recomputed."""
    stored = None
    if path.exists():
        with h5py.File(path, "r") as h5:
            stored = h5.attrs.get("fingerprint")
    return reuse.decide(f"transport_md run {path}", stored, run_fingerprint(alpha, seed, sec, keys))


def collect(outdir, sec) -> dict:
    """Per alpha: steady T, a2, a3 (mean, SE over seeds), eta*(k) per harmonic and eta*(k -> 0)."""
    results = {}
    for alpha in sec["alphas"]:
        T, a2, a3, rates = [], [], [], {h: [] for h in sec["harmonics"]}
        k_star = {}
        for seed in range(sec["seeds"]):
            with h5py.File(run_file(outdir, alpha, seed), "r") as h5:
                T.append(h5["T"][()].mean())
                a2.append(h5["a2"][()].mean())
                a3.append(h5["a3"][()].mean())
                for h in sec["harmonics"]:
                    g = h5[f"h{h}"]
                    k_star[h] = float(g.attrs["k_star"])
                    rec = dict(k_star=k_star[h], s=g["s"][()], member=g["member"][()])
                    rates[h].append(member_rate(alpha, sec["efolds"], rec))
        factor = enskog_viscosity_factor(alpha, sec["density"])
        k2 = np.array([k_star[h] ** 2 for h in sec["harmonics"]])
        eta_k = np.array([np.mean(rates[h]) for h in sec["harmonics"]]) / factor
        eta_err = np.array([_se(rates[h]) for h in sec["harmonics"]]) / factor
        eta0, eta0_err, slope = extrapolate(k2, eta_k, eta_err) if len(k2) > 1 else (eta_k[0], eta_err[0], 0.0)
        d_st = _first_sonine_steady(alpha).delta_star
        res = dict(T_st=(np.mean(T), _se(T)), a2=(np.mean(a2), _se(a2)), a3=(np.mean(a3), _se(a3)),
                   delta=d_st * math.sqrt(2), k2=k2, eta_k=eta_k, eta_k_err=eta_err, eta0=(eta0, eta0_err), slope=slope)
        if sec["steady_densities"]:
            res["dilute"] = _dilute_limit(outdir, sec, alpha, {k: res[k] for k in ("T_st", "a2", "a3")})
        results[alpha] = res
    return results


def _dilute_limit(outdir, sec, alpha, main) -> dict:
    """T_st, a2, a3 against density (the steady-only runs and the main runs): per quantity the
    (density, mean, SE) table and the weighted straight line's value at n = 0 (value, SE)."""
    table = {key: [(sec["density"], *main[key])] for key in main}
    for n in sec["steady_densities"]:
        per_seed = {key: [] for key in main}
        for seed in range(sec["steady_seeds"]):
            with h5py.File(run_file(outdir, alpha, seed, n), "r") as h5:
                for key, name in (("T_st", "T"), ("a2", "a2"), ("a3", "a3")):
                    per_seed[key].append(h5[name][()].mean())
        for key, vals in per_seed.items():
            table[key].append((n, float(np.mean(vals)), _se(vals)))
    out = {}
    for key, rows in table.items():
        n, y, e = (np.array(c) for c in zip(*sorted(rows)))
        out[key] = dict(table=np.stack([n, y, e], axis=1), zero=extrapolate(n, y, e)[:2])
    return out


def _se(x):
    x = np.asarray(x, dtype=float)
    return float(x.std(ddof=1) / math.sqrt(len(x)))


THEORY_ORDERS = (   # (label, homogeneous Sonine order K_hom, linearised, Chapman–Enskog terms; 0: no eta*)
    ("first Sonine (seed)", 2, True, 1), ("a2; 3-term CE (table sonine=3)", 2, True, 3),
    ("a2, a3; 3-term CE", 3, True, 3), ("a2..a5 (homogeneous only)", 5, True, 0),
    ("a2..a5 not linearised (homogeneous only)", 5, False, 0))


def theory_rows(alpha, delta):
    """Theory at each order: (label, a2, a3, T_st, eta*_st), T_st = Delta^2/(2 Delta*_st^2) (m = 1)."""
    from ..theory import sonine
    from ..theory.sonine_transport import steady_eta

    rows = []
    for label, K, linear, terms in THEORY_ORDERS:
        st = sonine.steady_state(alpha, K, linear)
        eta = steady_eta(alpha, K, terms) if terms else float("nan")
        rows.append((label, st.a2, st.a3, delta**2 / (2 * st.delta_star**2), eta))
    return rows


def write_summary(outdir, sec, run_time) -> Path:
    """``transport_md.h5``: attrs run_time (MD seconds, summed over the run files), scene; per alpha a group
    ``alpha<a>`` with datasets
    k2, eta_k, eta_k_err (Enskog-corrected MD), attrs T_st, a2, a3, eta0 (each [mean, SE]) and
    ``theory`` (JSON rows: label, a2, a3, T_st, eta*); with ``steady_densities`` also datasets
    ``dilute_<T_st|a2|a3>`` (rows: density, mean, SE) and attrs of the same name (value at n = 0, SE)."""
    res = collect(outdir, sec)
    lines = [f"MD: N = {sec['N']}, n = {sec['density']}, {sec['seeds']} seeds, harmonics {sec['harmonics']}; "
             "eta* divided by the Enskog factor of each alpha (" + ", ".join(
                 f"{a:g}: {enskog_viscosity_factor(a, sec['density']):.4f}" for a in sec["alphas"]) + "); MD run time "
             f"{run_time:.0f} s (sum over the run files; nan if one has no record)", "",
             "| alpha | source | a2 | a3 | T_st | eta*_st |", "|---|---|---|---|---|---|"]
    path = Path(outdir) / "transport_md.h5"
    with atomic_h5(path) as h5:
        write_parameters(h5, {"scene": json.dumps(sec)})
        h5.attrs["run_time"] = run_time
        for alpha, r in res.items():
            g = h5.create_group(f"alpha{alpha:g}")
            for key in ("k2", "eta_k", "eta_k_err"):
                g[key] = r[key]
            for key in ("T_st", "a2", "a3", "eta0"):
                g.attrs[key] = np.array(r[key], dtype=float)
            rows = theory_rows(alpha, r["delta"])
            g.attrs["theory"] = json.dumps(rows)
            for label, a2, a3, T, eta in rows:
                lines.append(f"| {alpha} | {label} | {a2:.5f} | {a3:.5f} | {T:.5f} | {eta:.5f} |")
            (a2, ea2), (a3, ea3), (T, eT), (eta, eeta) = (r[k] for k in ("a2", "a3", "T_st", "eta0"))
            lines.append(f"| {alpha} | MD n = {sec['density']:g} | {a2:.5f}({ea2:.5f}) | {a3:.5f}({ea3:.5f}) | "
                         f"{T:.5f}({eT:.5f}) | {eta:.5f}({eeta:.5f}) |")
            if "dilute" in r:
                dil = r["dilute"]
                for key in ("T_st", "a2", "a3"):
                    g[f"dilute_{key}"] = dil[key]["table"]
                    g.attrs[f"dilute_{key}"] = np.array(dil[key]["zero"])
                (a2, ea2), (a3, ea3), (T, eT) = (dil[k]["zero"] for k in ("a2", "a3", "T_st"))
                lines.append(f"| {alpha} | MD n -> 0 (line through n = "
                             f"{', '.join(f'{x:g}' for x in dil['T_st']['table'][:, 0])}) | {a2:.5f}({ea2:.5f}) | "
                             f"{a3:.5f}({ea3:.5f}) | {T:.5f}({eT:.5f}) | |")
    write_text_atomic(Path(outdir) / "transport_md.md", "\n".join(lines) + "\n")
    plot_summary(res, Path(outdir) / "transport_md.png")
    return path


def plot_summary(res, path):
    """Against alpha: eta*_st (left) and the steady a2, a3 (right), first-Sonine and higher-order
    theory curves with the MD points and their standard errors."""
    from ..theory import sonine, steady_state
    from ..theory.sonine_transport import steady_eta

    fig = Figure(figsize=(10, 3.8))
    ax, bx = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    grid = np.linspace(0.45, 0.99, 19)
    alphas = np.array(list(res))
    ax.plot(grid, [steady_state(a).y[2] for a in grid], color="C0", label="first Sonine (seed)")
    ax.plot(grid, [steady_eta(a, 2, 3) for a in grid], color="C2", ls="--", label=r"$a_2$; 3-term Sonine CE")
    ax.plot(grid, [steady_eta(a, 3, 3) for a in grid], color="C1", label=r"$a_2, a_3$; 3-term Sonine CE")
    ax.errorbar(alphas, [res[a]["eta0"][0] for a in alphas], yerr=[res[a]["eta0"][1] for a in alphas],
                fmt="o", color="k", capsize=3, label=r"MD, $k\to 0$ (Enskog-corrected)")
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel(r"$\eta^*_{st}$")
    ax.legend(fontsize=8)
    for K, style in ((2, "-"), (3, "--"), (5, ":")):
        a = np.array([sonine.steady_state(x, K).a for x in grid])
        bx.plot(grid, a[:, 0], color="C0", ls=style, label=rf"$a_2$, K = {K}")
        if K > 2:
            bx.plot(grid, a[:, 1], color="C3", ls=style, label=rf"$a_3$, K = {K}")
    for key, color in (("a2", "C0"), ("a3", "C3")):
        bx.errorbar(alphas, [res[a][key][0] for a in alphas], yerr=[res[a][key][1] for a in alphas], fmt="o",
                    color=color, mec="k", capsize=3)
        if all("dilute" in res[a] for a in alphas):
            bx.errorbar(alphas + 0.008, [res[a]["dilute"][key]["zero"][0] for a in alphas],
                        yerr=[res[a]["dilute"][key]["zero"][1] for a in alphas], fmt="s", mfc="none", color=color,
                        capsize=3)
    bx.set_xlabel(r"$\alpha$")
    bx.set_ylabel("steady a2, a3 (MD: filled, n -> 0: open)")
    bx.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    return path
