"""Accuracy against run time of the PDE schemes on the smooth checks: weno (SSP-RK3 and RK45)
beside fd, fv and spectral, measured in the same run.

    .venv/bin/python benchmarks/bench_pde_weno.py [--quick]

Writes ``benchmarks/results/bench_pde_weno.md``:

* linear: the Fig. 4 mode (amplitudes 0.1 x the seed's) to s = 100 against the linear theory
  ``confgas.theory.linear_modes`` (max relative error over fields and times);
* nonlinear: the smooth nonlinear case of ``tests/pde/test_pde_convergence.py`` (amplitudes up
  to 0.1, alpha = 0.9) to s = 20, max error of four mode amplitudes against spectral 48^2;

per scheme, solver and grid: error, measured order between successive grids, stepping time
(py-pde's solver profiler, compile time apart) and steps.  RK45 runs at tolerance 1e-11 (linear)
and 1e-12 (nonlinear), so the time error is below the space error; SSP-RK3 steps at 0.9 x its
positivity/stability bound.
"""

import argparse
import math
import sys

import numpy as np
from pde import trackers
from timing import write_table

from confgas.pde import ConfinedGasPDE, initial, make_grid, mode_amplitudes
from confgas.theory import linear_modes

RUNS = [("weno", "ssp-rk3"), ("weno", "runge-kutta"), ("fd", "runge-kutta"), ("fv", "runge-kutta"),
        ("spectral", "runge-kutta")]
L_NL = 40.0
K_NL = 2 * np.pi / L_NL
MODES_NL = [{"k": (K_NL, 0), "rho": 0.1, "w_perp": 0.08, "theta": 0.05j},
            {"k": (K_NL, 2 * K_NL), "w_par": 0.06, "theta": -0.04}]
PROBES_NL = [(K_NL, 0), (K_NL, 2 * K_NL), (2 * K_NL, 0), (0, 2 * K_NL)]
FIG4 = (0.9, 1e-3, 0.2, {"rho": 1e-4, "w_par": 1e-4, "w_perp": 1e-5, "theta": -1e-4})


def solve(pde, state, t_end, solver, tolerance, tracker=None):
    """(final state, stepping seconds, steps)."""
    out, info = pde.solve(state, t_end, tracker=tracker, solver=solver, adaptive=True, tolerance=tolerance,
                          ret_info=True)
    return out, float(info["controller"]["profiler"]["solver"]), int(info["solver"]["steps"])


def linear_case(scheme, solver, n):
    alpha, d0, k, amps = FIG4
    s = np.linspace(0, 100, 26)
    pde = ConfinedGasPDE(alpha, d0, scheme=scheme)
    grid = make_grid([2 * np.pi / k] * 2, (n, n))
    state = pde.project(initial.with_modes(grid, [dict(k=k, **amps)]))
    got = []
    tracker = trackers.CallbackTracker(lambda f, t: got.append(mode_amplitudes(f.data, grid, [k])[0]),
                                       interrupts=s[1] - s[0])
    _, seconds, steps = solve(pde, state, s[-1], solver, 1e-11, [tracker])
    m = linear_modes(alpha=alpha, delta_star0=d0, k=k, s=s, **amps)
    ref = m.amplitudes()
    got = np.array(got[: len(s)])
    return (np.abs(got - ref).max(axis=0) / np.abs(ref).max(axis=0)).max(), seconds, steps


def nonlinear_state(scheme, n):
    pde = ConfinedGasPDE(0.9, 1e-3, scheme=scheme)
    grid = make_grid([L_NL, L_NL], (n, n))
    return pde, grid, pde.project(initial.with_modes(grid, MODES_NL))


def nonlinear_case(scheme, solver, n, ref):
    pde, grid, state = nonlinear_state(scheme, n)
    out, seconds, steps = solve(pde, state, 20.0, solver, 1e-12)
    return np.abs(mode_amplitudes(out.data, grid, PROBES_NL) - ref).max(), seconds, steps


def table(title, rows):
    lines = [f"## {title}", "", "| scheme | solver | grid | error | order | stepping s | steps |",
             "|---|---|---|---|---|---|---|"]
    for (scheme, solver), results in rows.items():
        previous = None
        for n, (err, seconds, steps) in results:
            order = "" if previous is None else f"{math.log(previous[1] / err) / math.log(n / previous[0]):.2f}"
            lines.append(f"| {scheme} | {solver} | {n}^2 | {err:.3g} | {order} | {seconds:.2f} | {steps} |")
            previous = (n, err)
    return lines + [""]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer grids")
    args = parser.parse_args()
    grids = {"weno": [16, 24, 32], "fd": [16, 32, 64], "fv": [16, 32, 64], "spectral": [8, 12, 16]}
    if args.quick:
        grids = {k: v[:2] for k, v in grids.items()}
    for scheme, solver in RUNS:                       # compile (and warm) every kernel first
        pde, _, state = nonlinear_state(scheme, 8)
        solve(pde, state, 0.1, solver, 1e-6)
    pde, grid, state = nonlinear_state("spectral", 48)
    out, _, _ = solve(pde, state, 20.0, "runge-kutta", 1e-13)
    ref = mode_amplitudes(out.data, grid, PROBES_NL)
    linear, nonlinear = {}, {}
    for scheme, solver in RUNS:
        linear[scheme, solver] = [(n, linear_case(scheme, solver, n)) for n in grids[scheme]]
        nonlinear[scheme, solver] = [(n, nonlinear_case(scheme, solver, n, ref)) for n in grids[scheme]]
        print(scheme, solver, linear[scheme, solver], nonlinear[scheme, solver], flush=True)
    lines = ["# PDE schemes on the smooth checks (benchmarks/bench_pde_weno.py)", "",
             ("Same machine, same run; only ratios carry over.  Error: max relative error of the Fig. 4 mode "
             "against linear theory to s = 100 (amplitudes 0.1 x the seed's; the nonlinear part is ~4e-6), "
             "and max absolute error of four mode amplitudes of the nonlinear case at s = 20 against "
             "spectral 48^2."), ""]
    lines += table("Linear: Fig. 4 mode to s = 100", linear)
    lines += table("Nonlinear: amplitudes up to 0.1 to s = 20", nonlinear)
    write_table("bench_pde_weno.md", lines)


if __name__ == "__main__":
    sys.exit(main())
