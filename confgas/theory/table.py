"""TransportTable: the normal solutions of one alpha, tabulated in Delta* (docs/theory.md#normal-solutions).

Built once per (alpha, settings), kept in memory and cached on disk in HDF5 (one atomic file per
key, so concurrent builders never corrupt each other; a file whose key or theory-source hash
differs is rebuilt).  Lookups go through the Numba kernels of :mod:`confgas.theory.lookup`, which
the PDE calls directly via :attr:`TransportTable.kernel_data`.

Interpolation: cubic Hermite in the branch variable x(Delta*) with the exact derivatives dY/dx
from the ODE, on a uniform x grid per branch.  The builder also samples the ODE at every cell
midpoint (where the Hermite error peaks) and stores the measured error in
:attr:`TransportTable.interpolation_error`.
"""

import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np
from scipy.interpolate import CubicSpline

from .. import __version__, reuse
from ..io import atomic_h5
from ..params import check_alpha, check_int, check_positive, check_range
from . import closed_forms as cf
from . import enskog, heating_tail, lookup, sonine_transport
from . import normal_solutions as ns

FORMAT = 1  # bump when the file layout changes
SONINE_MAX = sonine_transport.K_MAX


@dataclass(frozen=True)
class Coefficients:
    """Normal-solution coefficients at ``delta_star`` (arrays shaped like the input, or floats)."""

    delta_star: np.ndarray
    a2: np.ndarray
    da2: np.ndarray       # da2/dDelta*
    zeta: np.ndarray      # zeta*, (ap.5)
    eta: np.ndarray       # eta*, (ap.6)
    kappa: np.ndarray     # kappa*, (ap.7)
    mu: np.ndarray        # mu*, (ap.8)
    zeta1: np.ndarray     # zeta_1, (ap.14)
    psi: np.ndarray       # (2.25)
    nu_eta: np.ndarray
    nu_kappa: np.ndarray
    k_perp: np.ndarray    # (3.3) on the cooling branch; 0 where zeta* <= 0 (no growing band)
    pressure: np.ndarray  # p* = p/(n T): 1 dilute, docs/enskog.md#equation-of-state
    bulk_viscosity: np.ndarray   # gamma* (units of eta*): 0 dilute, docs/enskog.md#navier-stokes-coefficients
    c_n: np.ndarray       # d(phi p*)/dphi: 1 dilute, docs/enskog.md#linear-equations
    c_t: np.ndarray       # p* + T dp*/dT: 1 dilute


def cache_dir() -> Path:
    """``$CONFGAS_CACHE_DIR`` or ``~/.cache/confgas``."""
    return Path(os.environ.get("CONFGAS_CACHE_DIR", Path.home() / ".cache" / "confgas"))


def _theory_source_hash(dense=False) -> str:
    here = Path(__file__).parent
    h = hashlib.sha1()
    for name in ("closed_forms.py", "normal_solutions.py", "table.py", "collision_integrals.py",
                 "sonine_transport.py") + (("enskog.py",) if dense else ()):
        h.update((here / name).read_bytes())
    return h.hexdigest()[:16]


_MEMORY: dict[str, dict] = {}


