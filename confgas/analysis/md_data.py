"""Reading MD runs for comparison: canonical mode amplitudes on the theory's time axis s.

Time axis, two mappings of a measured MD sample to the theory's time ``s``:

* by collisions (default): the MD counts collisions per particle ``tau``; the dilute theory has
  ``dtau/ds = sqrt(2 pi)(1 - a2/16)`` (docs/theory.md#homogeneous-state), and :func:`s_of_tau` gives the ``s`` at which
  the
  homogeneous theory has had as many collisions.  At density ``n`` the contact value ``chi(n)``
  (:func:`confgas.theory.enskog.density_factors`, 1.065 at n = 0.05) raises the collision rate per unit
  of the seed's (2.15) time, so that time is ``s / chi``; cooling per collision is the same to Enskog
  order (docs/enskog.md#homogeneous-state).
* by temperature: :func:`s_of_temperature` gives the ``s`` at which ``T_H(s)/T_H(0)`` equals the
  MD's measured ``T(tau)/T(0)``, so the homogeneous state (Delta*) is matched exactly whatever the
  MD's cooling per collision (it lags the dilute theory by ~2 collisions per particle at
  n = 0.05); it needs T to stay clear of its steady plateau, where the inversion is ill-posed.
"""

import math
from dataclasses import dataclass

import h5py
import numpy as np

from ..theory import homogeneous
from .modes import from_md_observables


def s_of_tau(alpha, delta_star0, tau):
    """Theory time s with tau(s) = ``tau`` collisions per particle (monotone inversion)."""
    tau = np.asarray(tau, dtype=float)
    s_max = 1.05 * tau.max() / (math.sqrt(2 * math.pi) * 0.9) + 1.0
    grid = np.linspace(0.0, s_max, 20 * int(s_max) + 201)
    h = homogeneous(alpha, delta_star0, grid)
    if h.tau[-1] < tau.max():
        raise RuntimeError("s_of_tau: homogeneous grid too short")   # cannot happen: rate >= 0.9 sqrt(2 pi)
    return np.interp(tau, h.tau, grid)


def cooling_ratio(temperature):
    """``T(tau)/T(tau_0)`` of an MD temperature series, made non-increasing by its running minimum: a sample
    where the MD's temperature fluctuates up (near the steady plateau) holds a model's clock instead of turning
    it back."""
    temperature = np.asarray(temperature, dtype=float)
    return np.minimum.accumulate(temperature / temperature[0])


def s_of_temperature(alpha, delta_star0, t_ratio, s_max=None):
    """Theory time s with T_H(s)/T_H(0) = ``t_ratio`` (monotone inversion, docs/theory.md#homogeneous-state)."""
    t_ratio = np.asarray(t_ratio, dtype=float)
    s_max = s_max or 50.0
    while True:
        grid = np.linspace(0.0, s_max, 20 * int(s_max) + 201)
        h = homogeneous(alpha, delta_star0, grid)
        lo, hi = np.sort(h.T_ratio[[0, -1]])
        if lo <= t_ratio.min() and t_ratio.max() <= hi or s_max > 1e4:
            break
        s_max *= 2
    order = np.argsort(h.T_ratio)
    if not (h.T_ratio[order[0]] <= t_ratio.min() and t_ratio.max() <= h.T_ratio[order[-1]]):
        raise ValueError(f"s_of_temperature: T/T(0) in [{t_ratio.min():.4g}, {t_ratio.max():.4g}] is not reached "
                         f"by the homogeneous theory (its range up to s = {s_max:g}: "
                         f"[{h.T_ratio.min():.4g}, {h.T_ratio.max():.4g}]); use time_axis = 'collisions'")
    return np.interp(t_ratio, h.T_ratio[order], grid[order])


def densest_cell(positions, box, cells):
    """The largest n/n_H of the particles ``positions`` (N, 2) in a periodic square box of side ``box``, counted in
    ``cells`` x ``cells`` square cells (the MD's clusters at the scale box/cells)."""
    counts, _, _ = np.histogram2d(np.mod(positions[:, 0], box), np.mod(positions[:, 1], box), bins=int(cells),
                                  range=[[0.0, box], [0.0, box]])
    return float(counts.max() * cells**2 / len(positions))


@dataclass(frozen=True)
class MDRun:
    """Observables of one MD run file."""

    n_particles: int
    box: float
    tau: np.ndarray
    temperature: np.ndarray
    a2: np.ndarray
    modes_x: np.ndarray     # (n_samples, 4) canonical amplitudes at k_min along x
    modes_y: np.ndarray     # idem along y

    def modes(self, direction):
        return self.modes_x if direction == "x" else self.modes_y


def read_md(path) -> MDRun:
    """Canonical amplitudes (FIELDS of :mod:`confgas.analysis.modes`) and T, a2, tau of a run."""
    with h5py.File(path, "r") as h5:
        obs = h5["observables"]
        sums = {name: obs["modes"][name]["value"][()] for name in obs["modes"]}
        box = float(h5["particles/all/box/edges"][0])
        n = int(h5["parameters"].attrs["N"])
        return MDRun(n, box, obs["collisions_per_particle/value"][()], obs["temperature/value"][()],
                     obs["a2/value"][()], from_md_observables(sums, n, "x"), from_md_observables(sums, n, "y"))
