"""Finite density in the MD: steady state, equation of state, contact value and shear viscosity at
several densities against the dilute and the Enskog theory (docs/enskog.md#checks).

Per (alpha, density, seed) two tasks run through the executor:

1. :func:`state_run`: random disks at T = 1 with ``Delta = Delta*_st sqrt(2)`` (so the first-Sonine
   ``T_st = 1``; alpha = 1: ``Delta = 0``, equilibrium at T = 1), ``tau_equil`` collisions per particle
   to the steady state, then ``tau_measure`` more with the event log.  From the log: the collision
   frequency per disk ``nu = 2 collisions/(N time)`` and the collisional virial ``p_c = sum sigma K/(2 A
   time)`` with the impulse ``K = (1 + alpha)|g_n|/2 + Delta`` (docs/enskog.md#equation-of-state); with
   T and a2 averaged over ``samples`` instants, ``p* = 1 + p_c/(n T)`` and the measured contact value
   ``chi = nu/(n sigma v0 sqrt(2 pi)(1 - a2/16))`` (the Enskog collision rate, docs/enskog.md#homogeneous-state);
   and the static pair correlation at contact ``g(sigma)`` from the positions (:func:`contact_correlation`):
   Enskog takes the two to be equal, so their ratio measures the velocity correlations of colliding pairs.
2. :func:`viscosity_run` (alpha = 1: decay in equilibrium): the transverse-mode decay of :mod:`.transport_md`
   at that density;
   eta*(k) per harmonic, extrapolated to k -> 0 across seeds, in the seed's units (no Enskog factor
   divided out: the theory carries it).

Scene table ``[enskog_md]`` (defaults in :data:`DEFAULTS`).  Output below the scene folder:
``enskog_md/<task>/`` (one folder and atomic file per task, so an interrupted scene resumes),
``enskog_md.h5`` (layout in :func:`write_summary`), ``enskog_md.md`` and ``enskog_md.png``.
"""

import json
import math
from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure
from tqdm import tqdm

from ..io import atomic_h5, write_parameters, write_text_atomic
from ..params import check_alpha, check_int, check_positive, check_range, with_defaults
from ..theory import TransportTable, enskog, steady_state
from ..theory import closed_forms as cf
from . import transport_md as tm
from .executor import Task, run_tasks

DEFAULTS = dict(alphas=[0.5, 0.7, 0.9, 1.0], densities=[0.05, 0.1, 0.2, 0.3], N=4000, seeds=6, tau_equil=40.0,
                tau_measure=100.0, samples=50, eta_N=4000, eta_seeds=6, harmonics=[1, 2, 3], amplitude=0.2,
                efolds=2.0, eta_samples=60, executor="local", workers=None)
DENSITY_MAX = 0.4   # n sigma^2 (phi = 0.31): the Enskog closure's validated range (docs/enskog.md#contact-value)


def check(sec) -> dict:
    """Validated ``[enskog_md]`` with defaults filled in (ValueError naming the key)."""
    sec = with_defaults("enskog_md", sec, DEFAULTS)
    for a in sec["alphas"]:
        check_alpha(a)
    for n in sec["densities"]:
        check_range("enskog_md.densities", n, 0.0, DENSITY_MAX, lo_open=True)
    for key, lo in (("N", 16), ("seeds", 2), ("samples", 4), ("eta_N", 16), ("eta_seeds", 2), ("eta_samples", 4)):
        check_int(f"enskog_md.{key}", sec[key], lo)
    for h in sec["harmonics"]:
        check_int("enskog_md.harmonics", h, 1)
    for key in ("tau_equil", "tau_measure", "efolds"):
        check_positive(f"enskog_md.{key}", sec[key])
    check_range("enskog_md.amplitude", sec["amplitude"], 0.0, 0.5, lo_open=True)
    return sec


SHELLS = (0.025, 0.05, 0.075, 0.1)   # widths of the contact shells [sigma, sigma + w) of contact_correlation


def contact_correlation(pos, box, density) -> np.ndarray:
    """g averaged over the shells [1, 1 + w) for the widths :data:`SHELLS` (sigma = 1): pairs counted by a
    periodic k-d tree, over the ideal-gas count ``(N/2) n pi ((1 + w)^2 - 1)``."""
    from scipy.spatial import cKDTree

    tree = cKDTree(np.mod(pos, box), boxsize=box)
    counts = tree.count_neighbors(tree, np.array([1 - 1e-6] + [1 + w for w in SHELLS]), cumulative=True)
    n_pairs = (counts[1:] - counts[0]) / 2   # pairs with 1 <= r < 1 + w (disks that just collided touch), once each
    return n_pairs / (len(pos) / 2 * density * np.pi * np.array([(1 + w) ** 2 - 1 for w in SHELLS]))


