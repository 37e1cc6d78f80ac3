"""Speed of the weno scheme on the seed's clustering run (alpha = 0.7, n = 0.05, N = 2000, MD seed
1, PDE from the MD at tau = 10): the split solver confgas-ssp-rk3-rkl2 of this tree against a
baseline revision, measured in the same run.

    .venv/bin/python benchmarks/bench_weno_speed.py [--grids 64 128] [--s 1.0] [--baseline REV]
                                                    [--whole 64 128 [--together]]

The MD start is coarse-grained once; each version (this tree, and ``git archive REV confgas``,
default the revision before the fast kernels) runs in a subprocess of its own, alternately per grid
so both see the same load.  Per grid and version: CPU ms per kernel call at the start state (and
per cell), and the split solver over s in [0, S] (compilation excluded): CPU and wall seconds,
steps, rejected steps, RKL2 stages per step, P fallbacks, the share of CPU in H (limited Euler
steps) and P (RKL2), and which limit sets the step (the positivity bound of H; the diffusive
forward-Euler limit sets only the RKL2 stage count).  ``--whole``: the whole run (tau 10 -> 150)
of both versions on those grids, interrupted as the convergence runs sample it (``--together``: both
at the same time, one process per core, the load of a sweep).  Writes
``benchmarks/results/bench_weno_speed.md``.
"""

import argparse
import collections
import inspect
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import write_table

ROOT = Path(__file__).resolve().parent.parent
BASELINE = "32a4286"       # the last revision with the cell-by-cell kernels and SSP(4,3)


def prepare(n, workdir):
    """The seed-1 start on n^2 into ``workdir/start<n>.npz`` (fields, Delta*, box, s_end)."""
    from confgas.analysis import convergence, spontaneous

    sec = {**spontaneous.DEFAULTS, "seed": 1, "snapshots": []}
    sec.pop("pde")
    md_path = spontaneous.run_md(sec, 0.7, spontaneous.SEED_DELTA_STAR, Path(workdir) / "seed1")
    fields, d_start, box_l, s_end = convergence.start_case(md_path, sec, 0.7, n)
    path = Path(workdir) / f"start{n}.npz"
    np.savez(path, fields=np.asarray(fields), d_start=d_start, box_l=box_l, s_end=s_end)
    return path


def _clock(owner, name, part, spent):
    """Replace ``owner.name`` by a wrapper adding its CPU seconds to ``spent[part]``."""
    f = getattr(owner, name)

    def timed(*args, **kwargs):
        c = time.process_time()
        try:
            return f(*args, **kwargs)
        finally:
            spent[part] += time.process_time() - c
    setattr(owner, name, timed)


def _start(start):
    from confgas.pde import ConfinedGasPDE, initial, make_grid

    data = np.load(start)
    n = data["fields"].shape[-1]
    pde = ConfinedGasPDE(0.7, float(data["d_start"]), scheme="weno")
    return data, n, pde, initial.from_primitives(make_grid([float(data["box_l"])] * 2, (n, n)), *data["fields"])


def whole(start):
    """The whole run (tau 10 -> 150) with the split solver, interrupted every 0.25 in s as
    :func:`confgas.analysis.convergence.run_case` samples it (compilation excluded)."""
    from pde import trackers

    from confgas.pde import ssp

    data, n, pde, state = _start(start)
    solver = ssp.solver_class(split=True)
    pde.solve(state, 1e-3, tracker=None, solver=solver)
    wall, cpu = time.perf_counter(), time.process_time()
    _, info = pde.solve(state, float(data["s_end"]), solver=solver, ret_info=True,
                        tracker=trackers.CallbackTracker(lambda field, t: None, interrupts=0.25))
    i = info["solver"]
    return dict(n=n, cpu=time.process_time() - cpu, wall=time.perf_counter() - wall, steps=int(i["steps"]),
                rejected=int(i["rejected"]), fallbacks=int(i["p_fallbacks"]), stages=float(i["rkl_stages"].mean))


