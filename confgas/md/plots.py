"""Figures of an MD run file: the seed's Figs. 5-8 and the temperature history."""

import h5py
import numpy as np
from matplotlib.collections import EllipseCollection
from matplotlib.figure import Figure

from ..theory import steady_state


def _modes(fig, h5, names, labels, ylabel):
    """Plot the (cos, sin) components of the given modes against tau."""
    ax = fig.subplots()
    tau = h5["observables/collisions_per_particle/value"][()]
    for name, label in zip(names, labels):
        value = h5[f"observables/modes/{name}/value"][()]
        for comp, style in ((0, "-"), (1, "--")):
            ax.plot(tau, value[:, comp], style, lw=0.8, label=f"{label}$^{{({comp + 1})}}$")
    ax.axhline(0, color="k", lw=0.5)
    ax.set(xlabel=r"$\tau$ (collisions per particle)", ylabel=ylabel)
    ax.legend(fontsize=8, ncol=2)


def fig5(fig, h5, md):
    """u_x: transverse (4.1)-(4.2), k along y, and longitudinal (4.3)-(4.4), k along x."""
    _modes(fig, h5, ["ux_ky", "ux_kx"], [r"$\tilde u_{x,\perp}$", r"$\tilde u_{x,\parallel}$"],
           r"$\tilde u_{x, k_{min}}$")


def fig6(fig, h5, md):
    """Density (4.5)-(4.6) with k along x, and the same with k along y."""
    _modes(fig, h5, ["n_kx", "n_ky"], [r"$\tilde n^{(x)}$", r"$\tilde n^{(y)}$"], r"$\tilde n_{k_{min}}$")


def fig8(fig, h5, md):
    """u_y: transverse (k along x) and longitudinal (k along y)."""
    _modes(fig, h5, ["uy_kx", "uy_ky"], [r"$\tilde u_{y,\perp}$", r"$\tilde u_{y,\parallel}$"],
           r"$\tilde u_{y, k_{min}}$")


def fig7(fig, h5, md):
    """Positions at every stored snapshot, disks drawn to scale."""
    snaps = h5["particles/all/position"]
    box = h5["particles/all/box/edges"][0]
    for ax, pos, step in zip(np.atleast_1d(fig.subplots(1, len(snaps["step"]))), snaps["value"], snaps["step"]):
        ax.add_collection(EllipseCollection(1.0, 1.0, 0.0, units="xy", offsets=pos,
                                            offset_transform=ax.transData, facecolor="k"))
        ax.set(xlim=(0, box), ylim=(0, box), aspect="equal", xlabel="x", ylabel="y",
               title=fr"$\tau = {2 * step / len(pos):.1f}$")


def temperature(fig, h5, md):
    """T/T(0) against tau, with the theory's steady value (docs/checkpoints.md) when alpha < 1 and Delta > 0."""
    ax = fig.subplots()
    tau = h5["observables/collisions_per_particle/value"][()]
    t = h5["observables/temperature/value"][()]
    ax.semilogy(tau, t / t[0], lw=0.8, label="MD")
    if md["alpha"] < 1 and md["delta"] > 0:
        t_st = 0.5 * md["delta"] ** 2 / steady_state(md["alpha"]).delta_star ** 2
        ax.axhline(t_st / t[0], color="r", ls="--", lw=0.8, label=fr"theory $T_{{st}}$ = {t_st / t[0]:.4g} $T(0)$")
    ax.set(xlabel=r"$\tau$ (collisions per particle)", ylabel=r"$T/T(0)$")
    ax.legend()


FIGURES = {"fig5": fig5, "fig6": fig6, "fig7": fig7, "fig8": fig8, "temperature": temperature}


def draw(path, md, outdir):
    """Write ``outdir/<figure>.png`` for every figure listed in ``md['plots']``."""
    with h5py.File(path, "r") as h5:
        for name in md["plots"]:
            size = (5.2 * len(md["snapshots"]), 5.6) if name == "fig7" else (7, 4.2)
            fig = Figure(figsize=size, layout="constrained")  # no pyplot: no global backend state
            FIGURES[name](fig, h5, md)
            fig.suptitle(f"{name}: N = {md['N']}, n = {md['density']}, alpha = {md['alpha']}, "
                         f"Delta/v0(0) = {md['delta'] / (2 * md['T0']) ** 0.5:.3g}", fontsize=9)
            fig.savefig(outdir / f"{name}.png", dpi=110)