def contact_value(g_shells) -> float:
    """g(sigma+) from the shell averages of :func:`contact_correlation`: near contact g(r) = g0 + g1 (r - 1), a
    shell's average is g at the shell's area-weighted mean r, and the least-squares line through the shell
    averages against that mean r - 1 is extrapolated to r = 1."""
    w = np.asarray(SHELLS)
    mean_r = (2 / 3) * ((1 + w) ** 3 - 1) / ((1 + w) ** 2 - 1) - 1   # area-weighted mean of r - 1 in a shell
    return float(np.polyval(np.polyfit(mean_r, np.asarray(g_shells), 1), 0.0))


def state_run(outdir, *, alpha, density, N, seed, tau_equil, tau_measure, samples):
    """Task 1 of the module docstring: ``outdir/state.h5`` with datasets T, a2, g_shells (the samples), attrs
    alpha, density, N, seed, delta, time (of the measured stretch), collisions, virial (sum of sigma K)."""
    from ..md import EDMD  # the MD kernels are compiled only when a scene needs them
    from ..md.observables import sample

    delta = 0.0 if alpha == 1.0 else steady_state(alpha).delta_star * math.sqrt(2.0)
    sim = EDMD.random(N, density, T0=1.0, seed=seed, alpha=alpha, delta=delta)
    per_tau = N / 2
    sim.run(int(round(tau_equil * per_tau)))
    step = max(1, int(round(tau_measure * per_tau / samples)))
    t0, virial, T, a2, g = sim.time, 0.0, [], [], []
    for _ in range(samples):
        log = sim.run(step, record_events=True)
        virial += float(np.sum((1 + alpha) / 2 * np.abs(log.g_n) + delta))
        pos = sim.positions
        obs = sample(pos, sim.velocities, sim.box)
        T.append(obs["temperature"])
        a2.append(obs["a2"])
        g.append(contact_correlation(pos, sim.box, density))
    path = Path(outdir) / "state.h5"
    with atomic_h5(path) as h5:
        h5.attrs.update(alpha=alpha, density=density, N=N, seed=seed, delta=delta, time=sim.time - t0,
                        collisions=step * samples, virial=virial)
        h5["T"], h5["a2"], h5["g_shells"] = np.array(T), np.array(a2), np.array(g)
    return path


def viscosity_run(outdir, *, alpha, density, seed, sec):
    """Task 2 of the module docstring: :func:`.transport_md.steady_run` at ``density``, written by
    :func:`.transport_md.write_run` to ``outdir/viscosity.h5``."""
    run_sec = dict(N=sec["eta_N"], density=density, harmonics=sec["harmonics"], amplitude=sec["amplitude"],
                   tau_equil=sec["tau_equil"], efolds=sec["efolds"], samples=sec["eta_samples"])
    res = tm.steady_run(alpha, run_sec, seed)
    path = Path(outdir) / "viscosity.h5"
    tm.write_run(path, alpha, seed, run_sec, res, float("nan"))
    return path


def _tasks(sec, outdir):
    run_keys = ("eta_N", "harmonics", "amplitude", "tau_equil", "efolds", "eta_samples")
    tasks = []
    for alpha in sec["alphas"]:
        for n in sec["densities"]:
            tasks += [Task(f"state_a{alpha:g}_n{n:g}_s{i}", state_run, outdir / f"state_a{alpha:g}_n{n:g}_s{i}",
                           dict(alpha=alpha, density=n, N=sec["N"], seed=i, tau_equil=sec["tau_equil"],
                                tau_measure=sec["tau_measure"], samples=sec["samples"]), expect="state.h5")
                      for i in range(sec["seeds"])]
            tasks += [Task(f"eta_a{alpha:g}_n{n:g}_s{i}", viscosity_run, outdir / f"eta_a{alpha:g}_n{n:g}_s{i}",
                               dict(alpha=alpha, density=n, seed=i, sec={k: sec[k] for k in run_keys}),
                               expect="viscosity.h5")
                          for i in range(sec["eta_seeds"])]
    return tasks


def run_scene(scene, outdir) -> Path:
    """Run (or resume) every missing task, then write the summary; return its path."""
    sec = check(scene.get("enskog_md", {}))
    folder = Path(outdir) / "enskog_md"
    tasks = _tasks(sec, folder)
    with tqdm(total=1, desc=f"enskog_md ({len(tasks)} MD tasks)", unit="scene") as bar:
        outcomes = run_tasks(tasks, executor=sec["executor"], workers=sec["workers"], report=folder / "tasks.json")
        bar.update()
    failed = [o for o in outcomes if o.status not in ("ok", "skipped")]
    if failed:
        raise RuntimeError(f"enskog_md: {len(failed)} task(s) failed, first {failed[0].key}: {failed[0].error}")
    paths = {o.key: Path(o.path) for o in outcomes}
    return write_summary(Path(outdir), sec, collect(sec, paths), sum(o.seconds for o in outcomes))


