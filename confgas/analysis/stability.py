"""Linear stability of the homogeneous states against density: the seed's Sec. 3 analysis with the Enskog
coefficients (docs/enskog.md#linear-stability).

For each alpha, density and wavenumber k (units 1/l):

* along the homogeneous trajectory from ``delta_star0`` (cooling if below Delta*_st, heating above), the
  largest amplification of a perturbation up to ``s_max``: transverse ``G_perp = max_s |w_perp(s)/w_perp(0)|``
  and longitudinal ``G_par = max_s ||Phi(s)||_2``, with ``Phi`` the propagator of (rho, w_par, theta) (three
  runs of :func:`confgas.theory.linear_modes` from unit perturbations), and the s of each maximum;
* at the steady state, the largest real part of the eigenvalues of the (constant) longitudinal mode matrix,
  and the shear rate ``-eta* k^2``.

``G > 1`` means a perturbation grows for a while; the steady rates say whether it finally decays.
Scene table ``[stability]`` (defaults :data:`DEFAULTS`); output ``stability.h5`` (layout in
:func:`write_summary`), ``stability.md`` and ``stability.png``.
"""

import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from tqdm import tqdm

from ..io import atomic_h5, write_parameters, write_text_atomic
from ..params import check_alpha, check_int, check_positive, check_range, with_defaults
from ..theory import D_FAR, TransportTable, linear_modes, steady_state
from ..theory.enskog import PHI_MAX
from ..theory.linear import mode_rhs

DEFAULTS = dict(alphas=[0.7, 0.9], densities=[0.0, 0.05, 0.1, 0.2, 0.3, 0.4], k=[0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2],
                starts=[1e-3, 1.0], s_max=400.0, samples=801)
LONGITUDINAL = (0, 1, 3)   # rho, w_par, theta in MODE_FIELDS order


def check(sec) -> dict:
    """Validated ``[stability]`` with defaults (ValueError naming the key)."""
    sec = with_defaults("stability", sec, DEFAULTS)
    for a in sec["alphas"]:
        check_range("stability.alphas", check_alpha(a), 0.0, 1.0, hi_open=True)
    for n in sec["densities"]:
        check_range("stability.densities", n, 0.0, 4 * PHI_MAX / np.pi)
    for k in sec["k"]:
        check_positive("stability.k", k)
    for d in sec["starts"]:
        check_range("stability.starts", d, 0.0, D_FAR, lo_open=True)
    check_positive("stability.s_max", sec["s_max"])
    check_int("stability.samples", sec["samples"], 2)
    return sec


def mode_matrix(table, delta_star, k) -> np.ndarray:
    """The 4x4 matrix A of d(rho, w_par, w_perp, theta)/ds = A (...) at Delta* (frozen coefficients)."""
    y = table.normal_state(delta_star)
    dense = table.factors if table.density > 0 else None
    cols = [mode_rhs(table.alpha, delta_star, y, k, list(np.eye(4)[j]), dense) for j in range(4)]
    return np.array(cols, dtype=complex).T


def steady_rates(table, k) -> tuple[float, float]:
    """(largest Re of the longitudinal eigenvalues, the shear rate) at the steady state."""
    a = mode_matrix(table, table.steady.delta_star, k)
    lon = a[np.ix_(LONGITUDINAL, LONGITUDINAL)]
    return float(np.linalg.eigvals(lon).real.max()), float(a[2, 2].real)


def amplification(table, delta_star0, k, s) -> dict:
    """Largest transient growth along the trajectory (module docstring): G_perp, s_perp, G_par, s_par."""
    runs = [linear_modes(table.alpha, delta_star0, k, s, table=table, rho=1.0, w_perp=1.0),
            linear_modes(table.alpha, delta_star0, k, s, table=table, w_par=1.0),
            linear_modes(table.alpha, delta_star0, k, s, table=table, theta=1.0)]
    phi = np.stack([r.amplitudes()[:, LONGITUDINAL] for r in runs], axis=-1)   # (len(s), 3, 3)
    norm = np.linalg.norm(phi, ord=2, axis=(1, 2))
    perp = np.abs(runs[0].w_perp)
    i, j = int(np.argmax(perp)), int(np.argmax(norm))
    return dict(G_perp=float(perp[i]), s_perp=float(s[i]), G_par=float(norm[j]), s_par=float(s[j]))


def run_scene(scene, outdir) -> Path:
    """Compute the map of the module docstring and write the summary; return its path."""
    sec = check(scene.get("stability", {}))
    s = np.linspace(0.0, sec["s_max"], sec["samples"])
    res = {}
    points = [(a, n) for a in sec["alphas"] for n in sec["densities"]]
    for alpha, n in tqdm(points, desc="stability", unit="density"):
        tab = TransportTable(alpha, density=n)
        for k in sec["k"]:
            res[(alpha, n, k, "steady")] = dict(zip(("lambda_par", "lambda_perp"), steady_rates(tab, k)))
            for d0 in sec["starts"]:
                res[(alpha, n, k, d0)] = amplification(tab, d0, k, s)
    return write_summary(Path(outdir), sec, res)


