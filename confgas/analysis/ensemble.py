"""Ensembles of spontaneous comparisons: distributions over MD seeds, not single curves.

A sweep over ``spontaneous.seed`` (scene ``ensemble_spontaneous``) gives, per seed, the MD's k_min
amplitudes and those of the PDE started from that seed's coarse-grained fields
(:mod:`.spontaneous`), on the MD's tau axis.  :func:`summarise` reduces them, per orientation
(k along x, y), field and tau, to the ensemble mean and spread (standard deviation over seeds) of
``|A|`` for MD and each PDE model (``pde``, ``pde_enskog``, ``pde_dense``: the ``pde_models`` of the points), the
paired z-score of each PDE's difference from the MD (``mean(|A_pde| - |A_md|)`` over its standard error: each seed's
PDE is compared with its own MD), and per seed the peak of ``|w_perp|`` and its time.  A seed whose PDE
stopped early (a cell beyond the table or the Enskog gas) is left out of the ensemble and counted.
Output: ``ensemble.h5`` (layout in :func:`summarise`), ``<name>_ensemble.png`` (bands: mean +- spread) and
``<name>_ensemble.md``.
"""

import logging
import math
from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure

from ..io import atomic_h5, write_text_atomic
from .modes import FIELDS
from .pde_data import PDE_MODELS


def collect(run_files):
    """(tau, {direction: {model: |A| (seeds, n, 4)}}, {PDE model: seeds left out}) of the points'
    ``compare/spontaneous``: the MD and the PDE models every point ran, cut to the shortest run; a seed whose
    PDE of any model stopped early (NaN after its stop) is left out.  If every seed's PDE stopped, all seeds are
    compared up to the earliest stop (a warning says where), and none is counted as left out."""
    runs, stopped = [], {}
    for path in run_files:
        with h5py.File(path, "r") as h5:
            g = h5["compare/spontaneous"]
            present = [m for m in g["k_x"] if m == "md" or m in PDE_MODELS.values()]
            runs.append((g["tau"][()], {d: {m: np.abs(g[f"k_{d}/{m}"][()]) for m in present} for d in "xy"}))
    models = ["md", *(m for m in PDE_MODELS.values() if all(m in r["x"] for _, r in runs))]
    kept = []
    for tau, r in runs:
        bad = [m for m in models if np.isnan(r["x"][m]).any() or np.isnan(r["y"][m]).any()]
        for m in bad:
            stopped[m] = stopped.get(m, 0) + 1
        if not bad:
            kept.append((tau, r))
    if kept:
        n = min(len(tau) for tau, _ in kept)
    else:                # every seed stopped: all of them, up to the first stop
        n = min(_finite_prefix(r, models) for _, r in runs)
        if n < 2:
            raise ValueError(f"no point of the ensemble has complete PDE runs (stopped: {stopped}), and one stopped "
                             "at its first sample")
        logging.getLogger(__name__).warning(
            "ensemble: every seed's PDE stopped (%s); all %d seeds compared up to the earliest stop, tau = %.4g",
            stopped, len(runs), runs[0][0][n - 1])
        kept, stopped = runs, {}
    data = {d: {m: np.stack([r[d][m][:n] for _, r in kept]) for m in models} for d in "xy"}
    return kept[0][0][:n], data, stopped


def _finite_prefix(run, models) -> int:
    """Number of leading samples of ``run`` ({direction: {model: (n, 4)}}) where every model is finite."""
    ok = np.logical_and.reduce([np.isfinite(run[d][m]).all(axis=1) for d in "xy" for m in models])
    return len(ok) if ok.all() else int(np.argmin(ok))


def statistics(amplitudes):
    """Mean and spread over seeds (axis 0) of ``{model: (seeds, n, 4)}``, and for each PDE model the paired
    z-score of PDE - MD (``z_paired`` for ``pde``, ``z_paired_<model>`` for the others)."""
    seeds = amplitudes["md"].shape[0]
    out = {f"{m}_{stat}": fn(a) for m, a in amplitudes.items()
           for stat, fn in (("mean", lambda a: a.mean(axis=0)), ("spread", lambda a: a.std(axis=0, ddof=1)))}
    for m in amplitudes:
        if m == "md":
            continue
        diff = amplitudes[m] - amplitudes["md"]
        se = diff.std(axis=0, ddof=1) / math.sqrt(seeds)
        out["z_paired" if m == "pde" else f"z_paired_{m}"] = np.divide(diff.mean(axis=0), se,
                                                                        out=np.zeros_like(se), where=se > 0)
    return out


def peaks(amplitudes, tau):
    """Per seed the peak |w_perp| and its tau, for each model: {model: (seeds, 2)}."""
    f = FIELDS.index("w_perp")
    return {m: np.stack([a[:, :, f].max(axis=1), tau[np.argmax(a[:, :, f], axis=1)]], axis=1)
            for m, a in amplitudes.items()}