# --- reduction ------------------------------------------------------------------------------------

def _mean_se(x):
    x = np.asarray(x, dtype=float)
    return float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x)))


def state_values(path) -> dict:
    """T, a2, p*, chi (from the collision rate), g_contact (from the positions) and Delta* of one state run
    (module docstring)."""
    with h5py.File(path, "r") as h5:
        a = dict(h5.attrs)
        T, a2 = float(h5["T"][()].mean()), float(h5["a2"][()].mean())
        g_contact = contact_value(h5["g_shells"][()].mean(axis=0))
    n, N = a["density"], a["N"]
    area = N / n
    nu = 2 * a["collisions"] / (N * a["time"])
    v0 = math.sqrt(2 * T)
    return dict(T=T, a2=a2, pressure=1 + a["virial"] / (2 * area * a["time"]) / (n * T),
                chi=nu / (n * v0 * cf.collision_rate(a2)), g_contact=g_contact, delta_star=a["delta"] / v0)


def collect(sec, paths) -> dict:
    """Per (alpha, density): MD means and standard errors over seeds, and the theory (dilute, Enskog)."""
    out = {}
    for alpha in sec["alphas"]:
        st = steady_state(alpha)
        dilute = TransportTable(alpha)
        dense3 = {n: TransportTable(alpha, density=n, sonine=3) for n in sec["densities"]}
        for n in sec["densities"]:
            f = enskog.density_factors(n)
            runs = [state_values(paths[f"state_a{alpha:g}_n{n:g}_s{i}"]) for i in range(sec["seeds"])]
            row = {k: _mean_se([r[k] for r in runs]) for k in ("T", "a2", "pressure", "chi", "g_contact", "delta_star")}
            d_md, a2_md = row["delta_star"][0], row["a2"][0]
            row["theory"] = dict(chi=f.chi, pressure_dilute=1.0,
                                 pressure=1 + f.c1 * enskog.pressure(alpha, d_md, a2_md),   # at the MD's own state
                                 T=1.0 if alpha < 1 else float("nan"), a2=st.a2 if alpha < 1 else 0.0)
            ks, rates = None, []
            for i in range(sec["eta_seeds"]):
                with h5py.File(paths[f"eta_a{alpha:g}_n{n:g}_s{i}"], "r") as h5:
                    recs = [dict(k_star=float(h5[f"h{h}"].attrs["k_star"]), s=h5[f"h{h}"]["s"][()],
                                 member=h5[f"h{h}"]["member"][()]) for h in sec["harmonics"]]
                ks = np.array([r["k_star"] for r in recs])
                rates.append([tm.member_rate(alpha, sec["efolds"], r) for r in recs])
            rates = np.array(rates)
            mean, se = rates.mean(axis=0), rates.std(axis=0, ddof=1) / math.sqrt(len(rates))
            eta0 = tm.extrapolate(ks**2, mean, se)[:2] if len(ks) > 1 else (mean[0], se[0])
            d = max(st.delta_star, 1e-13)   # elastic: Delta* -> 0
            row.update(k2=ks**2, eta_k=mean, eta_k_err=se, eta=eta0)
            row["theory"].update(eta_dilute=dilute(d).eta, eta=TransportTable(alpha, density=n)(d).eta,
                                 eta_sonine3=dense3[n](d).eta)
            out[(alpha, n)] = row
    return out


