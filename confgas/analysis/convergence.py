"""Grid convergence of the spontaneous comparison (seed Sec. 4, Figs. 5–8): the four-seed runs of
:mod:`.spontaneous` on several grids, with the shock-capturing PDE.

For every MD seed and grid ``n^2``: the MD trajectory (:func:`.spontaneous.run_md`, one task per
seed, shared by the grids), its coarse-grained fields at ``tau_start`` on ``n^2``
(:func:`.spontaneous.start_fields`) and the PDE (``weno``, split solver
``confgas-ssp-rk3-rkl2`` of :mod:`confgas.pde.ssp`) from them to ``tau_max``.  Recorded per run
(``<outdir>/seed<k>/n<n>/pde.h5``, written as it goes, ``.part`` kept on failure): the k_min
amplitudes along x and y (rho, w_par, w_perp, theta; (2.18)–(2.20), :mod:`.modes`) and the
extremes ``min T/T_H`` and ``max n/n_H`` per sample; wall and CPU time, steps.

Compared, for each grid against the next finer one: the largest difference of the amplitudes
until the clusters dissolve (:func:`dissolve_time`), in units of the peak |w_perp| of the finer
run (goal: 5 %), the difference of the first-departure times from the MD (the noise criterion of
:mod:`.spontaneous`), and of the extremes.  Beside the extremes, the resolution of the densest
cell: its side over the local length unit ``l/(n/n_H)`` (``l = 1/(n_H sigma)``, proportional to the
mean free path); from about one the cluster core is not resolved by the grid.
:func:`run_convergence` writes ``convergence.h5`` (atomically), ``convergence.md`` and
``convergence.png``.

``model``: the PDE's transport model, ``"dilute"`` or ``"enskog"`` (the Enskog equations at the MD's density,
docs/enskog.md#nonlinear-equations; files ``n<n>/pde_enskog.h5`` and ``convergence_enskog.*``, the MD runs
shared).  An Enskog run's time is the seed's s; its samples are put on the MD's clock ``s_E = chi s``
(:func:`read_case`, attribute ``clock``).
"""

import json
import math
import time
from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure

from .. import reuse
from ..io import Series, atomic_h5, open_run_file, write_text_atomic
from ..params import check_int, check_range
from . import spontaneous
from .md_data import read_md, s_of_tau
from .modes import FIELDS
from .pde_data import read_modes, resample

GOAL = 0.05                             # grid difference goal, fraction of the peak |w_perp|
DISSOLVED = 0.5                         # clusters dissolved: max n/n_H - 1 below this fraction of its peak


def dissolve_time(s, n_max):
    """First ``s`` from which on the excess of ``max n/n_H`` over 1 stays below DISSOLVED of its
    peak (clusters that re-form count; ``s[-1]`` if it never falls below)."""
    s, excess = np.asarray(s), np.asarray(n_max) - 1.0
    above = np.flatnonzero(excess >= DISSOLVED * excess.max())
    return float(s[min(above[-1] + 1, len(s) - 1)])


def grid_difference(coarse, fine, s, s_stop, scale):
    """max over s <= ``s_stop`` of |coarse - fine| per field, divided by ``scale``."""
    keep = np.asarray(s) <= s_stop
    return np.abs(coarse[keep] - fine[keep]).max(axis=0) / scale


class _Extremes:
    """py-pde tracker body: min T/T_H and max n/n_H of every sample into ``group/extremes``."""

    def __init__(self, group):
        self.series = Series(group, "extremes", (2,))
        self.series.value.attrs["fields"] = "min T/T_H,max n/n_H"
        self.count = 0

    def __call__(self, field, t):
        u = field.data
        temperature = 2 * u[3] / u[0] - (u[1] ** 2 + u[2] ** 2) / u[0] ** 2
        self.series.append(self.count, t, [temperature.min(), u[0].max()])
        self.count += 1


MODELS = ("dilute", "enskog")


def run_file(outdir, seed, n, model="dilute"):
    """The PDE run file of one seed, grid and model."""
    return Path(outdir) / f"seed{seed}" / f"n{n}" / ("pde.h5" if model == "dilute" else f"pde_{model}.h5")


