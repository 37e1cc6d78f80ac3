"""Every checkpoint of docs/checkpoints.md, with the tolerances given there."""

import math

import numpy as np
import pytest

from confgas.theory import TransportTable, homogeneous, linear_modes
from confgas.theory import closed_forms as cf


# --- seed checkpoints (paper text) and this theory's values -------------------------------------
@pytest.mark.parametrize("alpha, paper, tol, theory, gaussian", [
    (0.8, 0.15, 0.006, 0.1537090, 0.1554296),
    (0.9, 0.078, 0.0006, 0.0781695, 0.0787265),
])
def test_steady_delta_star(alpha, paper, tol, theory, gaussian):
    d_st = TransportTable(alpha).steady.delta_star
    assert abs(d_st - paper) <= tol
    assert d_st == pytest.approx(theory, abs=5e-8)               # 7 digits quoted
    assert cf.delta_st_gaussian(alpha) == pytest.approx(gaussian, abs=5e-8)


def test_steady_temperature_of_the_md_run():
    # alpha = 0.7, Delta = 1e-4 v0(0)/sqrt 2: T_st/T(0) = (Delta*(0)/Delta*_st)^2; paper 9.7e-8 (MD)
    d0 = 1e-4 / math.sqrt(2)
    h = homogeneous(0.7, d0, [0.0, 400.0])
    ratio = h.T_ratio[-1]
    assert ratio == pytest.approx(9.6884e-8, rel=1e-4)           # 5 digits quoted
    assert ratio == pytest.approx(9.7e-8, rel=0.006)             # paper, ±0.6 %
    gaussian = (d0 / cf.delta_st_gaussian(0.7)) ** 2
    assert gaussian == pytest.approx(9.432e-8, rel=1e-3)
    assert abs(gaussian - 9.7e-8) / 9.7e-8 > 0.02                 # the a2 correction is needed


def test_k_perp_fig4():
    k = TransportTable(0.9)(1e-3).k_perp
    assert abs(k - 0.757) <= 6e-4
    assert k == pytest.approx(0.756553, abs=1e-6)


def test_fig1_a2_shape():
    tab = TransportTable(0.8)
    assert tab(1e-8).a2 == pytest.approx(-0.02194, abs=1e-5)
    d = np.linspace(0.1, 0.25, 3001)
    a2 = tab(d).a2
    i = np.argmin(a2)
    assert a2[i] == pytest.approx(-0.06548, abs=1e-5)
    assert d[i] == pytest.approx(0.180, abs=5e-4)
    assert tab.steady.a2 == pytest.approx(-0.0640723, abs=1e-7)
    assert tab(0.3).a2 == pytest.approx(-0.0196, abs=1e-4)
    assert tab(0.5).a2 == pytest.approx(0.268, abs=1e-3)


def test_fig2_psi_positive_increasing():
    tab = TransportTable(0.8)
    assert tab(1e-10).psi == pytest.approx(0.224669, abs=1e-6)
    assert tab(tab.steady.delta_star).psi == pytest.approx(0.253306, abs=1e-6)
    assert tab(0.3).psi == pytest.approx(0.3253, abs=1e-4)
    assert tab(0.5).psi == pytest.approx(0.487, abs=1e-3)
    psi = tab(np.linspace(1e-6, 0.5, 2000)).psi
    assert np.all(psi > 0) and np.all(np.diff(psi) > 0)


def test_fig4_shear_mode_peak():
    s = np.linspace(0, 400, 4001)
    m = linear_modes(0.9, 1e-3, 0.2, s, rho=1e-3, w_par=1e-3, w_perp=1e-4, theta=-1e-3)
    w = np.abs(m.w_perp)
    i = np.argmax(w)
    assert w[i] == pytest.approx(4.60e-3, rel=0.02)
    assert s[i] == pytest.approx(58, abs=2)
    eta_st = TransportTable(0.9)(TransportTable(0.9).steady.delta_star).eta
    assert m.lambda_perp[-1] == pytest.approx(-eta_st * 0.2**2, rel=1e-6)
    assert m.lambda_perp[-1] == pytest.approx(-7.8e-3, abs=0.05e-3)
    # "all decay later": every field has decayed well below its maximum by s = 400
    for f in (m.rho, m.w_par, m.theta):
        assert np.abs(f[-1]) < 0.2 * np.abs(f).max()


def test_fig3_oscillating_decay_and_heating():
    s = np.linspace(0, 2000, 4001)
    m = linear_modes(0.9, 1.0, 0.05, s, rho=1e-3, w_par=1e-3, w_perp=1e-3, theta=-1e-3)
    assert m.T_ratio[-1] == pytest.approx(1 / TransportTable(0.9).steady.delta_star**2, rel=1e-6)
    assert m.T_ratio[-1] == pytest.approx(163.65, rel=1e-4)
    rho = m.rho.real
    crossings = np.count_nonzero(np.diff(np.sign(rho)) != 0)
    assert crossings >= 10                                        # oscillating (sound-like)
    late = np.abs(m.rho[s > 1500]).max()
    assert late < 0.1 * np.abs(m.rho).max()                       # decaying


