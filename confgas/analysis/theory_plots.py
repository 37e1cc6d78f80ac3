"""Figures of theory results (seed Figs. 1–4)."""

from matplotlib.figure import Figure

LABELS = {"a2": r"$a_2$", "da2": r"$\partial a_2/\partial\Delta^*$", "zeta": r"$\zeta^*$", "eta": r"$\eta^*$",
          "kappa": r"$\kappa^*$", "mu": r"$\mu^*$", "psi": r"$\psi$", "zeta1": r"$\zeta_1$",
          "k_perp": r"$k_\perp$", "nu_eta": r"$\nu_\eta^*$", "nu_kappa": r"$\nu_\kappa^*$"}
MODE_LABELS = {"rho": r"$\tilde\rho_k$", "w_par": r"$\tilde\omega_{k\parallel}$",
               "w_perp": r"$\tilde\omega_{k\perp}$", "theta": r"$\tilde\theta_k$"}


def plot_coefficients(delta_star, values: dict, alpha, delta_st, path, title=None):
    """One panel per coefficient against Delta*, with Delta*_st marked (Figs. 1–2)."""
    n = len(values)
    fig = Figure(figsize=(4.2 * n, 3.4))
    axes = fig.subplots(1, n, squeeze=False)
    for ax, (name, y) in zip(axes[0], values.items()):
        ax.plot(delta_star, y, color="C0")
        ax.axvline(delta_st, color="0.5", ls="--", lw=1)
        ax.annotate(r"$\Delta^*_{st}$", (delta_st, 0.92), xycoords=("data", "axes fraction"), ha="left",
                    fontsize=9, color="0.3")
        ax.set_xlabel(r"$\Delta^*$")
        ax.set_ylabel(LABELS.get(name, name))
        ax.set_xlim(0, delta_star.max())
    fig.suptitle(title or rf"$\alpha = {alpha}$", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def plot_linear_modes(modes, delta_T_star, path, title=None):
    """The four linear fields against s (real parts solid, imaginary dashed) and Delta T*(s)
    on a second axis (Figs. 3–4)."""
    fig = Figure(figsize=(7.5, 5.0))
    ax = fig.subplots()
    for i, name in enumerate(("rho", "w_par", "w_perp", "theta")):
        z = getattr(modes, name)
        ax.plot(modes.s, z.real, color=f"C{i}", label=f"Re {MODE_LABELS[name]}")
        if abs(z.imag).max() > 1e-3 * abs(z).max():
            ax.plot(modes.s, z.imag, color=f"C{i}", ls="--", lw=1, label=f"Im {MODE_LABELS[name]}")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.set_xlabel("$s$")
    ax.set_ylabel("linear perturbations")
    ax2 = ax.twinx()
    ax2.plot(modes.s, delta_T_star, color="k", ls=":", label=r"$\Delta T^*=(T-T_{st})/100T_{st}$")
    ax2.set_ylabel(r"$\Delta T^*$")
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, ncol=5, loc="upper center",
              bbox_to_anchor=(0.5, -0.13), frameon=False)
    ax.set_title(title or rf"$\alpha={modes.alpha}$, $k={modes.k}$", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def plot_homogeneous(h, path, title=None):
    """T_H(s)/T_H(0), Delta*_H(s) and tau(s) of the homogeneous state."""
    fig = Figure(figsize=(11, 3.3))
    axes = fig.subplots(1, 3)
    axes[0].semilogy(h.s, h.T_ratio)
    axes[0].set_ylabel(r"$T_H(s)/T_H(0)$")
    axes[1].plot(h.s, h.delta_star)
    axes[1].set_ylabel(r"$\Delta^*_H(s)$")
    axes[2].plot(h.s, h.tau)
    axes[2].set_ylabel(r"$\tau(s)$ (collisions per particle)")
    for ax in axes:
        ax.set_xlabel("$s$")
    fig.suptitle(title or rf"homogeneous state, $\alpha={h.alpha}$", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
