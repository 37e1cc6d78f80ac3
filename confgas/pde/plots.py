"""Plots of a PDE run file (mode amplitudes against s), drawn on :class:`matplotlib.figure.Figure`
so that importing this module leaves the matplotlib backend alone."""

from pathlib import Path

import h5py
import numpy as np
from matplotlib.figure import Figure

from .modes import MODE_FIELDS


def plot_modes(h5_path, png_path, ax=None):
    """|amplitude| of rho, w_par, w_perp, theta against s for every tracked wavevector;
    saves ``png_path`` (unless ``ax`` is given) and returns the axes."""
    with h5py.File(h5_path, "r") as h5:
        g = h5["pde"]
        s, amp, ks = g["modes/time"][()], g["modes/value"][()], g["wavevectors"][()]
    own = ax is None
    if own:
        ax = Figure(figsize=(6, 4)).add_subplot()
    for i, k in enumerate(ks):
        for f, name in enumerate(MODE_FIELDS):
            ax.semilogy(s, np.abs(amp[:, i, f]), label=f"{name}, k = ({k[0]:.3g}, {k[1]:.3g})")
    ax.set_xlabel("s")
    ax.set_ylabel("|mode amplitude|")
    ax.legend(fontsize=7)
    if own:
        Path(png_path).parent.mkdir(parents=True, exist_ok=True)
        ax.figure.tight_layout()
        ax.figure.savefig(png_path, dpi=120)
    return ax
