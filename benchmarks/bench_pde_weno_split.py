"""The smooth checks of ``bench_pde_weno.py`` (error, order, stepping time) for weno with the split
solver ``confgas-ssp-rk3-rkl2`` beside ssp-rk3, in the same run.

    .venv/bin/python benchmarks/bench_pde_weno_split.py

Writes ``benchmarks/results/bench_pde_weno_split.md``.
"""

import sys

import bench_pde_weno as bench

from confgas.pde import mode_amplitudes, ssp

SOLVERS = {"ssp-rk3": "ssp-rk3", "ssp-rk3-rkl2 (split)": ssp.solver_class(split=True)}
GRIDS = [16, 24, 32]


def main():
    for solver in SOLVERS.values():                  # compile (and warm) the kernels first
        pde, _, state = bench.nonlinear_state("weno", 8)
        bench.solve(pde, state, 0.1, solver, 1e-6)
    pde, grid, state = bench.nonlinear_state("spectral", 48)
    out, _, _ = bench.solve(pde, state, 20.0, "runge-kutta", 1e-13)
    ref = mode_amplitudes(out.data, grid, bench.PROBES_NL)
    linear, nonlinear = {}, {}
    for label, solver in SOLVERS.items():
        linear["weno", label] = [(n, bench.linear_case("weno", solver, n)) for n in GRIDS]
        nonlinear["weno", label] = [(n, bench.nonlinear_case("weno", solver, n, ref)) for n in GRIDS]
        print(label, linear["weno", label], nonlinear["weno", label], flush=True)
    lines = ["# weno on the smooth checks: split solver beside ssp-rk3 (benchmarks/bench_pde_weno_split.py)", "",
             "The cases and error measures of bench_pde_weno.md (same machine, same run; only ratios carry over). "
             "Both solvers step at 0.9 x their bound: ssp-rk3 at the positivity and diffusive limits, the split "
             "solver at twice the positivity limit of the Euler part (SSP(4,3)) with RKL2 for the dissipation, so "
             "its second-order splitting error shows where the step is large (coarse grids, dt ~ h).", ""]
    lines += bench.table("Linear: Fig. 4 mode to s = 100", linear)
    lines += bench.table("Nonlinear: amplitudes up to 0.1 to s = 20", nonlinear)
    (bench.RESULTS / "bench_pde_weno_split.md").write_text("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
