"""Exact quadrature of the Delta-model collision integrals of polynomial test and trial functions.

Reduced units (docs/theory.md#notation-and-units): ``c = V/v0``, ``phi(c) = exp(-c^2)/pi``, ``d = Delta*``.  For
distributions ``F_1 = phi h_1``, ``F_2 = phi h_2`` (``h`` polynomials in ``c``) and a polynomial
test function ``psi``, the weak form of the reduced Boltzmann operator of the model (2.1)-(2.2) is

    <psi | h_1, h_2> = int dc1 dc2 phi(c1) phi(c2) int dsigma Theta(g.sigma)(g.sigma)
                       sum_i A_i(c1, c2) [psi_i(c1') - psi_i(c1)],

``c1' = c1 - w sigma``, ``w = beta g_n + d``, ``beta = (1 + alpha)/2``, ``g_n = g.sigma > 0``
(the pair leaves with normal relative speed ``alpha g_n + 2 d``).  ``A_i`` is a weight per
component of ``psi`` (e.g. ``h_1(c1) h_2(c2)`` times a component of a vector trial function), so
that the sum is rotation invariant; the sigma integral is then ``2 pi`` times its value at
``sigma = x_hat``.  With centre of mass ``G`` and relative velocity ``g`` the weight is
``pi^-2 exp(-2 G^2 - g^2/2)``, and everything else is a polynomial: Gauss-Hermite rules in
``G_x, G_y, g_t`` and a half-line rule in ``g_n`` (Gauss-Laguerre in ``u = g_n^2/2`` for the even
part and generalised Gauss-Laguerre (1/2) for the odd part) are exact.

The result is a polynomial in ``(beta, d)``: :func:`collision_moments` returns its coefficients
``C[r, q]`` of ``beta^r d^q`` (evaluate with :func:`evaluate`), so any ``(alpha, Delta*)`` costs a
polynomial evaluation.  Polynomials in ``w`` are arrays ``(degree + 1, nodes)`` (:class:`WPoly`).
"""

import math
from dataclasses import dataclass
from functools import cache

import numpy as np
from scipy.special import comb, roots_genlaguerre, roots_hermite, roots_laguerre

N_NODES = 12   # default nodes per dimension: exact for degree <= 2 N_NODES - 1 in each velocity
               # component and <= 4 N_NODES - 1 in g_n


@dataclass(frozen=True)
class Nodes:
    """Quadrature nodes of the two-particle integral: velocities and weights (prefactor included)."""

    c1x: np.ndarray
    c1y: np.ndarray
    c2x: np.ndarray
    c2y: np.ndarray
    g_n: np.ndarray
    weight: np.ndarray


@cache
def two_particle_nodes(n=N_NODES) -> Nodes:
    """Tensor rule for (2/pi) int dG dg_t int_0^inf dg_n g_n exp(-2G^2 - g^2/2) P (P polynomial)."""
    t, wt = roots_hermite(n)
    gx, wgx = t / math.sqrt(2), wt / math.sqrt(2)          # weight exp(-2 G_x^2)
    gt, wgt = t * math.sqrt(2), wt * math.sqrt(2)          # weight exp(-g_t^2/2)
    u0, w0 = roots_laguerre(n)                              # even part: int e^-u P_e(sqrt(2u)) du
    u1, w1 = roots_genlaguerre(n, 0.5)                      # odd part: sqrt 2 int u^1/2 e^-u P_o/g du
    g0, g1 = np.sqrt(2 * u0), np.sqrt(2 * u1)
    gn = np.concatenate([g0, -g0, g1, -g1])
    wgn = np.concatenate([w0 / 2, w0 / 2, math.sqrt(2) * w1 / (2 * g1), -math.sqrt(2) * w1 / (2 * g1)])
    Gx, Gy, Gt, Gn = np.meshgrid(gx, gx, gt, gn, indexing="ij")
    W = (wgx[:, None, None, None] * wgx[None, :, None, None] * wgt[None, None, :, None]
         * wgn[None, None, None, :]) * 2 / math.pi
    Gx, Gy, Gt, Gn, W = (a.ravel() for a in (Gx, Gy, Gt, Gn, W))
    # sigma = x_hat: g = (g_n, g_t); c1 = G + g/2, c2 = G - g/2
    return Nodes(Gx + Gn / 2, Gy + Gt / 2, Gx - Gn / 2, Gy - Gt / 2, Gn, W)


