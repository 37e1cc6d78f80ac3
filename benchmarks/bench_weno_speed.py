"""Speed of the weno scheme on the seed's clustering run (alpha = 0.7, n = 0.05, N = 2000, MD seed
1, PDE from the MD at tau = 10): ssp-rk3 against the split solver confgas-ssp-rk3-rkl2.

    .venv/bin/python benchmarks/bench_weno_speed.py [--grids 64 128] [--s 1.0]

Per grid and solver: CPU and wall seconds, steps and mean RKL2 stages over s in [0, S] from the
MD start (compilation excluded), the CPU seconds projected to the whole run (tau 10 -> 150) in
proportion, which limit sets ssp-rk3's step at the start (positivity/advective or diffusive), and
the CPU milliseconds per kernel call.  Writes ``benchmarks/results/bench_weno_speed.md``.
"""

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from confgas.analysis import spontaneous
from confgas.analysis.md_data import read_md, s_of_tau
from confgas.pde import ConfinedGasPDE, initial, make_grid, ssp, weno
from confgas.pde import equations as eq

RESULTS = Path(__file__).parent / "results"


def start(n, workdir):
    """(pde, state, s_end) of the seed-1 run on n^2."""
    sec = {**spontaneous.DEFAULTS, "seed": 1, "snapshots": []}
    sec.pop("pde")
    md_path = spontaneous.run_md(sec, 0.7, spontaneous.SEED_DELTA_STAR, Path(workdir))
    md = read_md(md_path)
    box_l = md.box * sec["density"]
    fields, d_start = spontaneous.start_fields(md_path, {**sec, "pde": {"grid": [n, n]}}, box_l)
    tau = md.tau[md.tau >= sec["tau_start"] - 1e-9]
    pde = ConfinedGasPDE(0.7, d_start, scheme="weno")
    grid = make_grid([box_l, box_l], (n, n))
    return pde, initial.from_primitives(grid, *fields), float(s_of_tau(0.7, d_start, tau - tau[0])[-1])


def kernel_ms(pde, state):
    """CPU ms per call of the kernels at the start state."""
    u, grid = state.data.copy(), state.grid
    dx, dy = grid.discretization
    d_h = pde.delta_h(0.0)
    z, kd, out = eq.reference_rate(d_h, pde.kernel_data), pde.kernel_data, np.empty_like(u)
    calls = {"rate (all parts)": (weno.rhs, (u, out, dx, dy, d_h, z, kd, weno.ALL)),
             "rate (Euler part)": (weno.rhs, (u, out, dx, dy, d_h, z, kd, weno.EULER)),
             "rate (dissipative part)": (weno.rhs, (u, out, dx, dy, d_h, z, kd, weno.DISSIPATIVE)),
             "limited Euler step (Euler part)": (weno.positive_euler_step, (u, -0.9, dx, dy, d_h, z, kd, out,
                                                                             weno.EULER)),
             "step bounds": (weno.step_bounds, (u, dx, dy, d_h, z, kd))}
    result = {}
    for name, (f, args) in calls.items():
        f(*args)
        c = time.process_time()
        for _ in range(10):
            f(*args)
        result[name] = (time.process_time() - c) * 100
    _, _, advective, diffusive = weno.step_bounds(u, dx, dy, d_h, z, kd)
    result["limits"] = (advective, weno.DIFFUSION_NUMBER * diffusive)
    return result


def timed(pde, state, s_end, solver):
    pde.solve(state, 1e-3, tracker=None, solver=solver)            # compile
    wall, cpu = time.perf_counter(), time.process_time()
    _, info = pde.solve(state, s_end, tracker=None, solver=solver, ret_info=True)
    stages = info["solver"].get("rkl_stages")
    return dict(cpu=time.process_time() - cpu, wall=time.perf_counter() - wall, steps=int(info["solver"]["steps"]),
                stages=float(stages.mean) if stages is not None else float("nan"))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[64, 128])
    parser.add_argument("--s", type=float, default=1.0, help="length of the measured interval in s")
    args = parser.parse_args()
    lines = ["# weno speed on the seed's clustering run (benchmarks/bench_weno_speed.py)", "",
             f"MD seed 1 (N = 2000, n = 0.05, alpha = 0.7), PDE from tau = 10; measured over s in [0, {args.s:g}] "
             "(compilation excluded), projected to the whole run (tau 10 -> 150) in proportion (a lower bound: "
             "the cluster flows later shorten the step). Shared 2-core machine, nice 15: CPU seconds carry over, "
             "wall seconds depend on the load.", "",
             "| grid | solver | CPU s | wall s | steps | RKL2 stages/step | projected CPU s (whole run) |",
             "|---|---|---|---|---|---|---|"]
    kernels = {}
    with tempfile.TemporaryDirectory() as work:
        for n in args.grids:
            pde, state, s_end = start(n, work)
            kernels[n] = kernel_ms(pde, state)
            for label, solver in (("ssp-rk3", "ssp-rk3"), ("split (ssp-rk3-rkl2)", ssp.solver_class(split=True))):
                r = timed(pde, state, args.s, solver)
                print(n, label, json.dumps(r), flush=True)
                lines.append(f"| {n}^2 | {label} | {r['cpu']:.2f} | {r['wall']:.2f} | {r['steps']} | "
                             f"{r['stages']:.1f} | {r['cpu'] * s_end / args.s:.0f} |")
    lines += ["", "CPU ms per kernel call at the start state, and the two step limits of ssp-rk3 there "
              "(positivity/advective: 1/max(2 r_x + 2 r_y + r_S); diffusive: 0.15 h^2/max(nu, chi)):", "",
              "| grid | " + " | ".join(k for k in kernels[args.grids[0]] if k != "limits")
              + " | advective limit | diffusive limit |", "|---|" + "---|" * (len(kernels[args.grids[0]]) + 1)]
    for n, k in kernels.items():
        lines.append(f"| {n}^2 | " + " | ".join(f"{v:.2f}" for key, v in k.items() if key != "limits")
                     + f" | {k['limits'][0]:.3g} | {k['limits'][1]:.3g} |")
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "bench_weno_speed.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    sys.exit(main())
