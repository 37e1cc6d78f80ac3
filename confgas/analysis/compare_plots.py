"""Figures and tables of the mode-by-mode comparisons."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .modes import FIELDS  # noqa: E402
from .theory_plots import MODE_LABELS  # noqa: E402

STYLE = {"linear": dict(color="k", lw=1.2), "pde": dict(color="C3", lw=1.2, ls="--")}


def plot_comparison(s, curves, md_se, path, title=""):
    """Real (top) and imaginary (bottom) parts of each field: MD mean +- standard error (band),
    PDE and linear theory (lines)."""
    fig, axes = plt.subplots(2, 4, figsize=(15, 6), sharex=True)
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
    plt.close(fig)


def table_markdown(rows, k, n_runs):
    """Markdown table of :func:`confgas.analysis.imposed.discrepancy_table` rows."""
    lines = [f"k = {k:.5g}, MD ensemble of {n_runs} members", "",
             "| pair | " + " | ".join(FIELDS) + " |", "|---|" + "---|" * len(FIELDS)]
    for a, b, rms, z2 in rows:
        lines.append(f"| rms({a} - {b}) / amplitude | " + " | ".join(f"{v:.3g}" for v in rms) + " |")
        if z2 is not None:
            lines.append(f"| mean z^2 ({a} vs {b}) | " + " | ".join(f"{v:.3g}" for v in z2) + " |")
    return "\n".join(lines) + "\n"