@cache
def one_particle_nodes(n=N_NODES):
    """(cx, cy, weight) for int dc phi(c) P(c), exact for degree <= 2n - 1 per component."""
    t, w = roots_hermite(n)
    cx, cy = np.meshgrid(t, t, indexing="ij")
    return cx.ravel(), cy.ravel(), (w[:, None] * w[None, :]).ravel() / math.pi


def one_particle(integrand, n=N_NODES) -> float:
    """int dc phi(c) integrand(cx, cy) (a polynomial), exactly."""
    cx, cy, w = one_particle_nodes(n)
    return float(np.sum(w * integrand(cx, cy)))


class WPoly:
    """Polynomials in ``w`` with one coefficient per quadrature node: ``coef[k]`` multiplies w^k."""

    __slots__ = ("coef",)

    def __init__(self, coef):
        self.coef = np.atleast_2d(coef)

    @classmethod
    def const(cls, values):
        return cls(np.asarray(values, dtype=float)[None, :])

    def __add__(self, other):
        other = _as_wpoly(other, self)
        n = max(len(self.coef), len(other.coef))
        out = np.zeros((n, self.coef.shape[1]))
        out[:len(self.coef)] += self.coef
        out[:len(other.coef)] += other.coef
        return WPoly(out)

    __radd__ = __add__

    def __sub__(self, other):
        return self + (-1.0) * _as_wpoly(other, self)

    def __rsub__(self, other):
        return _as_wpoly(other, self) - self

    def __mul__(self, other):
        if np.isscalar(other) or (isinstance(other, np.ndarray) and other.ndim == 1):
            return WPoly(self.coef * other)
        a, b = self.coef, other.coef
        out = np.zeros((len(a) + len(b) - 1, a.shape[1]))
        for i in range(len(a)):
            out[i:i + len(b)] += a[i] * b
        return WPoly(out)

    __rmul__ = __mul__


def _as_wpoly(x, like):
    if isinstance(x, WPoly):
        return x
    return WPoly(np.broadcast_to(np.asarray(x, dtype=float), like.coef.shape[1:])[None, :].copy())


def radial(poly_coef, x):
    """A polynomial in ``x = c^2`` (numpy coefficients, lowest first) at ``x`` (array or WPoly)."""
    out = 0.0 * x + poly_coef[-1]
    for a in poly_coef[-2::-1]:
        out = out * x + a
    return out


def collision_moments(psi, weight_sets, n=N_NODES) -> list:
    """Coefficients ``C[r, q]`` of ``beta^r Delta*^q`` in ``<psi | A>`` (module docstring), one
    array per weight function in ``weight_sets``.

    ``psi(cx, cy)`` returns the list of components of the test function; it is called with
    ``WPoly`` arguments (post-collision velocity ``c1' = (c1x - w, c1y)``) and must use only
    ``+ - *``.  Each ``weights(c1x, c1y, c2x, c2y)`` returns the matching list of weights ``A_i``
    (arrays at the nodes, pre-collision velocities).
    """
    nd = two_particle_nodes(n)
    post = psi(WPoly(np.stack([nd.c1x, -np.ones_like(nd.c1x)])), WPoly.const(nd.c1y))
    deg = max(len(p.coef) for p in post) - 1
    g_pow = nd.g_n[None, :] ** np.arange(deg + 1)[:, None]
    results = []
    for weights in weight_sets:
        # sum_i A_i (psi_i(c1') - psi_i(c1)) = sum_{k >= 1} P_k w^k;  w^k = sum_q C(k,q) (beta g_n)^(k-q) d^q
        pk = np.zeros((deg + 1, nd.g_n.size))
        for p, a in zip(post, weights(nd.c1x, nd.c1y, nd.c2x, nd.c2y)):
            pk[:len(p.coef)] += p.coef * a
        m = (pk * nd.weight) @ g_pow.T          # m[k, r] = sum_nodes weight P_k g_n^r
        out = np.zeros((deg + 1, deg + 1))
        for k in range(1, deg + 1):
            for q in range(k + 1):
                out[k - q, q] += comb(k, q) * m[k, k - q]
        results.append(out)
    return results


def evaluate(coef, alpha, d):
    """Value of a :func:`collision_moments` polynomial at (alpha, Delta*)."""
    return np.polynomial.polynomial.polyval2d((1 + np.asarray(alpha)) / 2, d, coef)


def derivative_d(coef):
    """Coefficients of the Delta*-derivative of a :func:`collision_moments` polynomial."""
    return np.polynomial.polynomial.polyder(coef, axis=1) if coef.shape[1] > 1 else np.zeros_like(coef)
