"""Figures and tables of the mode-by-mode comparisons."""

import numpy as np
from matplotlib.figure import Figure

from .modes import FIELDS
from .theory_plots import MODE_LABELS

STYLE = {"linear": dict(color="k", lw=1.2), "pde": dict(color="C3", lw=1.2, ls="--"),
         "linear_enskog": dict(color="C2", lw=1.2, ls="-."), "pde_enskog": dict(color="C1", lw=1.2, ls=":"),
         "pde_dense": dict(color="C4", lw=1.2, ls="--")}


def plot_comparison(s, curves, md_se, path, title=""):
    """Real (top) and imaginary (bottom) parts of each field: MD mean +- standard error (band),
    PDE and linear theory (lines)."""
    fig = Figure(figsize=(15, 6))
    axes = fig.subplots(2, 4, sharex=True)
    for j, f in enumerate(FIELDS):
        for row, part in enumerate((np.real, np.imag)):
            ax = axes[row, j]
            if "md" in curves:
                m, e = part(curves["md"][:, j]), np.abs(part(md_se[:, j]))
                ax.plot(s, m, color="C0", lw=0.8, label="MD mean")
                ax.fill_between(s, m - e, m + e, color="C0", alpha=0.3, lw=0, label="MD ± s.e.")
            for name, style in STYLE.items():
                if name in curves:
                    ax.plot(s, part(curves[name][:, j]), label=name, **style)
            ax.axhline(0, color="0.8", lw=0.5)
            ax.set_title(f"{'Re' if row == 0 else 'Im'} {MODE_LABELS[f]}", fontsize=10)
            if row == 1:
                ax.set_xlabel("$s$")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def table_markdown(rows, k, n_runs):
    """Markdown table of :func:`confgas.analysis.imposed.discrepancy_table` rows."""
    lines = [f"k = {k:.5g}, MD ensemble of {n_runs} members", "",
             "| pair | " + " | ".join(FIELDS) + " |", "|---|" + "---|" * len(FIELDS)]
    for a, b, rms, z2 in rows:
        lines.append(f"| rms({a} - {b}) / amplitude | " + " | ".join(f"{v:.3g}" for v in rms) + " |")
        if z2 is not None:
            lines.append(f"| mean z^2 ({a} vs {b}) | " + " | ".join(f"{v:.3g}" for v in z2) + " |")
    return "\n".join(lines) + "\n"


def plot_spontaneous(s, tau, results, noise, path, title=""):
    """Re and Im of the four fields at k_min along x and y: MD, PDE, linear theory vs tau."""
    fig = Figure(figsize=(16, 11))
    axes = fig.subplots(4, 4, sharex=True)
    for d, direction in enumerate("xy"):
        for part_i, part in enumerate((np.real, np.imag)):
            row = 2 * d + part_i
            for j, f in enumerate(FIELDS):
                ax = axes[row, j]
                ax.plot(tau, part(results[direction]["md"][:, j]), color="C0", lw=0.8, label="MD")
                for name, style in STYLE.items():
                    if name in results[direction]:
                        ax.plot(tau, part(results[direction][name][:, j]), label=name, **style)
                ax.axhspan(-noise[j], noise[j], color="0.9", zorder=0)
                ax.set_title(f"{'Re' if part_i == 0 else 'Im'} {MODE_LABELS[f]}, $k\\parallel {direction}$",
                             fontsize=9)
    for ax in axes[-1]:
        ax.set_xlabel(r"$\tau$ (collisions per particle)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title + "  (grey band: twice the single-mode noise)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def departure_markdown(rows, noise):
    """Table of the first s at which PDE / linear theory leave the MD by more than ``noise``."""
    lines = ["first s at which |X - MD| exceeds twice the single-mode noise "
             f"({', '.join(f'{f}: {v:.3g}' for f, v in zip(FIELDS, noise))}); rms |X - MD| over the run", "",
             "| k along | X | " + " | ".join(f"first s ({f})" for f in FIELDS) + " | "
             + " | ".join(f"rms ({f})" for f in FIELDS) + " |", "|---|---|" + "---|" * (2 * len(FIELDS))]
    for direction, other, first, rms in rows:
        lines.append(f"| {direction} | {other} | " + " | ".join(f"{v:.3g}" for v in first) + " | "
                     + " | ".join(f"{v:.3g}" for v in rms) + " |")
    return "\n".join(lines) + "\n"


def plot_snapshots(positions, box, density, tau_md, tau_pde, path):
    """MD particle positions (top) and the PDE density n/n_H (bottom) at about the same tau."""
    n = len(tau_md)
    fig = Figure(figsize=(4.2 * n, 8.2))
    axes = fig.subplots(2, n, squeeze=False)
    vmax = max(float(np.max(d)) for d in density)
    for i in range(n):
        top, bottom = axes[0, i], axes[1, i]
        top.scatter(positions[i][:, 0], positions[i][:, 1], s=1.5, color="k", lw=0)
        top.set_title(f"MD, tau = {tau_md[i]:g}", fontsize=9)
        im = bottom.imshow(density[i].T, origin="lower", extent=(0, box, 0, box), cmap="viridis", vmin=0, vmax=vmax)
        bottom.set_title(f"PDE n/n_H, tau = {tau_pde[i]:.1f}", fontsize=9)
        for ax in (top, bottom):
            ax.set_aspect("equal")
            ax.set_xlim(0, box)
            ax.set_ylim(0, box)
            ax.set_xticks([])
            ax.set_yticks([])
    fig.colorbar(im, ax=axes[1].tolist(), shrink=0.8)
    fig.savefig(path, dpi=110)
