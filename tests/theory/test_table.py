"""TransportTable: agreement with an independent ODE solution, accuracy, range handling, cache."""

import math
import warnings

import h5py
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from confgas.theory import TransportTable, lookup, table
from confgas.theory import closed_forms as cf
from confgas.theory import normal_solutions as ns


def direct_solution(alpha, targets, branch):
    """docs/theory.md#normal-solutions's recommended algorithm, written independently of the table: integrate the
    augmented
    system in s (Radau), stop with an event at each target Delta*, return Y there."""
    st = ns.steady_state(alpha)
    if branch == "cooling":
        y0 = np.concatenate([[1e-12], ns.hcs_point(alpha)])
    else:
        y0 = np.concatenate([[2.0], ns.far_start(alpha, 2.0)])

    def rhs(_, y):
        return np.concatenate([[cf.zeta(alpha, y[0], y[1]) * y[0] / 2], ns.rhs_s(alpha, y[0], y[1:])])

    out = []
    for d in targets:
        ev = lambda _, y, d=d: y[0] - d   # noqa: E731
        ev.terminal = True
        sol = solve_ivp(rhs, (0, 1e5), y0, method="Radau", events=ev, rtol=1e-12, atol=1e-15)
        assert sol.status == 1, sol.message
        out.append(sol.y_events[0][0][1:])
    assert st.delta_star > 0
    return np.array(out)


@pytest.mark.parametrize("alpha, branch, targets", [
    (0.8, "cooling", [1e-6, 1e-3, 0.05, 0.12, 0.153]),
    (0.8, "heating", [1.5, 0.7, 0.3, 0.16]),
    (0.6, "cooling", [1e-4, 0.2, 0.29]),
])
def test_table_matches_direct_ode(alpha, branch, targets):
    tab = TransportTable(alpha)
    ref = direct_solution(alpha, targets, branch)
    c = tab(np.array(targets))
    got = np.array([c.a2, c.da2, c.eta, c.kappa, c.mu, c.zeta1]).T
    ref[:, 5] *= cf.z_coef(alpha, np.array(targets), ref[:, 0])   # eps -> zeta_1
    # two ODE solutions at rtol 1e-12 plus interpolation error <= 1e-8 of each field's scale;
    # the cooling start differs by O(D_START) = 1e-12 (the table adds D Y1): allow 1e-8 of scale
    scale = np.maximum(np.abs(ref).max(axis=0), 1e-3)
    assert np.max(np.abs(got - ref) / scale) < 1e-8


@pytest.mark.parametrize("alpha", [0.3, 0.6, 0.8, 0.99, 1.0])
def test_interpolation_error_target(alpha):
    # measured by the builder at cell midpoints against the ODE; target <= 1e-8 (issue 2)
    assert max(TransportTable(alpha).interpolation_error.values()) <= 1e-8


def test_interpolation_converges_at_fourth_order():
    e = [max(TransportTable(0.8, points=n, cache=False).interpolation_error.values()) for n in (500, 1000)]
    assert 12 < e[0] / e[1] < 20     # cubic Hermite: 2^4 = 16 per halving of the step


def test_hcs_slope_against_table():
    tab = TransportTable(0.8)
    y1 = tab._data["special"][1]
    d = 1e-5   # finite difference of the table: O(d) = 1e-5 relative truncation
    c0, c1 = tab(1e-13), tab(d)
    assert (c1.a2 - c0.a2) / d == pytest.approx(y1[0], rel=1e-4)
    assert (c1.eta - c0.eta) / d == pytest.approx(y1[2], rel=1e-4)
    assert c0.da2 == pytest.approx(y1[0], rel=1e-8)       # p(0) = da2/dD at 0; Y1 by differences (~1e-10)


@pytest.mark.parametrize("alpha", [0.3, 0.6, 0.99, 1.0])
def test_extremes_finite_without_warnings(alpha):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        tab = TransportTable(alpha)
        d = np.geomspace(1e-8, 2.0, 500)
        c = tab(d)
    for name in ("a2", "da2", "zeta", "eta", "kappa", "mu", "zeta1", "psi", "nu_eta", "nu_kappa", "k_perp"):
        assert np.all(np.isfinite(getattr(c, name))), name
    assert np.all(c.eta > 0)
    # total damping rates stay positive along the normal solution (docs/theory.md#collision-frequencies), up to D = 2
    assert np.all(c.nu_eta - c.zeta / 2 > 0)


def test_continuity_across_the_steady_state():
    tab = TransportTable(0.8)
    d_st = tab.steady.delta_star
    lo, at, hi = tab(np.array([d_st * (1 - 1e-7), d_st, d_st * (1 + 1e-7)])).eta
    # |dY/dD| ~ 0.1: a jump would show above 1e-7 * d_st * slope ~ 2e-9
    assert abs(lo - at) < 1e-8 and abs(hi - at) < 1e-8


