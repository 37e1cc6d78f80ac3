"""Cost of fluctuating hydrodynamics against the deterministic solvers, in the same run.

    .venv/bin/python benchmarks/bench_fluctuating.py [--grids 16 32 64] [--s 20]

The nonlinear case of ``bench_pde_scale`` (alpha = 0.8, two modes of amplitude 0.2, box 10 l) to
``s``, on each grid: (a) ``solver = "fluctuating"`` with the local-equilibrium noise in every
resolved mode at n* = 1e-5 (the cost does not depend on n*; 0.05 would put fewer than one particle
in a cell of the finer grids); (b) the same solver and steps without noise; (c) the deterministic
default, IMEX ``ext5`` at tolerance 1e-7 (adaptive); and in the finite-volume scheme (d) ``weno`` with
the face noise, ``ssp-rk3-rkl2`` adaptive (the noise's step limit), against (e) the same solver without
noise (the advective step), and (f) with the noise in |k| <= 3 k_min only (the scene
``ensemble_spontaneous_fh``: the step limit of the band). CPU seconds of ``solve`` (Numba caches warm: one
untimed run first).
Writes ``benchmarks/results/bench_fluctuating.md``.
"""

import argparse
import math
import time

import numpy as np
from timing import write_table

from confgas.pde import ConfinedGasPDE, initial, make_grid
from confgas.pde.noise import Noise

K = 2 * math.pi / 10.0


def state(grid):
    return initial.with_modes(grid, [dict(k=K, rho=0.2, w_perp=0.2), dict(k=[0.0, K], w_par=0.2)])


KINDS = {   # name: (scheme, noise, solve options)
    "fh": ("spectral", True, dict(solver="fluctuating", adaptive=False, dt=0.05)),
    "nonoise": ("spectral", False, dict(solver="fluctuating", adaptive=False, dt=0.05)),
    "imex": ("spectral", False, dict(solver="imex", tolerance=1e-7)),
    "weno-fh": ("weno", True, dict(solver="ssp-rk3-rkl2")),
    "weno-band": ("weno", 3 * K + 1e-9, dict(solver="ssp-rk3-rkl2")),
    "weno": ("weno", False, dict(solver="ssp-rk3-rkl2")),
}


def solve(n, s_end, kind):
    grid = make_grid([10.0, 10.0], (n, n))
    scheme, noisy, options = KINDS[kind]
    k_max = noisy if noisy is not True else None         # a number: band-limited noise |k| <= k_max
    pde = ConfinedGasPDE(0.8, 1e-3, scheme=scheme, fluctuations=Noise(1e-5, seed=1, k_max=k_max) if noisy else None)
    start = time.process_time()
    _, info = pde.solve(state(grid), s_end, tracker=None, ret_info=True, **options)
    return time.process_time() - start, int(info["solver"]["steps"])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[16, 32, 64])
    parser.add_argument("--s", type=float, default=20.0)
    args = parser.parse_args()
    rows = []
    for n in args.grids:
        for kind in KINDS:
            solve(n, 1.0, kind)                              # warm-up (Numba cache, table)
        times = {kind: solve(n, args.s, kind) for kind in KINDS}
        rows.append((n, times))
        print(n, times, flush=True)
    lines = [f"# Fluctuating hydrodynamics: cost against the deterministic solvers (s = {args.s:g})", "",
             "Case of bench_pde_scale (alpha 0.8, modes of 0.2, box 10 l); fluctuating: dt = 0.05, noise at "
             "n* = 1e-5 in every resolved mode; CPU s of solve, one process, same run.", "",
             "| grid | FH s (steps) | no noise s | IMEX ext5 s (steps) | FH / no noise | FH / IMEX |",
             "|---|---|---|---|---|---|"]
    for n, t in rows:
        (fh, fh_steps), (nn, _), (im, im_steps) = t["fh"], t["nonoise"], t["imex"]
        lines.append(f"| {n}^2 | {fh:.2f} ({fh_steps}) | {nn:.2f} | {im:.2f} ({im_steps}) | {fh / nn:.2f} | "
                     f"{fh / im:.2f} |")
    lines += ["", "Finite volume (weno, ssp-rk3-rkl2 adaptive; noise at n* = 1e-5 on every face, or in |k| <= 3 "
              "k_min):",
              "", "| grid | FH s (steps) | band FH s (steps) | deterministic s (steps) | FH / det. | band FH / det. |",
              "|---|---|---|---|---|---|"]
    for n, t in rows:
        (fh, fh_steps), (band, band_steps), (det, det_steps) = t["weno-fh"], t["weno-band"], t["weno"]
        lines.append(f"| {n}^2 | {fh:.2f} ({fh_steps}) | {band:.2f} ({band_steps}) | {det:.2f} ({det_steps}) | "
                     f"{fh / det:.2f} | {band / det:.2f} |")
    write_table("bench_fluctuating.md", lines)
    return np.array([[t["fh"][0] / t["nonoise"][0] for _, t in rows],
                     [t["weno-fh"][0] / t["weno"][0] for _, t in rows],
                     [t["weno-band"][0] / t["weno"][0] for _, t in rows]])


if __name__ == "__main__":
    main()
