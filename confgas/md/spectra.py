"""Fourier components of the particle fields at many wavevectors at once (docs/md.md#fourier-components).

For disks at ``r_j`` with velocities ``v_j`` in a periodic box of side L, at the lattice wavevectors
``k = 2 pi m/L`` (m integer pairs):

    n_k = sum_j exp(-i k.r_j),    J_k = sum_j v_j exp(-i k.r_j),    E_k = sum_j (|v_j|^2/2) exp(-i k.r_j)

All four come from one non-uniform FFT of type 1 (FINUFFT, Barnett, Magland & af Klinteberg, SIAM J. Sci.
Comput. 41, C479 (2019)): the strengths are spread onto a fine grid and transformed, O(N + K log K) for K
modes instead of the O(N K) of the direct sum, to the relative accuracy ``eps``.  A :class:`Spectra` keeps
the transform's plan for one box and set of modes, so a trajectory pays the set-up once; from a tolerance of
``SINGLE_EPS`` up it runs in single precision.
"""

import math

import numpy as np

from ..params import check_int, check_range

EPS = 1e-9    # FINUFFT's tolerance, relative to sum |c_j| ~ N: an error of 1e-9 N, 1e-7 of a mode's thermal
              # size sqrt(N) at N = 1e4 (1e-12 costs 1.6-2x as much at N = 2e4, benchmarks/bench_spectra.py)
SINGLE_EPS = 1e-5  # from this tolerance up, the transform runs in single precision: 2x faster at N = 2e4
                   # (an error of 1e-5 N is still 1e-3 of a mode's thermal size sqrt(N) at N = 1e4)


def lattice(box, k_max) -> np.ndarray:
    """Integer pairs m of the half plane (m_x > 0, or m_x = 0 < m_y) with 0 < |2 pi m/L| <= k_max, sorted by
    |m| (k_max in the units of 1/box)."""
    check_range("k_max", k_max, 0.0, lo_open=True)
    h = int(k_max * box / (2 * math.pi))
    ms = [(mx, my) for mx in range(h + 1) for my in range(-h, h + 1)
          if (mx > 0 or my > 0) and (2 * math.pi / box) ** 2 * (mx * mx + my * my) <= k_max**2 * (1 + 1e-12)]
    ms.sort(key=lambda m: (m[0] ** 2 + m[1] ** 2, m[1] != 0, m))
    return np.array(ms, dtype=np.int64).reshape(-1, 2)


class Spectra:
    """Fourier components (module docstring) at the lattice modes ``m`` (K, 2) of a box of side ``box``.

    ``spectra(positions, velocities)`` returns the complex array (K, 4) of ``(n_k, J_x, J_y, E_k)``.
    ``threads``: FINUFFT's OpenMP threads.  One by default: MD ensembles run a process per core, and FINUFFT's
    default (every core) then oversubscribes them; measured at N = 2e4, K = 24 on the 2-core machine under
    load, 177 ms wall per call with two threads against 37 ms with one (8.6x less CPU time).
    """

    def __init__(self, box, m, eps=EPS, threads=1):
        import finufft  # compiled library, loaded only when spectra are taken

        self.box = float(check_range("box", box, 0.0, lo_open=True))
        self.m = np.asarray(m, dtype=np.int64).reshape(-1, 2)
        if len(self.m) == 0:
            raise ValueError("m: no modes given")
        self.half = int(np.abs(self.m).max())
        size = 2 * self.half + 1
        self._index = (self.m[:, 0] + self.half, self.m[:, 1] + self.half)
        eps = float(check_range("eps", eps, 1e-15, 1e-2))
        self._real = np.float32 if eps >= SINGLE_EPS else np.float64
        threads = check_int("threads", threads, 1)
        self._plan = finufft.Plan(1, (size, size), n_trans=4, eps=eps, isign=-1, nthreads=threads,
                                  dtype="complex64" if self._real is np.float32 else "complex128")

    def __call__(self, positions, velocities) -> np.ndarray:
        pos = np.ascontiguousarray(positions, dtype=float)
        vel = np.asarray(velocities, dtype=float)
        scale = 2 * math.pi / self.box
        self._plan.setpts(*(np.ascontiguousarray(pos[:, a] * scale, dtype=self._real) for a in range(2)))
        strengths = np.empty((4, len(pos)), dtype=np.complex64 if self._real is np.float32 else complex)
        strengths[0] = 1.0
        strengths[1] = vel[:, 0]
        strengths[2] = vel[:, 1]
        strengths[3] = 0.5 * np.sum(vel * vel, axis=1)
        grid = self._plan.execute(strengths)           # (4, size, size), modes -half .. half per axis
        return grid[:, self._index[0], self._index[1]].T.astype(complex)
