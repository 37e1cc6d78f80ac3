"""Fixtures of the theory tests: a Monte Carlo integrator of Delta-model collision integrals that
applies the MD's own collision rule (independent of the quadrature it checks)."""

import math

import numpy as np
import pytest

from confgas.md.collision import collide


def _mc_collision_integral(psi, weights, alpha, d, samples=1_000_000, seed=0, with_normal=False):
    """(mean, standard error) of int dc1 dc2 phi phi int dsigma Theta |g.n| sum_i A_i [psi_i(c1') - psi_i(c1)].

    c1, c2 ~ phi (Gaussian, variance 1/2 per component), n_hat uniform on the circle, the pair
    collides if approaching (MD convention g.n < 0) and c1' comes from confgas.md.collision.collide
    (the Delta rule with Delta* = d in units of v0).  ``psi(cx, cy)`` and ``weights(c1x, c1y, c2x,
    c2y)`` (``weights(c1x, c1y, c2x, c2y, nx, ny)`` if ``with_normal``) return lists of arrays.
    """
    rng = np.random.default_rng(seed)
    c = rng.normal(0.0, math.sqrt(0.5), size=(2 * samples, 2))
    th = rng.uniform(0, 2 * math.pi, samples)
    nx, ny = np.cos(th), np.sin(th)
    i, j = np.arange(samples), samples + np.arange(samples)
    post = c.copy()
    g_n = collide.py_func(post, i, j, nx, ny, alpha, d)
    rate = 2 * math.pi * np.where(g_n < 0, -g_n, 0.0)
    amps = weights(c[i, 0], c[i, 1], c[j, 0], c[j, 1], *((nx, ny) if with_normal else ()))
    before, after = psi(c[i, 0], c[i, 1]), psi(post[i, 0], post[i, 1])
    x = rate * sum(a * (p1 - p0) for a, p0, p1 in zip(amps, before, after))
    return float(np.mean(x)), float(np.std(x) / math.sqrt(samples))


@pytest.fixture
def mc_collision_integral():
    return _mc_collision_integral