class TransportTable:
    """Normal solutions a2, da2/dDelta*, eta*, kappa*, mu*, zeta_1 (and psi, zeta*) versus Delta*.

    Args:
        alpha: coefficient of normal restitution, 0 < alpha <= 1.
        delta_range: (lo, hi), the Delta* interval lookups need; only the branches it touches
            are built (lo = 0 means "down to the HCS").  hi <= d_far.
        d_far: start of the heating branch (docs/theory.md#normal-solutions convention, default
            :data:`~confgas.theory.normal_solutions.D_FAR`); below the Delta* where
            its damping rates change sign (:func:`confgas.theory.heating_tail.limits`, 4.6 at
            alpha = 0.7), beyond which no normal solution exists.
        points: grid points per branch (uniform in the branch variable x).
        rtol: relative tolerance of the ODE solver.
        cache: reuse a table built earlier in this process or found in the on-disk cache
            (:func:`cache_dir`), and save a new one there; ``False`` always rebuilds.
        sonine: Sonine terms in the Chapman–Enskog solution for eta*, kappa*, mu* (1, 2 or 3;
            :mod:`confgas.theory.sonine_transport`).  1 is the seed's first-Sonine result; the
            homogeneous state (a2, zeta*, psi, Delta*_st) and zeta_1 are the seed's in every case.
        density: reduced number density ``n sigma^2`` of the Enskog theory (docs/enskog.md), 0 (default) for
            the dilute (Boltzmann) gas; ``phi = pi density/4 <=`` :data:`~confgas.theory.enskog.PHI_MAX`.
            One basis table per alpha serves every density (:class:`~confgas.theory.enskog.EnskogNormalSolution`);
            with ``sonine > 1`` the dilute parts carry the K-term corrections, the collisional parts stay
            first-Sonine.
        contact: the closure chi(phi) (a key of :data:`~confgas.theory.enskog.CONTACT_VALUES`).

    Calling the table, ``tab(delta_star)``, returns :class:`Coefficients`.  Below the smallest
    tabulated Delta* (1e-12) the HCS expansion Y_HCS + Delta* Y1 is used (exact to 1e-24);
    above ``hi`` or on a branch that was not built, a ``ValueError`` names the allowed range.
    """

    def __init__(self, alpha, *, delta_range=(0.0, ns.D_FAR), d_far=ns.D_FAR, points=4000, rtol=1e-12, cache=True,
                 sonine=1, density=0.0, contact=enskog.DEFAULT_CONTACT):
        self.alpha = check_alpha(alpha)
        self.sonine = check_int("sonine", sonine, 1, SONINE_MAX)
        self.factors = enskog.density_factors(density, contact)
        self.density = self.factors.density
        # beyond heating_tail's anti-damping limit (~4-5.7) a start at d_far is amplified, not forgotten
        self.d_far = float(check_range("d_far", d_far, 0.0, heating_tail.limits(self.alpha).d_antidamped,
                                       lo_open=True, hi_open=True))
        lo, hi = (float(v) for v in delta_range)
        check_range("delta_range[0]", lo, 0.0, self.d_far, hi_open=True)
        check_range("delta_range[1]", hi, lo, self.d_far, lo_open=True)
        self.delta_range = (lo, hi)
        self.points = check_int("points", points, 16)
        self.rtol = float(check_range("rtol", rtol, 1e-14, 1e-3))
        self.steady = ns.steady_state(self.alpha)
        self._extended = None if self.sonine == 1 else sonine_transport.ExtendedNormalSolution(self.alpha, self.sonine)
        if self.density > 0:
            self._extended = enskog.EnskogNormalSolution(self.alpha, self._extended)
        self.fields = ns.FIELDS + (enskog.EXTRA_FIELDS if self.density > 0 else ())
        if self._extended:
            ext = self._extended
            self.steady = ns.SteadyState(self.alpha, self.steady.delta_star,
                                         ext.project(ext.extend(self.steady.delta_star, self.steady.y)))
        self.cooling = lo < self.steady.delta_star
        self.heating = hi > self.steady.delta_star
        self.key = self._key()
        self._cache = cache
        data = (_MEMORY.get(self.key) or self._load()) if cache else None
        if data is None:
            data = self._build()
            if cache:
                self._save(data)
        _MEMORY[self.key] = data
        self._data = data
        self.kernel_data = tuple(data[k] for k in ("meta", "y_cool", "m_cool", "y_heat", "m_heat", "special"))

    # ------------------------------------------------------------------ lookups
    @property
    def build_time(self) -> float:
        """Seconds the ODE solution and tabulation took (when built, not when loaded)."""
        return float(self._data["build_time"])

    @property
    def interpolation_error(self) -> dict[str, float]:
        """Max interpolation error per field at the cell midpoints, relative to the field's
        largest magnitude on its branch (measured against the ODE solution itself)."""
        return {f: float(e) for f, e in zip(self.fields, self._data["midpoint_error"])}

    def __call__(self, delta_star) -> Coefficients:
        d = np.asarray(delta_star, dtype=float)
        check_positive("delta_star", d)
        flat = np.ascontiguousarray(d.ravel())
        if self.density > 0:
            values, status = lookup.normal_solutions_many(*self.kernel_data, flat)
            self._raise_for(status, flat)
            cols = enskog.coefficients(self.alpha, flat, values.T, self.factors)
            out = {"delta_star": d, **{k: v.reshape(d.shape) for k, v in cols.items()}}
        else:
            values, status = lookup.coefficients_many(*self.kernel_data, flat)
            self._raise_for(status, flat)
            cols = {f: values[:, i].reshape(d.shape) for i, f in enumerate(lookup.COEFF_FIELDS)}
            a2 = cols["a2"]
            extra = dict(
                nu_eta=cf.nu_eta(self.alpha, d, a2),
                nu_kappa=cf.nu_kappa(self.alpha, d, a2),
                k_perp=np.sqrt(np.clip(cols["zeta"], 0.0, None) / (2 * cols["eta"])),
                pressure=np.ones_like(d), bulk_viscosity=np.zeros_like(d), c_n=np.ones_like(d), c_t=np.ones_like(d),
            )
            out = {"delta_star": d, **cols, **extra}
        if d.ndim == 0:
            out = {k: float(v) for k, v in out.items()}
        return Coefficients(**out)

    def normal_state(self, delta_star) -> np.ndarray:
        """The tabulated normal-solution state at one Delta*: (a2, da2/dDelta*, eta*, kappa*, mu*, eps)
        (:data:`confgas.theory.normal_solutions.FIELDS`), as the ODEs of docs/theory.md#normal-solutions carry it,
        then for an Enskog table the five basis fields (:attr:`fields`)."""
        d = float(check_positive("delta_star", delta_star))
        y = np.empty(len(self.fields))
        self._raise_for(np.array([lookup.normal_solution(*self.kernel_data, d, y)]), np.array([d]))
        return y

    def _raise_for(self, status, d):
        bad = np.flatnonzero(status != lookup.OK)
        if bad.size == 0:
            return
        i, d_st = bad[0], self.steady.delta_star
        lo = "(0" if self.cooling else f"[{d_st:.6g}"
        hi = f"{self.delta_range[1]:.6g}]" if self.heating else f"{d_st:.6g}]"
        where = "above" if status[i] == lookup.ABOVE_RANGE else \
            f"on the {'cooling' if d[i] < d_st else 'heating'} branch, which is not built and lies outside"
        raise ValueError(f"delta_star = {float(d[i])!r} is {where} this table's range {lo}, {hi} (alpha = "
                         f"{self.alpha}, delta_range = {self.delta_range}); build a table with another "
                         f"delta_range (hi <= d_far = {self.d_far:g})")

    # ------------------------------------------------------------------ building
    def _key(self) -> str:
        spec = dict(alpha=repr(self.alpha), d_far=repr(self.d_far), points=self.points, rtol=repr(self.rtol),
                    cooling=self.cooling, heating=self.heating,
                    hi=repr(self.delta_range[1]) if self.heating else None,
                    format=FORMAT, source=_theory_source_hash(self.density > 0), sonine=self.sonine)
        if self.density > 0:   # one basis table for every density and closure
            spec["enskog"] = True
        return hashlib.sha1(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:20]

    def _build(self) -> dict:
        t0 = time.perf_counter()
        alpha, d_st, n = self.alpha, self.steady.delta_star, self.points
        ext = self._extended
        y_hcs = ns.hcs_point(alpha) if ext is None else ext.extend(0.0, ns.hcs_point(alpha))
        y1 = ns.hcs_slope(alpha, y_hcs) if ext is None else ns.hcs_slope(alpha, y_hcs, ext.rhs)
        empty = np.zeros((0, len(self.fields)))
        meta = np.zeros(lookup.N_META)
        meta[lookup.ALPHA], meta[lookup.D_ST] = alpha, d_st
        meta[lookup.D_MAX] = self.delta_range[1] if self.heating else self.d_far
        data = dict(y_cool=empty, m_cool=empty, y_heat=empty, m_heat=empty)
        errors = np.zeros(len(self.fields))
        if self.cooling:
            br = ns.Branch(-1, d_st) if ext is None else ns.Branch(-1, d_st, ext.rhs)
            x0 = float(br.x_of(ns.D_START))
            xs = np.linspace(x0, np.log((1 - ns.GAP) / ns.GAP), 2 * n - 1)
            y, dy = self._solve(br, y_hcs + ns.D_START * y1, x0, xs)
            data["y_cool"], data["m_cool"], err = _tabulate(xs, y, dy)
            meta[lookup.X0_COOL], meta[lookup.H_COOL], meta[lookup.N_COOL] = xs[0], xs[2] - xs[0], n
            errors = np.maximum(errors, err)
        if self.heating:
            br = ns.Branch(+1, d_st) if ext is None else ns.Branch(+1, d_st, ext.rhs)
            x_low = np.log(ns.GAP * d_st) if d_st > 0 else np.log(ns.D_START)
            xs = np.linspace(np.log(self.delta_range[1] - d_st), x_low, 2 * n - 1)   # time direction
            start = ns.far_start(alpha, self.d_far)
            start = start if ext is None else ext.extend(self.d_far, start)
            y, dy = self._solve(br, start, float(np.log(self.d_far - d_st)), xs)
            xs = xs[::-1]
            data["y_heat"], data["m_heat"], err = _tabulate(xs, y[::-1], dy[::-1])
            meta[lookup.X0_HEAT], meta[lookup.H_HEAT], meta[lookup.N_HEAT] = xs[0], xs[2] - xs[0], n
            errors = np.maximum(errors, err)
        if ext is not None:
            y_hcs, y1 = ext.project(y_hcs), ext.project(y1)
        data.update(meta=meta, special=np.array([y_hcs, y1, self.steady.y]), midpoint_error=errors)
        if self.density > 0:   # the dilute columns are the dilute table's own: phi -> 0 is that table exactly
            dilute = TransportTable(alpha, delta_range=self.delta_range, d_far=self.d_far, points=n, rtol=self.rtol,
                                    sonine=self.sonine, cache=self._cache)._data
            for k in ("y_cool", "m_cool", "y_heat", "m_heat", "special"):
                data[k][:, :ns.N_FIELDS] = dilute[k]
            data["midpoint_error"][:ns.N_FIELDS] = dilute["midpoint_error"]
        data["build_time"] = time.perf_counter() - t0
        return {k: np.ascontiguousarray(v) if isinstance(v, np.ndarray) else v for k, v in data.items()}

    def _solve(self, branch, y_start, x_start, xs):
        y, dy, _ = ns.solve_branch(self.alpha, branch, y_start, x_start, xs, rtol=self.rtol,
                                   atol=self.rtol * 1e-2)
        if self._extended is not None:   # tabulate the projected fields; the projection is linear
            y, dy = self._extended.project(y), self._extended.project(dy)
        return y.T, dy.T

    # ------------------------------------------------------------------ disk cache
    def _path(self) -> Path:
        return cache_dir() / "tables" / f"alpha{self.alpha:.6g}_{self.key}.h5"

    def _load(self):
        path = self._path()
        try:
            with h5py.File(path, "r") as h5:
                if not reuse.decide(f"transport table {path}", h5.attrs.get("key"), self.key):
                    return None
                data = {k: h5[k][()] for k in h5}
                data["build_time"] = float(h5.attrs["build_time"])
                return data
        except (OSError, KeyError):
            reuse.decide(f"transport table {path}", None, self.key)
            return None   # missing, partial or foreign file: rebuild

    def _save(self, data):
        try:
            with atomic_h5(self._path()) as h5:
                h5.attrs.update(key=self.key, alpha=self.alpha, d_far=self.d_far, points=self.points,
                                rtol=self.rtol, build_time=data["build_time"], confgas=__version__,
                                fields=json.dumps(self.fields))
                for k, v in data.items():
                    if isinstance(v, np.ndarray):
                        h5[k] = v
        except OSError:
            pass   # a read-only cache directory only costs a rebuild next time