def run_case(sec, alpha, delta_star0, n, outdir, cfl=0.9, model="dilute"):
    """One seed on ``n^2`` (``sec``: a complete ``[spontaneous]`` table) with the transport ``model``; returns
    the run's record (dict).  A complete run file of the same settings is reused; a failed run keeps its samples
    in ``pde.h5.part`` with ``status = "failed"`` and the error."""
    from pde import trackers

    from ..errors import UnphysicalStateError
    from ..pde import ConfinedGasPDE, initial, make_grid, ssp
    from ..pde.storage import H5Tracker
    from ..theory import D_FAR, TransportTable

    seed_dir = Path(outdir) / f"seed{sec['seed']}"
    md_path = spontaneous.run_md(sec, alpha, delta_star0, seed_dir)
    path, stamp = run_file(outdir, sec["seed"], n, model), _fingerprint(outdir, sec, alpha, delta_star0, n, cfl, model)
    if (done := completed(outdir, sec, alpha, delta_star0, n, cfl, model=model)) is not None:
        return done
    fields, d_start, box_l, t_end = start_case(md_path, sec, alpha, n)
    k = 2 * math.pi / box_l
    table = TransportTable(alpha, delta_range=(0.0, D_FAR), density=sec["density"] if model == "enskog" else 0.0)
    clock = table.factors.chi           # the MD's s per unit of the PDE's s (1 dilute)
    t_end /= clock
    pde = ConfinedGasPDE(alpha, d_start, scheme="weno", table=table)
    grid = make_grid([box_l, box_l], (n, n))
    state = initial.from_primitives(grid, *fields)
    interval = min(0.25, t_end / 200)
    with open_run_file(path) as h5:
        group = h5.create_group("pde")
        group.attrs.update(fingerprint=stamp, status="running", seed=sec["seed"], n=n, t_end=t_end, k=k,
                           delta_star_start=d_start, scheme="weno", solver=ssp.SPLIT_SOLVER_NAME, model=model,
                           density=table.density, clock=clock)
        writer = H5Tracker(group, pde, grid, [[k, 0.0], [0.0, k]], interrupts=interval)
        extremes = trackers.CallbackTracker(_Extremes(group), interrupts=interval)
        wall, cpu = time.perf_counter(), time.process_time()
        try:
            _, info = pde.solve(state, t_end, tracker=[writer, extremes], solver=ssp.solver_class(split=True),
                                cfl=cfl, ret_info=True)
            group.attrs.update(status="complete", steps=int(info["solver"]["steps"]),
                               rejected=int(info["solver"]["rejected"]))
        except UnphysicalStateError as err:
            group.attrs.update(status="failed", error=str(err))
        group.attrs.update(wall=time.perf_counter() - wall, cpu=time.process_time() - cpu)
        writer.finish()
        failed = group.attrs["status"] == "failed"
    if failed:                       # open_run_file renamed the file: keep the failed run as .part
        path.replace(path.with_name(path.name + ".part"))
        path = path.with_name(path.name + ".part")
    return read_case(path)


def start_case(md_path, sec, alpha, n):
    """The PDE start from the MD run at ``md_path``: ``(fields (rho, w_x, w_y, theta) on n^2,
    Delta*_H there, box side in l, s at tau_max)``."""
    md = read_md(md_path)
    box_l = md.box * sec["density"]
    fields, d_start = spontaneous.start_fields(md_path, {**sec, "pde": {"grid": [n, n]}}, box_l)
    tau = md.tau[md.tau >= sec["tau_start"] - 1e-9]
    return fields, d_start, box_l, float(s_of_tau(alpha, d_start, tau - tau[0])[-1])


def md_reference(md_path, tau_start, alpha, d_start):
    """The MD run at ``md_path`` from ``tau_start`` on the PDE's clock: ``(s, k_min amplitudes
    (len(s), directions x and y, fields))``, s from the start's Delta*_H ``d_start``."""
    md = read_md(md_path)
    after = md.tau >= tau_start - 1e-9
    s = s_of_tau(alpha, d_start, md.tau[after] - md.tau[after][0])
    return s, np.stack([md.modes(d)[after] for d in "xy"], axis=1)


def _fingerprint(outdir, sec, alpha, delta_star0, n, cfl, model="dilute"):
    """:func:`confgas.reuse.fingerprint` of a run: its settings, the PDE's code and the MD run it starts from."""
    md = Path(outdir) / f"seed{sec['seed']}" / "md" / "md.h5"
    settings = dict(sec=sec, alpha=alpha, delta_star0=delta_star0, n=n, cfl=cfl)
    return reuse.fingerprint(settings if model == "dilute" else {**settings, "model": model},
                             code=[reuse.PACKAGE / "pde" / "model.py", reuse.PACKAGE / "pde" / "ssp.py"],
                             inputs=[md] if md.exists() else ())


