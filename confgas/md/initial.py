"""Initial states: random non-overlapping disks, Gaussian velocities, an optional imposed mode.

The seed's MD (Sec. 4) starts from uniformly distributed disks with Gaussian velocities. To compare
MD with the linear theory (seed (2.18)-(2.20)) and the PDE on one Fourier mode, a macroscopic
perturbation ``amplitude * cos(k . r)`` can be imposed on the density ``rho`` (2.12), the velocity
``w_par`` / ``w_perp`` along ``k_hat`` / ``z_hat x k_hat`` in units of ``v0(0)`` (2.13), or the
temperature ``theta`` (2.14), with ``k = harmonic * 2 pi / L`` along ``x`` or ``y``.
"""

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..params import check_int, check_positive, check_range
from ..theory.linear import MODE_FIELDS

# Random sequential placement jams near packing fraction 0.547; stay well below it.
MAX_DENSITY = 0.5
FIELDS = MODE_FIELDS


@dataclass(frozen=True)
class ImposedMode:
    """A Fourier mode ``amplitude * cos(k . r)`` of one hydrodynamic field at t = 0."""

    field: str
    amplitude: float
    direction: str = "x"
    harmonic: int = 1

    def __post_init__(self):
        if self.field not in FIELDS:
            raise ValueError(f"mode field = {self.field!r} must be one of {FIELDS}")
        if self.direction not in ("x", "y"):
            raise ValueError(f"mode direction = {self.direction!r} must be 'x' or 'y'")
        check_int("mode harmonic", self.harmonic, 1)
        limit = 1.0 if self.field in ("rho", "theta") else math.inf
        check_range("mode amplitude", self.amplitude, -limit, limit, lo_open=True, hi_open=True)

    def phase(self, positions, box):
        """``k . r`` for every particle."""
        axis = 0 if self.direction == "x" else 1
        return 2 * math.pi * self.harmonic * positions[:, axis] / box


@njit(cache=True)
def _place(candidates, box, n, out, placed, head, nxt, ncell):
    """Accept candidates that overlap no disk placed so far (cell grid of side >= 1)."""
    w = box / ncell
    for k in range(candidates.shape[0]):
        if placed == n:
            break
        x, y = candidates[k, 0], candidates[k, 1]
        cx, cy = min(int(x / w), ncell - 1), min(int(y / w), ncell - 1)
        free = True
        for ix in range(cx - 1, cx + 2):
            for iy in range(cy - 1, cy + 2):
                q = head[(ix % ncell) + ncell * (iy % ncell)]
                while q >= 0 and free:
                    dx = x - out[q, 0]
                    dy = y - out[q, 1]
                    dx -= box * round(dx / box)
                    dy -= box * round(dy / box)
                    free = dx * dx + dy * dy >= 1.0
                    q = nxt[q]
        if free:
            out[placed, 0], out[placed, 1] = x, y
            c = cx + ncell * cy
            nxt[placed], head[c] = head[c], placed
            placed += 1
    return placed


def random_positions(n, box, rng, mode=None):
    """``n`` non-overlapping unit disks in a periodic square of side ``box``, uniform or with an
    imposed density mode (candidates thinned with probability ``(1 + A cos k.r)/(1 + |A|)``)."""
    ncell = max(1, int(box))
    out = np.empty((n, 2))
    head, nxt = np.full(ncell * ncell, -1, np.int64), np.empty(n, np.int64)
    placed, drawn = 0, 0
    while placed < n:
        if drawn > 200 * n + 10_000:
            raise ValueError(
                f"density = {n / box**2:g}: could not place {n} disks without overlap; "
                f"use density <= {MAX_DENSITY}"
            )
        cand = rng.uniform(0.0, box, size=(max(n - placed, 64) * 2, 2))
        drawn += cand.shape[0]
        if mode is not None and mode.field == "rho":
            keep = rng.uniform(size=len(cand)) * (1 + abs(mode.amplitude))
            cand = cand[keep < 1 + mode.amplitude * np.cos(mode.phase(cand, box))]
        placed = _place(cand, box, n, out, placed, head, nxt, ncell)
    return out


def gaussian_velocities(n, temperature, rng):
    """Maxwellian velocities (m = 1) with zero total momentum, rescaled to exactly ``temperature``
    (T = sum |v|^2 / 2N)."""
    v = rng.normal(size=(n, 2))
    v -= v.mean(axis=0)
    return v * math.sqrt(temperature / (0.5 * np.mean(np.sum(v * v, axis=1))))


def impose_velocity_mode(positions, velocities, box, temperature, mode):
    """Return velocities carrying the imposed ``w_par``, ``w_perp`` or ``theta`` mode
    (zero total momentum is restored; a ``rho`` mode lives in the positions)."""
    if mode is None or mode.field == "rho":
        return velocities
    v = velocities.copy()
    c = np.cos(mode.phase(positions, box))
    if mode.field == "theta":
        v *= np.sqrt(1 + mode.amplitude * c)[:, None]
    else:  # w_par along k_hat, w_perp along z_hat x k_hat (+y for k along x, -x for k along y)
        along = 0 if mode.direction == "x" else 1
        axis, sign = (along, 1.0) if mode.field == "w_par" else (1 - along, 1.0 - 2.0 * along)
        v[:, axis] += sign * mode.amplitude * math.sqrt(2 * temperature) * c
    return v - v.mean(axis=0)


def random_state(n, density, temperature, seed, mode=None):
    """Positions, velocities and box side for ``n`` disks at number density ``density`` and
    temperature ``temperature``, reproducible from ``seed``."""
    n = check_int("N", n, 2)
    density = float(check_range("density", density, 0.0, MAX_DENSITY, lo_open=True))
    temperature = float(check_positive("T0", temperature))
    box = math.sqrt(n / density)
    rng = np.random.default_rng(seed)
    positions = random_positions(n, box, rng, mode)
    velocities = impose_velocity_mode(positions, gaussian_velocities(n, temperature, rng), box, temperature, mode)
    return positions, velocities, box