def _tabulate(xs, y, dy):
    """Nodes (even samples) of a branch, their derivatives dY/dx, and the midpoint error.

    Two sources for the derivatives are measured at the midpoints (odd samples) and the better
    one is kept: the ODE's own dY/dx = G/(dx/ds), best where the ODE is mildly stiff, and the
    not-a-knot cubic spline through the nodes, which wins where stiffness amplifies the solver's
    error in G (the elastic gas near Delta* = 0, where dx/ds -> 0).
    """
    nodes = y[::2]
    spline = CubicSpline(xs[::2], nodes, axis=0)(xs[::2], 1)
    candidates = [dy[::2], spline]
    errors = [_midpoint_error(xs, y, m) for m in candidates]
    best = int(np.argmin([e.max() for e in errors]))
    return nodes, candidates[best], errors[best]


def _midpoint_error(xs, y, m):
    """Hermite error at the midpoints of the even-indexed nodes (node derivatives ``m``), relative
    to each field's scale."""
    h = xs[2] - xs[0]
    y0, y1, m0, m1 = y[:-2:2], y[2::2], m[:-1], m[1:]
    mid = 0.5 * (y0 + y1) + h / 8 * (m0 - m1)   # Hermite basis at t = 1/2
    scale = np.max(np.abs(y), axis=0)
    return np.max(np.abs(mid - y[1::2]), axis=0) / np.where(scale > 0, scale, 1.0)