def completed(outdir, sec, alpha, delta_star0, n, cfl=0.9, partial=False, model="dilute"):
    """The record of the complete run file of these settings, code and MD start in ``outdir``, or None;
    ``partial``: else that of a failed or unfinished run (``pde.h5.part``, compared as far as it got)."""
    path = run_file(outdir, sec["seed"], n, model)
    want = _fingerprint(outdir, sec, alpha, delta_star0, n, cfl, model)
    for candidate in (path, path.with_name(path.name + ".part")) if partial else (path,):
        if candidate.exists():
            with h5py.File(candidate, "r") as h5:
                stored = h5["pde"].attrs.get("fingerprint")
                finished = partial or h5["pde"].attrs["status"] == "complete"
            if reuse.decide(f"PDE run {candidate}", stored if finished else None, want):
                return read_case(candidate)
    return None


def read_case(path):
    """The record of one run file of :func:`run_case`, its times on the MD's clock (``clock`` times the PDE's)."""
    with h5py.File(path, "r") as h5:
        g = h5["pde"]
        record = {key: (v.decode() if isinstance(v, bytes) else v) for key, v in g.attrs.items()
                  if key != "fingerprint"}
        clock = float(record.get("clock", 1.0))
        record["extremes_time"] = g["extremes/time"][()] * clock
        record["extremes"] = g["extremes/value"][()]
    s_pde, record["modes"] = read_modes(path)
    record["s_pde"] = s_pde * clock
    record["path"] = str(path)
    return record


def compare(records, md_modes, s, n_particles):
    """Grid comparison of one seed: ``records`` {n: run record}, ``md_modes`` (len(s), 2, 4)
    (directions x, y).  Returns per grid the amplitudes on ``s``, departures and extremes, and per
    pair of successive grids the differences (fractions of the finer run's peak |w_perp|)."""
    noise = spontaneous.noise_level(n_particles)
    runs, pairs = {}, []
    for n, rec in sorted(records.items()):
        s_end = rec["s_pde"][-1]
        reach = s <= s_end + 1e-9
        modes = resample(s[reach], rec["s_pde"], rec["modes"])              # (len, 2, 4)
        first = np.stack([spontaneous.first_departures(modes[:, j], md_modes[reach, j], noise) for j in range(2)])
        runs[n] = dict(modes=modes, reach=reach, departure=np.where(first >= 0, s[np.maximum(first, 0)], np.inf),
                       peak_w_perp=float(np.abs(modes[:, :, FIELDS.index("w_perp")]).max()),
                       t_min=float(rec["extremes"][:, 0].min()), n_max=float(rec["extremes"][:, 1].max()),
                       cell_per_l=2 * math.pi / float(rec["k"]) / n * float(rec["extremes"][:, 1].max()),
                       dissolve=dissolve_time(rec["extremes_time"], rec["extremes"][:, 1]),
                       extremes_time=rec["extremes_time"], extremes=rec["extremes"],
                       status=rec["status"], wall=float(rec.get("wall", math.nan)), cpu=float(rec.get("cpu", math.nan)),
                       steps=int(rec.get("steps", -1)), s_end=float(s_end))
    grids = sorted(runs)
    for coarse, fine in zip(grids[:-1], grids[1:]):
        a, b = runs[coarse], runs[fine]
        m = min(a["modes"].shape[0], b["modes"].shape[0])
        s_stop = min(b["dissolve"], s[m - 1])
        diff = np.stack([grid_difference(a["modes"][:m, j], b["modes"][:m, j], s[:m], s_stop, b["peak_w_perp"])
                         for j in range(2)])                                # (2 directions, 4 fields)
        with np.errstate(invalid="ignore"):           # inf - inf: neither run departs
            departure = np.where(np.isinf(a["departure"]) & np.isinf(b["departure"]), 0.0,
                                 np.abs(a["departure"] - b["departure"]))
        common = min(a["s_end"], b["s_end"]) + 1e-9        # extremes over the time both runs reached
        t_min, n_max = ([r["extremes"][r["extremes_time"] <= common, col] for r in (a, b)] for col in (0, 1))
        pairs.append(dict(coarse=coarse, fine=fine, s_stop=s_stop, diff=diff, departure=departure,
                          t_min=t_min[0].min() / t_min[1].min() - 1, n_max=n_max[0].max() / n_max[1].max() - 1))
    return runs, pairs