# --- exact limits (tolerance 1e-12) --------------------------------------------------------------
def test_exact_elastic_transport():
    c = TransportTable(1.0)(1e-13)   # Delta* -> 0 of the elastic gas: O(Delta*) corrections < 1e-12
    assert c.eta == pytest.approx(1 / (2 * math.sqrt(2 * math.pi)), abs=1e-12)
    assert c.kappa == pytest.approx(2 / math.sqrt(2 * math.pi), abs=1e-12)
    assert c.eta == pytest.approx(0.19947114, abs=1e-8)
    assert c.kappa == pytest.approx(0.79788456, abs=1e-8)


@pytest.mark.parametrize("alpha", [0.3, 0.6, 0.8, 0.9, 0.99])
def test_hcs_limit(alpha):
    c = TransportTable(alpha)(1e-14)
    assert c.a2 == pytest.approx(cf.a2_hcs(alpha), abs=1e-12)
    assert c.zeta == pytest.approx(cf.zeta(alpha, 0.0, cf.a2_hcs(alpha)), abs=1e-12)
    assert abs(c.zeta1) < 1e-12                                   # zeta_1 = 0 in the HCS


# --- spot values (relative tolerance 1e-5) ----------------------------------------------------
SPOT = [  # alpha, Delta*, a2, da2, zeta, eta, kappa, mu, psi, zeta1, k_perp
    (0.8, 1e-6, -0.0219397, -0.38463, 0.449335, 0.210840, 0.889905, 0.290919, 0.224669, 8.568e-9, 1.03227),
    (0.8, "st/2", -0.0482806, -0.289163, 0.239102, 0.200566, 0.779014, 0.111199, 0.231930, 5.270e-4, 0.772055),
    (0.8, "st", -0.0640723, -0.101590, 0.0, 0.189888, 0.666998, -0.0407547, 0.253306, 3.821e-4, 0.0),
    (0.9, 1e-3, -0.0271003, -0.237843, 0.234090, 0.204491, 0.812974, 0.127488, 0.118466, 3.285e-6, 0.756553),
    (0.9, "st", -0.0393370, -0.0600313, 0.0, 0.194439, 0.718734, -0.0278766, 0.125971, 6.981e-5, 0.0),
    (0.7, "st", -0.0800855, -0.132440, 0.0, 0.185769, 0.632406, -0.0461986, 0.381726, 9.337e-4, 0.0),
    (0.7, 7.0711e-5, None, None, None, 0.218319, None, None, None, None, 1.21001),
]
NAMES = ("a2", "da2", "zeta", "eta", "kappa", "mu", "psi", "zeta1", "k_perp")


@pytest.mark.parametrize("row", SPOT, ids=[f"{r[0]}-{r[1]}" for r in SPOT])
def test_spot_values(row):
    alpha, d, *expected = row
    tab = TransportTable(alpha)
    d = {"st": tab.steady.delta_star, "st/2": tab.steady.delta_star / 2}.get(d, d)
    c = tab(d)
    for name, want in zip(NAMES, expected):
        if want is None:
            continue
        got = getattr(c, name)
        # quoted to 6 significant digits (4 for zeta1): relative 1e-5, or half a unit of the last digit
        digits = 4 if name == "zeta1" else 6
        tol = max(1e-5 * abs(want), 0.5 * 10 ** (math.floor(math.log10(abs(want))) - digits + 1)) if want else 1e-7
        assert got == pytest.approx(want, abs=tol), name


def test_heating_branch_regression():
    # alpha = 0.8 with the D_far = 2 convention (tolerance 1e-5)
    tab = TransportTable(0.8)
    for d, vals in [(0.2, dict(a2=-0.0645421, eta=0.183228, kappa=0.598320, mu=-0.105196)),
                    (0.3, dict(a2=-0.0196006, eta=0.168259, kappa=0.529179, mu=-0.195732, psi=0.325340))]:
        c = tab(d)
        for name, want in vals.items():
            assert getattr(c, name) == pytest.approx(want, rel=1e-5, abs=1e-7), (d, name)


def test_md_scene_numbers():
    # L = 200, l = 20, k_min = 2 pi l/L = 0.6283 < k_perp(0) = 1.210: the shear mode grows first
    k_min = 2 * math.pi * 20 / 200
    assert TransportTable(0.7)(7.0711e-5).k_perp > k_min
    # steady state (D within 1e-4 of D_st) at s ~ 50, tau ~ 125
    s = np.linspace(0, 80, 8001)
    h = homogeneous(0.7, 7.0711e-5, s)
    d_st = TransportTable(0.7).steady.delta_star
    i = np.argmax(np.abs(h.delta_star - d_st) < 1e-4 * d_st)
    assert s[i] == pytest.approx(50, abs=5)
    assert h.tau[i] == pytest.approx(125, abs=12)
