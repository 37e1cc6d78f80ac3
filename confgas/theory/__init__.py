"""Kinetic theory of the Delta model: closed forms, normal solutions, the Delta* table,
homogeneous evolution and linear modes (seed Secs. 2–3 and Appendix; docs/theory.md).

    from confgas.theory import TransportTable, homogeneous, linear_modes
    tab = TransportTable(alpha=0.8)          # tab.steady.delta_star, tab.steady.a2
    c = tab(0.05)                            # c.a2, c.da2, c.zeta, c.eta, c.kappa, c.mu, c.psi, ...
    h = homogeneous(alpha=0.75, delta_star0=1e-3, s=[0, 5, 20])
    m = linear_modes(alpha=0.9, delta_star0=1e-3, k=0.2, s=s, rho=1e-3, w_par=1e-3, w_perp=1e-4, theta=-1e-3)

Beyond the first Sonine approximation (issue 12): ``sonine.steady_state(alpha, K=3)`` (a2, a3, the
cooling rate and Delta*_st from the moment hierarchy closed at a_K), ``TransportTable(alpha,
sonine=3)`` (eta*, kappa*, mu* from 3-term Chapman–Enskog solutions) and
``sonine_transport.steady_eta(alpha, K_hom, terms)``.
"""

from .homogeneous import Homogeneous, homogeneous
from .linear import LinearModes, ModeRates, k_perp, linear_modes, mode_rates, shear_mode
from .normal_solutions import D_FAR, SteadyState, steady_state
from .table import Coefficients, TransportTable

__all__ = ["D_FAR", "Coefficients", "Homogeneous", "LinearModes", "ModeRates", "SteadyState", "TransportTable",
           "homogeneous", "k_perp", "linear_modes", "mode_rates", "shear_mode", "steady_state"]