def write_summary(outdir, sec, res, seconds) -> Path:
    """``enskog_md.h5``: attr scene (JSON), run_time (task seconds); a group ``alpha<a>_n<n>`` per point with
    attrs T, a2, pressure, chi, g_contact, delta_star, eta ([mean, SE] over seeds) and theory (JSON: chi,
    pressure at the MD's Delta* and a2, pressure_dilute, T, a2, eta_dilute, eta, eta_sonine3); datasets k2,
    eta_k, eta_k_err."""
    path = outdir / "enskog_md.h5"
    lines = [f"MD: N = {sec['N']} ({sec['eta_N']} for eta*), {sec['seeds']} seeds ({sec['eta_seeds']} for eta*); "
             f"task time {seconds:.0f} s. Theory: Enskog with Henderson's chi; p* at the MD's own Delta* and a2; "
             "eta* at Delta*_st (first Sonine; 'S3': dilute part with 3 Sonine terms).", "",
             "| alpha | n | T_st MD | a2 MD (theory) | p* MD | p* Enskog | chi MD (collisions) "
             "| g(sigma) MD (positions) | chi Henderson | eta* MD (k->0) | eta* dilute | eta* Enskog "
             "| eta* Enskog S3 |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    with atomic_h5(path) as h5:
        write_parameters(h5, {"scene": json.dumps(sec)})
        h5.attrs["run_time"] = seconds
        for (alpha, n), r in res.items():
            g = h5.create_group(f"alpha{alpha:g}_n{n:g}")
            for key in ("T", "a2", "pressure", "chi", "g_contact", "delta_star", "eta"):
                if key in r:
                    g.attrs[key] = np.array(r[key], dtype=float)
            g.attrs["theory"] = json.dumps({k: float(v) for k, v in r["theory"].items()})
            for key in ("k2", "eta_k", "eta_k_err"):
                if key in r:
                    g[key] = r[key]
            th = r["theory"]
            eta = (f"{r['eta'][0]:.4f}({r['eta'][1]:.4f}) | {th['eta_dilute']:.4f} | {th['eta']:.4f} | "
                   f"{th['eta_sonine3']:.4f}")
            lines.append(f"| {alpha:g} | {n:g} | {r['T'][0]:.4f}({r['T'][1]:.4f}) | {r['a2'][0]:.4f}({r['a2'][1]:.4f}) "
                         f"({th['a2']:.4f}) | {r['pressure'][0]:.4f}({r['pressure'][1]:.4f}) | {th['pressure']:.4f} | "
                         f"{r['chi'][0]:.4f}({r['chi'][1]:.4f}) | {r['g_contact'][0]:.4f}({r['g_contact'][1]:.4f}) | "
                         f"{th['chi']:.4f} | {eta} |")
    write_text_atomic(outdir / "enskog_md.md", "\n".join(lines) + "\n")
    plot_summary(sec, res, outdir / "enskog_md.png")
    return path


def plot_summary(sec, res, path):
    """Against density: p* - 1, the contact value, T_st and eta* (MD points with standard errors;
    Enskog lines, dilute dashed)."""
    fig = Figure(figsize=(11, 7.5))
    axes = [fig.add_subplot(2, 2, i + 1) for i in range(4)]
    grid = np.linspace(0.0, max(sec["densities"]) * 1.05, 60)[1:]
    for c, alpha in enumerate(sec["alphas"]):
        color = f"C{c}"
        ns = np.array(sec["densities"])
        pts = [res[(alpha, n)] for n in ns]
        err = dict(fmt="o", color=color, capsize=3)
        d_st = 0.0 if alpha == 1 else steady_state(alpha).delta_star
        a2_st = 0.0 if alpha == 1 else steady_state(alpha).a2
        fs = [enskog.density_factors(n) for n in grid]
        axes[0].plot(grid, [f.c1 * enskog.pressure(alpha, d_st, a2_st) for f in fs], color=color)
        axes[0].errorbar(ns, [p["pressure"][0] - 1 for p in pts], yerr=[p["pressure"][1] for p in pts],
                         label=rf"$\alpha$ = {alpha:g}", **err)
        axes[1].errorbar(ns, [p["chi"][0] for p in pts], yerr=[p["chi"][1] for p in pts], **err)
        axes[1].errorbar(ns + 0.004, [p["g_contact"][0] for p in pts], yerr=[p["g_contact"][1] for p in pts],
                         fmt="s", mfc="none", color=color, capsize=3)
        axes[2].errorbar(ns, [p["T"][0] for p in pts], yerr=[p["T"][1] for p in pts], **err)
        if alpha < 1:
            axes[2].axhline(1.0, color=color, lw=0.8)
        axes[3].errorbar(ns, [p["eta"][0] for p in pts], yerr=[p["eta"][1] for p in pts], **err)
        axes[3].plot(ns, [p["theory"]["eta"] for p in pts], color=color)
        axes[3].plot(ns, [p["theory"]["eta_sonine3"] for p in pts], color=color, ls=":")
        axes[3].axhline(pts[0]["theory"]["eta_dilute"], color=color, ls="--", lw=0.8)
    axes[1].plot(grid, [enskog.density_factors(n).chi for n in grid], color="k", label="Henderson")
    titles = [r"$p^* - 1$ (lines: Enskog)", r"contact value: collision rate (filled), $g(\sigma)$ (open)",
              r"steady $T$ (line: first Sonine, density-independent)",
              r"$\eta^*_{st}$, $k\to 0$ (Enskog: solid; 3 Sonine: dotted; dilute: dashed)"]
    for ax, title in zip(axes, titles):
        ax.set_xlabel(r"$n\sigma^2$")
        ax.set_title(title, fontsize=9)
    axes[0].legend(fontsize=8)
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    return path