def write_summary(outdir, sec, res) -> Path:
    """``stability.h5``: attr scene (JSON); per alpha a group ``alpha<a>`` with datasets (densities x k)
    ``steady_lambda_par``, ``steady_lambda_perp`` and per start ``start<d0>_<G_perp|s_perp|G_par|s_par>``."""
    ns, ks = sec["densities"], sec["k"]
    path = outdir / "stability.h5"
    lines = [f"Linear stability (Enskog theory), s up to {sec['s_max']:g}. G: largest amplification of a unit "
             "perturbation (transverse |w_perp|; longitudinal the propagator's 2-norm) and the s of it; "
             "steady: largest Re of the longitudinal eigenvalues at Delta*_st.", ""]
    header = ["| n | " + " | ".join(f"k = {k:g}" for k in ks) + " |", "|---|" + "---|" * len(ks)]
    with atomic_h5(path) as h5:
        write_parameters(h5, {"scene": json.dumps(sec)})
        for alpha in sec["alphas"]:
            d_st = steady_state(alpha).delta_star
            g = h5.create_group(f"alpha{alpha:g}")
            g.attrs["delta_star_st"] = d_st

            def grid(key, d0, alpha=alpha):
                return np.array([[res[(alpha, n, k, d0)][key] for k in ks] for n in ns])

            for key in ("lambda_par", "lambda_perp"):
                g[f"steady_{key}"] = grid(key, "steady")
            for d0 in sec["starts"]:
                for key in ("G_perp", "s_perp", "G_par", "s_par"):
                    g[f"start{d0:g}_{key}"] = grid(key, d0)
            g["densities"], g["k"] = np.array(ns, dtype=float), np.array(ks, dtype=float)
            for d0 in sec["starts"]:
                kind = "cooling" if d0 < d_st else "heating"
                lines += [f"alpha = {alpha:g}, Delta*(0) = {d0:g} ({kind}): G_perp (s), G_par (s)", "", *header]
                for n in ns:
                    r = [res[(alpha, n, k, d0)] for k in ks]
                    cells = [f"{x['G_perp']:.3g} ({x['s_perp']:.0f}), {x['G_par']:.3g} ({x['s_par']:.0f})" for x in r]
                    lines.append(f"| {n:g} | " + " | ".join(cells) + " |")
                lines.append("")
            lines += [f"alpha = {alpha:g}, steady state: largest Re lambda_par", "", *header]
            lines += [f"| {n:g} | " + " | ".join(f"{res[(alpha, n, k, 'steady')]['lambda_par']:.3g}" for k in ks) + " |"
                      for n in ns] + [""]
    write_text_atomic(outdir / "stability.md", "\n".join(lines))
    plot_summary(sec, res, outdir / "stability.png")
    return path


def plot_summary(sec, res, path):
    """Per alpha (rows): log10 G_perp and log10 G_par of each start, and the steady longitudinal rate, against
    k, one line per density."""
    starts = sec["starts"]
    ncol = 2 * len(starts) + 1
    fig = Figure(figsize=(3.2 * ncol, 2.9 * len(sec["alphas"])))
    for r, alpha in enumerate(sec["alphas"]):
        d_st = steady_state(alpha).delta_star
        for c in range(ncol):
            ax = fig.add_subplot(len(sec["alphas"]), ncol, r * ncol + c + 1)
            for i, n in enumerate(sec["densities"]):
                if c < ncol - 1:
                    d0, key = starts[c // 2], ("G_perp", "G_par")[c % 2]
                    y = [np.log10(res[(alpha, n, k, d0)][key]) for k in sec["k"]]
                    kind = "cooling" if d0 < d_st else "heating"
                    ax.set_title(rf"$\alpha$={alpha:g}, {kind}: log$_{{10}}$ {key}", fontsize=8)
                else:
                    y = [res[(alpha, n, k, "steady")]["lambda_par"] for k in sec["k"]]
                    ax.set_title(rf"$\alpha$={alpha:g}, steady: max Re $\lambda_\parallel$", fontsize=8)
                ax.plot(sec["k"], y, "o-", ms=3, color=f"C{i}", label=f"n = {n:g}")
            ax.axhline(0.0, color="k", lw=0.6)
            ax.set_xscale("log")
            ax.set_xlabel(r"$k\,l$")
            if r == 0 and c == 0:
                ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    return path