def run_convergence(outdir, seeds=(1, 2, 3, 4), grids=(64, 128, 256), *, alpha=0.7,
                    delta_star0=spontaneous.SEED_DELTA_STAR, spontaneous_table=None, cfl=0.9, run=True, partial=False,
                    model="dilute"):
    """Run (or reuse) every seed x grid, compare the grids; write ``convergence.h5``,
    ``convergence.md`` and ``convergence.png`` in ``outdir`` (``convergence_enskog.*`` for ``model =
    "enskog"``); return {seed: (runs, pairs)}.

    ``spontaneous_table``: overrides of the ``[spontaneous]`` defaults (N, density, tau_max, ...).
    ``run=False``: only the complete runs already in ``outdir`` (a seed with none is left out),
    with ``partial`` also failed or unfinished ones, as far as they got.
    """
    grids = sorted(check_int("grids", n, 8) for n in grids)
    if len(grids) < 2:
        raise ValueError(f"grids = {grids} must hold at least two grids to compare")
    check_range("cfl", cfl, 0.0, 1.0, lo_open=True)
    if model not in MODELS:
        raise ValueError(f"model = {model!r} must be one of {MODELS}")
    outdir = Path(outdir)
    stem = "convergence" if model == "dilute" else f"convergence_{model}"
    sec0 = {**spontaneous.DEFAULTS, **(spontaneous_table or {})}
    sec0.pop("pde")
    spontaneous.check(sec0)
    results = {}
    for seed in seeds:
        sec = {**sec0, "seed": int(seed), "snapshots": []}
        if run:
            records = {n: run_case(sec, alpha, delta_star0, n, outdir, cfl, model) for n in grids}
        else:
            records = {n: r for n in grids
                       if (r := completed(outdir, sec, alpha, delta_star0, n, cfl, partial, model)) is not None}
            if not records:
                continue
        d_start = float(next(iter(records.values()))["delta_star_start"])
        s, md_modes = md_reference(Path(outdir) / f"seed{seed}" / "md" / "md.h5", sec["tau_start"], alpha, d_start)
        results[seed] = (s, md_modes, *compare(records, md_modes, s, sec["N"]))
    if not results:
        raise ValueError(f"no complete runs of seeds {list(seeds)} on grids {grids} in {outdir} (run=False)")
    with atomic_h5(outdir / f"{stem}.h5") as h5:
        h5.attrs.update(alpha=alpha, delta_star0=delta_star0, grids=grids, goal=GOAL, fields=",".join(FIELDS),
                        directions="x,y", spontaneous=json.dumps(sec0), model=model)
        for seed, (s, md_modes, runs, pairs) in results.items():
            g = h5.create_group(f"seed{seed}")
            g["s"], g["md"] = s, md_modes
            for n, run in runs.items():
                r = g.create_group(f"n{n}")
                arrays = ("modes", "departure", "extremes_time", "extremes")
                for key in arrays:
                    r[key] = run[key]
                r.attrs.update({k: v for k, v in run.items() if k not in (*arrays, "reach")})
            for pair in pairs:
                p = g.create_group(f"n{pair['coarse']}_n{pair['fine']}")
                p["diff"], p["departure"] = pair["diff"], pair["departure"]
                p.attrs.update(s_stop=pair["s_stop"], t_min=pair["t_min"], n_max=pair["n_max"])
    write_text_atomic(outdir / f"{stem}.md", markdown(results))
    plot(results, outdir / f"{stem}.png")
    return {seed: (runs, pairs) for seed, (_, _, runs, pairs) in results.items()}