def test_bad_input():
    with pytest.raises(ValueError, match="alpha"):
        TransportTable(0.0)
    with pytest.raises(ValueError, match="alpha"):
        TransportTable(1.2)
    with pytest.raises(ValueError, match="alpha"):
        TransportTable(float("nan"))
    tab = TransportTable(0.8)
    for bad in (0.0, -1e-3, float("nan"), [0.1, -0.2]):
        with pytest.raises(ValueError, match="delta_star"):
            tab(bad)
    with pytest.raises(ValueError, match="above this table's range"):
        tab(2.5)
    with pytest.raises(ValueError, match="delta_range"):
        TransportTable(0.8, delta_range=(0.0, 3.0))


def test_partial_table_builds_only_the_branch_it_needs():
    cool = TransportTable(0.8, delta_range=(0.0, 0.1))
    assert cool.cooling and not cool.heating
    with pytest.raises(ValueError, match="heating branch"):
        cool(0.3)
    heat = TransportTable(0.8, delta_range=(0.2, 1.0))
    assert heat.heating and not heat.cooling
    with pytest.raises(ValueError, match="cooling branch"):
        heat(0.05)
    with pytest.raises(ValueError, match="above"):
        heat(1.5)
    # same values as the full table where both exist
    assert heat(0.5).kappa == pytest.approx(TransportTable(0.8)(0.5).kappa, rel=1e-9)


def test_kernel_status_codes():
    data = TransportTable(0.8, delta_range=(0.0, 0.1)).kernel_data
    out = np.empty(lookup.N_COEFF)
    assert lookup.coefficients(*data, 0.05, out) == lookup.OK
    assert lookup.coefficients(*data, 0.3, out) == lookup.NOT_TABULATED
    assert lookup.coefficients(*data, 2.5, out) == lookup.ABOVE_RANGE
    assert lookup.coefficients(*data, -1.0, out) == lookup.INVALID
    assert lookup.coefficients(*data, math.nan, out) == lookup.INVALID
    heat = TransportTable(0.8, delta_range=(0.2, 1.0)).kernel_data
    assert lookup.coefficients(*heat, 0.05, out) == lookup.NOT_TABULATED


# --- disk cache -------------------------------------------------------------------------------
@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("CONFGAS_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(table, "_MEMORY", {})
    return tmp_path


def test_cache_roundtrip(fresh_cache):
    built = TransportTable(0.75)
    files = list(fresh_cache.glob("tables/*.h5"))
    assert len(files) == 1
    table._MEMORY.clear()
    loaded = TransportTable(0.75)
    assert loaded.build_time == built.build_time     # read, not rebuilt
    for a, b in zip(built.kernel_data, loaded.kernel_data):
        np.testing.assert_array_equal(a, b)


def test_stale_or_corrupt_cache_is_rebuilt(fresh_cache):
    TransportTable(0.75)
    (path,) = fresh_cache.glob("tables/*.h5")
    with h5py.File(path, "r+") as h5:
        h5.attrs["key"] = "stale"
    table._MEMORY.clear()
    TransportTable(0.75)
    with h5py.File(path, "r") as h5:
        assert h5.attrs["key"] != "stale"
    path.write_bytes(b"not an hdf5 file")
    table._MEMORY.clear()
    tab = TransportTable(0.75)
    assert tab(0.1).eta > 0
    assert not list(fresh_cache.glob("tables/*.tmp"))


def test_concurrent_builders_leave_one_valid_file(fresh_cache):
    # several processes build the same key at once: atomic renames keep the file valid
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ctx.Pool(3) as pool:
        etas = pool.map(_build_eta, [0.65] * 3)
    assert len(set(etas)) == 1
    table._MEMORY.clear()
    assert TransportTable(0.65)(0.1).eta == etas[0]
    assert len(list(fresh_cache.glob("tables/*.h5"))) == 1


def _build_eta(alpha):
    return TransportTable(alpha)(0.1).eta


def test_normal_state_matches_the_coefficients():
    tab = TransportTable(0.8)
    for d in (1e-13, 0.05, tab.steady.delta_star, 0.4):
        y, c = tab.normal_state(d), tab(d)
        np.testing.assert_allclose(y[:5], [c.a2, c.da2, c.eta, c.kappa, c.mu], rtol=1e-14)
        assert y[5] * cf.z_coef(0.8, d, y[0]) == pytest.approx(c.zeta1, rel=1e-12, abs=1e-300)
    with pytest.raises(ValueError, match="above"):
        tab.normal_state(3.0)