def worker(start, s_end):
    """Kernel and solver timings of the importable confgas (either kernel API) at ``start``."""
    from confgas.pde import equations as eq
    from confgas.pde import rkl, ssp, weno

    data, n, pde, state = _start(start)
    u, (dx, dy) = state.data.copy(), state.grid.discretization
    d_h, kd, out = pde.delta_h(0.0), pde.kernel_data, np.empty_like(state.data)
    z = pde.reference.rates(0.0)[1] if hasattr(pde.reference, "rates") else eq.reference_rate(d_h, kd)
    params = inspect.signature(weno.rhs.py_func).parameters
    work = (weno.work_array(n, n),) if "work" in params else ()
    kd = (kd, pde.transport.density_fields(u[0])[2]) if "dens" in params else (kd,)
    calls = {"rate (all parts)": (weno.rhs, (u, out, dx, dy, d_h, z, *kd, *work, weno.ALL)),
             "rate (Euler part)": (weno.rhs, (u, out, dx, dy, d_h, z, *kd, *work, weno.EULER)),
             "rate (dissipative part)": (weno.rhs, (u, out, dx, dy, d_h, z, *kd, *work, weno.DISSIPATIVE)),
             "limited Euler step (Euler part)": (weno.positive_euler_step,
                                                 (u, -0.9, dx, dy, d_h, z, *kd, out, *work, weno.EULER)),
             "step bounds": (weno.step_bounds, (u, dx, dy, d_h, z, *kd, *work))}
    kernels = {}
    for name, (f, args) in calls.items():
        f(*args)
        c = time.process_time()
        for _ in range(20):
            f(*args)
        kernels[name] = (time.process_time() - c) / 20 * 1e3
    _, _, advective, diffusive = weno.step_bounds(u, dx, dy, d_h, z, *kd, *work)
    spent = collections.defaultdict(float)
    _clock(weno.WENO, "positive_euler_step", "H", spent)
    _clock(rkl, "step", "P", spent)
    solver = ssp.solver_class(split=True)
    pde.solve(state, 1e-3, tracker=None, solver=solver)                  # compile
    spent.clear()
    wall, cpu = time.perf_counter(), time.process_time()
    _, info = pde.solve(state, s_end, tracker=None, solver=solver, ret_info=True)
    cpu, wall = time.process_time() - cpu, time.perf_counter() - wall
    i = info["solver"]
    steps = int(i["steps"])
    return dict(n=n, kernels=kernels, advective=advective, diffusive=diffusive, cpu=cpu, wall=wall, steps=steps,
                rejected=int(i["rejected"]), fallbacks=int(i["p_fallbacks"]), stages=float(i["rkl_stages"].mean),
                dt=float(i["dt_statistics"]["mean"]), h=spent["H"] / cpu, p=spent["P"] / cpu,
                s_total=float(data["s_end"]))


def _launch(start, s_end, tree, mode):
    env = {**os.environ, "PYTHONPATH": str(tree)}
    return subprocess.Popen([sys.executable, __file__, mode, str(start), "--s", str(s_end)], env=env,
                            stdout=subprocess.PIPE, text=True, cwd=tree)


def _result(process):
    out, _ = process.communicate()
    if process.returncode:
        raise RuntimeError(f"benchmark worker failed with status {process.returncode}")
    return json.loads(out.strip().splitlines()[-1])


def measure(start, s_end, tree, mode="--worker"):
    """:func:`worker` (``mode="--whole"``: :func:`whole`) in a subprocess importing confgas from ``tree``."""
    return _result(_launch(start, s_end, tree, mode))