def summarise(run_files, outdir, name) -> list[Path]:
    """Reduce the points' run files; write ``ensemble.h5``: ``tau`` (n,), attrs ``seeds``, ``fields``;
    per orientation ``k_<d>/`` datasets ``<model>_mean``, ``<model>_spread`` (model md, pde, pde_enskog as
    present), ``z_paired`` (of pde), ``z_paired_<model>`` (n, 4) and ``peak_<model>`` (seeds, 2: peak |w_perp|,
    its tau); attrs ``models``, ``stopped_<model>`` (seeds left out).  Returns the figure and table paths."""
    tau, data, stopped = collect(run_files)
    outdir = Path(outdir)
    models = list(data["x"])
    stats = {d: statistics(data[d]) for d in "xy"}
    peak = {d: peaks(data[d], tau) for d in "xy"}
    seeds = data["x"]["md"].shape[0]
    with atomic_h5(outdir / "ensemble.h5") as h5:
        h5["tau"] = tau
        h5.attrs.update(seeds=seeds, fields=",".join(FIELDS), models=",".join(models),
                        **{f"stopped_{m}": k for m, k in stopped.items()})
        for d in "xy":
            g = h5.create_group(f"k_{d}")
            for key, value in stats[d].items():
                g[key] = value
            for m in models:
                g[f"peak_{m}"] = peak[d][m]
    figure = outdir / f"{name}_ensemble.png"
    _plot(tau, stats, models, seeds, figure)
    table = outdir / f"{name}_ensemble.md"
    write_text_atomic(table, _table(tau, stats, peak, models, seeds, stopped))
    return [figure, table]


def _table(tau, stats, peak, models, seeds, stopped):
    pdes = models[1:]
    lines = [f"# Ensemble of {seeds} seeds: |A(k_min)| of MD and the PDE ({', '.join(pdes)})", ""]
    if stopped:
        lines += ["Left out (a PDE stopped early): " + ", ".join(f"{m}: {k} seeds" for m, k in stopped.items()), ""]
    lines += ["| k | PDE | field | max |z_paired| (tau) | mean |A| MD / PDE at that tau | spread MD / PDE there |",
              "|---|---|---|---|---|---|"]
    for d in "xy":
        s = stats[d]
        for m in pdes:
            z = s["z_paired" if m == "pde" else f"z_paired_{m}"]
            for j, f in enumerate(FIELDS):
                i = int(np.argmax(np.abs(z[:, j])))
                lines.append(f"| {d} | {m} | {f} | {z[i, j]:+.1f} ({tau[i]:.1f}) | {s['md_mean'][i, j]:.4f} / "
                             f"{s[f'{m}_mean'][i, j]:.4f} | {s['md_spread'][i, j]:.4f} / "
                             f"{s[f'{m}_spread'][i, j]:.4f} |")
    lines += ["", "| k | " + " | ".join(f"peak |w_perp| {m}" for m in models) + " | "
              + " | ".join(f"its tau {m}" for m in models) + " |", "|---|" + "---|" * (2 * len(models))]
    for d in "xy":
        mean = [np.mean(peak[d][m], axis=0) for m in models]
        err = [np.std(peak[d][m], axis=0, ddof=1) / math.sqrt(seeds) for m in models]
        lines.append(f"| {d} | " + " | ".join(f"{a[0]:.4f}±{e[0]:.4f}" for a, e in zip(mean, err)) + " | "
                     + " | ".join(f"{a[1]:.1f}±{e[1]:.1f}" for a, e in zip(mean, err)) + " |")
    return "\n".join(lines) + "\n"


def _plot(tau, stats, models, seeds, path):
    fig = Figure(figsize=(14, 9))
    axes = fig.subplots(3, 4, sharex=True)
    for row, d in enumerate("xy"):
        s = stats[d]
        for j, f in enumerate(FIELDS):
            ax = axes[row, j]
            for m, color in zip(models, ("k", "C0", "C1", "C4")):
                mean, spread = s[f"{m}_mean"][:, j], s[f"{m}_spread"][:, j]
                ax.fill_between(tau, mean - spread, mean + spread, color=color, alpha=0.2, lw=0)
                ax.plot(tau, mean, color=color, lw=1.2, label=f"{m.upper()} mean ± spread")
            ax.set_title(f"|{f}(k_min)|, k along {d}", fontsize=9)
            for m, ls in zip(models[1:], ("-", ":")):
                z = s["z_paired" if m == "pde" else f"z_paired_{m}"]
                axes[2, j].plot(tau, z[:, j], lw=1, ls=ls, label=f"{m}, k along {d}")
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