def markdown(results):
    """The two tables of the study: per run, per pair of grids."""
    w = FIELDS.index("w_perp")
    lines = ["## Runs", "", "| seed | grid | status | s_end | peak \\|w_perp\\| | first departure w_perp (x, y) | "
             "min T/T_H | max n/n_H | cell / local l there | clusters dissolved at s | steps | wall s | CPU s |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for seed, (_, _, runs, _) in results.items():
        for n, r in runs.items():
            lines.append(f"| {seed} | {n}^2 | {r['status']} | {r['s_end']:.1f} | {r['peak_w_perp']:.3f} | "
                         f"{r['departure'][0, w]:.3g}, {r['departure'][1, w]:.3g} | {r['t_min']:.3f} | "
                         f"{r['n_max']:.3f} | {r['cell_per_l']:.2f} | {r['dissolve']:.1f} | {r['steps']} | "
                         f"{r['wall']:.0f} | {r['cpu']:.0f} |")
    lines += ["", f"## Grid differences (max over s up to the clusters' dissolution of the finer run, in % of its "
              f"peak |w_perp|; goal {100 * GOAL:.0f} %)", "",
              "| seed | grids | s_stop | w_perp (x) | w_perp (y) | w_par (x, y) | rho (x, y) | theta (x, y) | "
              "Δ departure w_perp (x, y) | Δ min T/T_H | Δ max n/n_H |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for seed, (_, _, _, pairs) in results.items():
        for p in pairs:
            d = 100 * p["diff"]
            both = {f: f"{d[0, FIELDS.index(f)]:.2g}, {d[1, FIELDS.index(f)]:.2g}" for f in FIELDS}
            lines.append(f"| {seed} | {p['coarse']}^2 - {p['fine']}^2 | {p['s_stop']:.1f} | {d[0, w]:.2g} | "
                         f"{d[1, w]:.2g} | {both['w_par']} | {both['rho']} | {both['theta']} | "
                         f"{p['departure'][0, w]:.2g}, {p['departure'][1, w]:.2g} | {100 * p['t_min']:+.1f} % | "
                         f"{100 * p['n_max']:+.1f} % |")
    return "\n".join(lines) + "\n"


def plot(results, path):
    """Per seed (columns): |w_perp| at k_min along x and y per grid with the MD (top), the
    difference to the finest grid in units of its peak |w_perp| (middle), max n/n_H and
    min T/T_H (bottom)."""
    w = FIELDS.index("w_perp")
    seeds = list(results)
    fig = Figure(figsize=(4.2 * len(seeds), 10))
    axes = np.asarray(fig.subplots(3, len(seeds), squeeze=False))
    for col, seed in enumerate(seeds):
        s, md_modes, runs, _ = results[seed]
        finest = runs[max(runs)]
        ax = axes[0, col]
        for j, (direction, ls) in enumerate((("x", "-"), ("y", "--"))):
            ax.plot(s, np.abs(md_modes[:, j, w]), color="0.6", lw=0.7, ls=ls, label=f"MD, k along {direction}")
            for i, (n, r) in enumerate(runs.items()):
                ax.plot(s[r["reach"]], np.abs(r["modes"][:, j, w]), color=f"C{i}", lw=1, ls=ls,
                        label=f"{n}$^2$" if j == 0 else None)
        ax.set_title(f"seed {seed}: $|w_\\perp(k_{{min}})|$ (k along x: —, y: --)", fontsize=9)
        ax = axes[1, col]
        for i, (n, r) in enumerate(runs.items()):
            if n == max(runs):
                continue
            m = min(len(r["modes"]), len(finest["modes"]))
            for j, ls in enumerate(("-", "--")):
                ax.plot(s[:m], np.abs(r["modes"][:m, j, w] - finest["modes"][:m, j, w]) / finest["peak_w_perp"],
                        color=f"C{i}", ls=ls, lw=1, label=f"{n}$^2$ − {max(runs)}$^2$" if j == 0 else None)
        ax.axhline(GOAL, color="k", lw=0.6, ls=":")
        ax.axvline(finest["dissolve"], color="0.5", lw=0.6)
        ax.set_title("$|\\Delta w_\\perp|$ / peak $|w_\\perp|$ of the finest grid", fontsize=9)
        ax = axes[2, col]
        for i, (n, r) in enumerate(runs.items()):
            ax.plot(r["extremes_time"], r["extremes"][:, 1], color=f"C{i}", lw=1, label=f"max n/n_H, {n}$^2$")
            ax.plot(r["extremes_time"], r["extremes"][:, 0], color=f"C{i}", lw=1, ls="--")
        ax.set_title("max $n/n_H$ (—), min $T/T_H$ (--)", fontsize=9)
        ax.set_xlabel("$s$")
        for row in range(3):
            if axes[row, col].get_legend_handles_labels()[0]:    # a seed with one grid has no differences
                axes[row, col].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
