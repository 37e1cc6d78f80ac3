"""Ensembles of spontaneous comparisons: distributions over MD seeds, not single curves.

A sweep over ``spontaneous.seed`` (scene ``ensemble_spontaneous``) gives, per seed, the MD's k_min
amplitudes and those of the PDE started from that seed's coarse-grained fields
(:mod:`.spontaneous`), on the MD's tau axis.  :func:`summarise` reduces them, per orientation
(k along x, y), field and tau, to the ensemble mean and spread (standard deviation over seeds) of
``|A|`` for MD and PDE, the paired z-score of their difference (``mean(|A_pde| - |A_md|)`` over its
standard error: each seed's PDE is compared with its own MD), and per seed the peak of
``|w_perp|`` and its time.  Output: ``ensemble.h5`` (layout in :func:`summarise`),
``<name>_ensemble.png`` (bands: mean +- spread) and ``<name>_ensemble.md``.
"""

import math
from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure

from ..io import atomic_h5, write_text_atomic
from .modes import FIELDS

MODELS = ("md", "pde")


def collect(run_files):
    """(tau, {direction: {model: |A| (seeds, n, 4)}}) of the points' ``compare/spontaneous``, cut
    to the shortest run (a seed whose PDE stopped early is not part of the ensemble then)."""
    runs = []
    for path in run_files:
        with h5py.File(path, "r") as h5:
            g = h5["compare/spontaneous"]
            runs.append((g["tau"][()], {d: {m: np.abs(g[f"k_{d}/{m}"][()]) for m in MODELS} for d in "xy"}))
    n = min(len(tau) for tau, _ in runs)
    tau = runs[0][0][:n]
    data = {d: {m: np.stack([r[d][m][:n] for _, r in runs]) for m in MODELS} for d in "xy"}
    return tau, data


def statistics(amplitudes):
    """Mean and spread over seeds (axis 0) and the paired z-score of PDE - MD of ``{model: (seeds,
    n, 4)}``."""
    seeds = amplitudes["md"].shape[0]
    out = {f"{m}_{stat}": fn(amplitudes[m]) for m in MODELS
           for stat, fn in (("mean", lambda a: a.mean(axis=0)), ("spread", lambda a: a.std(axis=0, ddof=1)))}
    diff = amplitudes["pde"] - amplitudes["md"]
    se = diff.std(axis=0, ddof=1) / math.sqrt(seeds)
    out["z_paired"] = np.divide(diff.mean(axis=0), se, out=np.zeros_like(se), where=se > 0)
    return out


def peaks(amplitudes, tau):
    """Per seed the peak |w_perp| and its tau, for each model: {model: (seeds, 2)}."""
    f = FIELDS.index("w_perp")
    return {m: np.stack([a[:, :, f].max(axis=1), tau[np.argmax(a[:, :, f], axis=1)]], axis=1)
            for m, a in amplitudes.items()}


def summarise(run_files, outdir, name) -> list[Path]:
    """Reduce the points' run files; write ``ensemble.h5``: ``tau`` (n,), attrs ``seeds``, ``fields``;
    per orientation ``k_<d>/`` datasets ``md_mean``, ``md_spread``, ``pde_mean``, ``pde_spread``,
    ``z_paired`` (n, 4) and ``peak_md``, ``peak_pde`` (seeds, 2: peak |w_perp|, its tau).
    Returns the figure and table paths."""
    tau, data = collect(run_files)
    outdir = Path(outdir)
    stats = {d: statistics(data[d]) for d in "xy"}
    peak = {d: peaks(data[d], tau) for d in "xy"}
    seeds = data["x"]["md"].shape[0]
    with atomic_h5(outdir / "ensemble.h5") as h5:
        h5["tau"] = tau
        h5.attrs.update(seeds=seeds, fields=",".join(FIELDS))
        for d in "xy":
            g = h5.create_group(f"k_{d}")
            for key, value in stats[d].items():
                g[key] = value
            for m in MODELS:
                g[f"peak_{m}"] = peak[d][m]
    figure = outdir / f"{name}_ensemble.png"
    _plot(tau, stats, seeds, figure)
    table = outdir / f"{name}_ensemble.md"
    write_text_atomic(table, _table(tau, stats, peak, seeds))
    return [figure, table]


def _table(tau, stats, peak, seeds):
    lines = [f"# Ensemble of {seeds} seeds: |A(k_min)| of MD and PDE", "",
             "| k | field | max |z_paired| (tau) | mean |A| MD / PDE at that tau | spread MD / PDE there |",
             "|---|---|---|---|---|"]
    for d in "xy":
        s = stats[d]
        for j, f in enumerate(FIELDS):
            i = int(np.argmax(np.abs(s["z_paired"][:, j])))
            lines.append(f"| {d} | {f} | {s['z_paired'][i, j]:+.1f} ({tau[i]:.1f}) | {s['md_mean'][i, j]:.4f} / "
                         f"{s['pde_mean'][i, j]:.4f} | {s['md_spread'][i, j]:.4f} / {s['pde_spread'][i, j]:.4f} |")
    lines += ["", "| k | peak |w_perp| MD | PDE | its tau MD | PDE |", "|---|---|---|---|---|"]
    for d in "xy":
        (pm, tm), (pp, tp) = (np.mean(peak[d][m], axis=0) for m in MODELS)
        (epm, etm), (epp, etp) = (np.std(peak[d][m], axis=0, ddof=1) / math.sqrt(seeds) for m in MODELS)
        lines.append(f"| {d} | {pm:.4f}±{epm:.4f} | {pp:.4f}±{epp:.4f} | {tm:.1f}±{etm:.1f} | {tp:.1f}±{etp:.1f} |")
    return "\n".join(lines) + "\n"


def _plot(tau, stats, seeds, path):
    fig = Figure(figsize=(14, 9))
    axes = fig.subplots(3, 4, sharex=True)
    for row, d in enumerate("xy"):
        s = stats[d]
        for j, f in enumerate(FIELDS):
            ax = axes[row, j]
            for m, color in (("md", "k"), ("pde", "C0")):
                mean, spread = s[f"{m}_mean"][:, j], s[f"{m}_spread"][:, j]
                ax.fill_between(tau, mean - spread, mean + spread, color=color, alpha=0.2, lw=0)
                ax.plot(tau, mean, color=color, lw=1.2, label=f"{m.upper()} mean ± spread")
            ax.set_title(f"|{f}(k_min)|, k along {d}", fontsize=9)
            axes[2, j].plot(tau, s["z_paired"][:, j], lw=1, label=f"k along {d}")
    for j in range(4):
        axes[2, j].axhline(2, color="0.6", lw=0.8)
        axes[2, j].axhline(-2, color="0.6", lw=0.8)
        axes[2, j].set_xlabel("tau (collisions per particle)")
        axes[2, j].set_title("paired z of |PDE| - |MD|", fontsize=9)
    axes[0, 0].legend(fontsize=7)
    axes[2, 0].legend(fontsize=7)
    fig.suptitle(f"{seeds} MD seeds; PDE from each seed's coarse-grained fields", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