def measure_together(start, trees, mode="--whole-run"):
    """:func:`measure` of every tree at the same time (one process each): the same load for all, the
    load of a sweep running one process per core."""
    return [_result(p) for p in [_launch(start, 0.0, tree, mode) for tree in trees]]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grids", type=int, nargs="+", default=[64, 128])
    parser.add_argument("--s", type=float, default=1.0, help="length of the measured interval in s")
    parser.add_argument("--baseline", default=BASELINE, help="git revision to compare with")
    parser.add_argument("--whole", type=int, nargs="*", default=[], help="grids of whole runs (both versions)")
    parser.add_argument("--together", action="store_true",
                        help="run the two versions' whole runs at the same time (one per core, as in a sweep)")
    parser.add_argument("--worker", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--whole-run", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker or args.whole_run:
        print(json.dumps(worker(args.worker, args.s) if args.worker else whole(args.whole_run)))
        return
    rows, full = [], []
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "baseline"
        base.mkdir()
        archive = subprocess.run(["git", "archive", args.baseline, "confgas"], cwd=ROOT, capture_output=True,
                                 check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
        for n in args.grids:
            start = prepare(n, tmp)
            for label, tree in ((args.baseline, base), ("this tree", ROOT)):
                r = measure(start, args.s, tree)
                print(n, label, json.dumps(r), flush=True)
                rows.append((label, r))
        for n in args.whole:
            start = prepare(n, tmp)
            versions = ((args.baseline, base), ("this tree", ROOT))
            results = (measure_together(start, [tree for _, tree in versions]) if args.together
                       else [measure(start, 0.0, tree, "--whole-run") for _, tree in versions])
            for (label, _), r in zip(versions, results):
                print(n, label, "whole run", json.dumps(r), flush=True)
                full.append((label, r))
    lines = ["# weno speed on the seed's clustering run (benchmarks/bench_weno_speed.py)", "",
             f"MD seed 1 (N = 2000, n = 0.05, alpha = 0.7), PDE from tau = 10, split solver confgas-ssp-rk3-rkl2; "
             f"{args.baseline} against this tree in the same run (subprocesses, alternately). Shared 2-core machine: "
             "CPU seconds carry over, wall seconds depend on the load.", "",
             "## Kernels at the start state (CPU ms per call; ns per cell in brackets)", "",
             "| grid | version | " + " | ".join(rows[0][1]["kernels"]) + " |",
             "|---|---|" + "---|" * len(rows[0][1]["kernels"])]
    for label, r in rows:
        cells = r["n"] ** 2
        lines.append(f"| {r['n']}^2 | {label} | " + " | ".join(f"{v:.2f} ({v * 1e6 / cells:.0f})"
                                                          for v in r["kernels"].values()) + " |")
    from confgas.pde import ssp, weno

    lines += ["", f"## Split solver over s in [0, {args.s:g}] (compilation excluded)", "",
              "The step is H's positivity bound, cfl 0.9 x SSP coefficient x 1/max(2 r_x + 2 r_y + r_S) (the "
              "advective limit of one limited Euler step in the second-to-last column; SSP coefficient 2 for "
              "SSP(4,3) in the baseline, 6 for SSP(9,3) here); the diffusive forward-Euler limit sets only the "
              f"RKL2 stage count (baseline 0.14, here {ssp.FE_DIFFUSION_NUMBER:g} x h^2/max(nu, chi); the last "
              f"column is ssp-rk3's diffusive limit {weno.DIFFUSION_NUMBER:g} h^2/max(nu, chi) at the start, for "
              "comparison). Projected: CPU x s_total/S (a lower bound: the cluster flows later shorten the step).",
              "",
              "| grid | version | CPU s | wall s | steps | mean dt | rejected | RKL2 stages/step | P fallbacks | "
              "CPU in H / P | CPU ms/step | projected CPU s | advective limit (1 Euler step) | diffusive limit |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, r in rows:
        lines.append(f"| {r['n']}^2 | {label} | {r['cpu']:.2f} | {r['wall']:.2f} | {r['steps']} | {r['dt']:.3g} | "
                     f"{r['rejected']} | {r['stages']:.1f} | {r['fallbacks']} | {100 * r['h']:.0f} / "
                     f"{100 * r['p']:.0f} % | {1e3 * r['cpu'] / r['steps']:.0f} | "
                     f"{r['cpu'] * r['s_total'] / args.s:.0f} | "
                     f"{r['advective']:.3g} | {weno.DIFFUSION_NUMBER * r['diffusive']:.3g} |")
    if full:
        lines += ["", "## Whole runs (tau 10 -> 150, interrupted every 0.25 in s as the convergence runs; "
                  + ("both versions at the same time, one per core)" if args.together else "one after the other)"), "",
                  "| grid | version | steps | rejected | RKL2 stages/step | P fallbacks | CPU s | wall s |",
                  "|---|---|---|---|---|---|---|---|"]
        for label, r in full:
            lines.append(f"| {r['n']}^2 | {label} | {r['steps']} | {r['rejected']} | {r['stages']:.1f} | "
                         f"{r['fallbacks']} | {r['cpu']:.1f} | {r['wall']:.1f} |")
    write_table("bench_weno_speed.md", lines)


if __name__ == "__main__":
    sys.exit(main())
