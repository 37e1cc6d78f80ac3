"""The theory components of a scene: coefficient curves, homogeneous evolution, linear modes.

Each ``run_*`` takes its scene section (defaults filled in), writes its results into the group
``h5`` (``theory/<component>/``) and draws its figure into ``outdir``.
"""

import numpy as np

from ..params import complex_amplitude
from ..theory import TransportTable, homogeneous, linear_modes, steady_state
from ..theory.homogeneous import delta_T_star
from ..theory.linear import MODE_FIELDS
from . import theory_plots

COEFF_NAMES = ("a2", "da2", "zeta", "eta", "kappa", "mu", "psi", "zeta1", "nu_eta", "nu_kappa", "k_perp", "pressure",
               "bulk_viscosity")


def table_for(alpha, *deltas, density=0.0) -> TransportTable:
    """A table over just the Delta* range a run visits: from the given values to the steady
    state.  Only the branches touched are built (the heating branch still starts at d_far,
    docs/theory.md#normal-solutions; the cooling branch at the HCS).  ``density > 0``: the Enskog
    theory at ``n sigma^2 = density`` (docs/enskog.md)."""
    d_st = steady_state(alpha).delta_star
    lo, hi = min(*deltas, d_st), max(*deltas, d_st)
    return TransportTable(alpha, delta_range=(0.0 if lo < d_st or lo == hi else d_st, hi), density=density)


def run_coefficients(sec, alpha, h5, outdir, name, density=0.0):
    """Normal-solution coefficients on a Delta* grid (Figs. 1–2), at ``density`` (0: dilute)."""
    unknown = set(sec["fields"]) - set(COEFF_NAMES)
    if unknown:
        raise ValueError(f"coefficients.fields: unknown {sorted(unknown)}; allowed {list(COEFF_NAMES)}")
    d = np.linspace(sec["delta_min"], sec["delta_max"], sec["points"])
    tab = table_for(alpha, sec["delta_min"], sec["delta_max"], density=density)
    c = tab(d)
    grp = h5.create_group("theory/coefficients")
    grp.attrs.update(alpha=alpha, density=density, delta_star_st=tab.steady.delta_star, a2_st=tab.steady.a2,
                     table_delta_range=tab.delta_range)
    grp["delta_star"] = d
    for f in COEFF_NAMES:
        grp[f] = getattr(c, f)
    path = outdir / f"{name}_coefficients.png"
    theory_plots.plot_coefficients(d, {f: getattr(c, f) for f in sec["fields"]}, alpha, tab.steady.delta_star,
                                   path, title=sec["title"])
    return [path]


def mode_amplitudes(sec) -> dict:
    """Initial complex amplitudes; ``w_par_reading = "W"`` takes the given w_par as W = i w_par
    (docs/hydrodynamics.md#linear-equations: the seed's "omega_par = 1e-3" may mean W), the default "literal" as
    omega_par."""
    amps = {f: complex_amplitude(f"initial.{f}", sec.get(f, 0.0)) for f in MODE_FIELDS}
    reading = sec.get("w_par_reading", "literal")
    if reading not in ("literal", "W"):
        raise ValueError(f"initial.w_par_reading = {reading!r}; allowed 'literal' or 'W'")
    if reading == "W":
        amps["w_par"] = -1j * amps["w_par"]
    return amps


def run_linear(sec, alpha, init, h5, outdir, name, density=0.0):
    """Linear modes (2.18)–(2.20) from the scene's initial mode (Figs. 3–4), at ``density`` (0: dilute)."""
    s = np.linspace(0.0, sec["s_max"], sec["samples"])
    d0 = init["delta_star0"]
    tab = table_for(alpha, d0, density=density)
    m = linear_modes(alpha, d0, init["k"], s, rtol=sec["rtol"], table=tab, **mode_amplitudes(init))
    delta_T = delta_T_star(alpha, m.delta_star)
    grp = h5.create_group("theory/linear")
    grp.attrs.update(alpha=alpha, density=density, k=init["k"], delta_star0=d0,
                     w_par_reading=init.get("w_par_reading", "literal"), table_delta_range=tab.delta_range)
    for f in ("s", "delta_star", "T_ratio", "tau", "rho", "w_par", "w_perp", "theta", "lambda_perp"):
        grp[f] = getattr(m, f)
    grp["delta_T_star"] = delta_T
    path = outdir / f"{name}_linear.png"
    theory_plots.plot_linear_modes(m, delta_T, path, title=sec["title"])
    return [path]


def run_homogeneous(sec, alpha, init, h5, outdir, name, density=0.0):
    """Homogeneous evolution T_H(s), Delta*_H(s), tau(s), at ``density`` (0: dilute)."""
    s = np.linspace(0.0, sec["s_max"], sec["samples"])
    tab = table_for(alpha, init["delta_star0"], density=density)
    h = homogeneous(alpha, init["delta_star0"], s, table=tab)
    grp = h5.create_group("theory/homogeneous")
    grp.attrs.update(alpha=alpha, density=density, delta_star0=init["delta_star0"], table_delta_range=tab.delta_range)
    for f in ("s", "delta_star", "T_ratio", "tau", "t", "a2"):
        grp[f] = getattr(h, f)
    path = outdir / f"{name}_homogeneous.png"
    theory_plots.plot_homogeneous(h, path, title=sec["title"])
    return [path]
