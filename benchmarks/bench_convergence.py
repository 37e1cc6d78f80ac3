"""Grid convergence of the spontaneous comparison in the seed's clustering regime (issue 9, item 2):
:func:`confgas.analysis.convergence.run_convergence` over MD seeds and grids.

    .venv/bin/python benchmarks/bench_convergence.py [--seeds 1 2 3 4] [--grids 64 128 256] [--out DIR]
                                                     [--available [--partial]] [--against DIR2]

Runs (or reuses, from ``DIR``, default ``out/convergence``) every seed x grid (``--available``:
compares only the complete runs in ``DIR``; ``--partial``: also unfinished ones, as far as they got
-- one still being written needs ``HDF5_USE_FILE_LOCKING=FALSE``) and copies the table and figure to
``benchmarks/results/convergence_spontaneous.{md,png}``.  ``--against DIR2``: also the differences
of every complete run in ``DIR`` from the same seed and grid in ``DIR2`` (another version of the
code, say), as the grid differences are taken (:func:`confgas.analysis.convergence.compare`).
"""

import argparse
import shutil
import sys
from pathlib import Path

from confgas.analysis import convergence, spontaneous
from confgas.analysis.modes import FIELDS

RESULTS = Path(__file__).parent / "results"
ALPHA = 0.7                      # the seed's clustering regime


def against(outdir, other, results):
    """Markdown: per seed and grid complete in both ``outdir`` and ``other``, the largest difference
    until the clusters dissolve (% of the peak |w_perp| of the run in ``outdir``) and of the extremes."""
    lines = ["", f"## Against {other} (same seed and grid; max over s up to the clusters' dissolution, % of the "
             f"peak |w_perp| of the run in {outdir})", "",
             "| seed | grid | s_stop | w_perp (x, y) | w_par (x, y) | rho (x, y) | theta (x, y) | "
             "min T/T_H there/here - 1 | max n/n_H there/here - 1 | steps there -> here | "
             "CPU s there -> here (as recorded: loads differ) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for seed, (runs, _) in results.items():
        reference = None
        for n, run in runs.items():
            ref, new = (Path(d) / f"seed{seed}" / f"n{n}" / "pde.h5" for d in (other, outdir))
            if run["status"] != "complete" or not ref.exists():
                continue
            a, b = convergence.read_case(ref), convergence.read_case(new)
            reference = reference or convergence.md_reference(Path(outdir) / f"seed{seed}" / "md" / "md.h5",
                                                              spontaneous.DEFAULTS["tau_start"], ALPHA,
                                                              float(b["delta_star_start"]))
            s, md_modes = reference
            _, (p,) = convergence.compare({0: a, 1: b}, md_modes, s, spontaneous.DEFAULTS["N"])
            d = 100 * p["diff"]
            both = {f: f"{d[0, FIELDS.index(f)]:.3f}, {d[1, FIELDS.index(f)]:.3f}" for f in FIELDS}
            lines.append(f"| {seed} | {n}^2 | {p['s_stop']:.1f} | {both['w_perp']} | {both['w_par']} | {both['rho']} | "
                         f"{both['theta']} | {100 * p['t_min']:+.2f} % | {100 * p['n_max']:+.2f} % | "
                         f"{a.get('steps', -1)} -> {b.get('steps', -1)} | {a['cpu']:.0f} -> {b['cpu']:.0f} |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--grids", type=int, nargs="+", default=[64, 128, 256])
    parser.add_argument("--out", type=Path, default=Path("out/convergence"))
    parser.add_argument("--available", action="store_true", help="only the complete runs already in --out")
    parser.add_argument("--partial", action="store_true", help="with --available: also unfinished runs")
    parser.add_argument("--against", type=Path, help="compare the runs with those of another directory")
    parser.add_argument("--model", choices=convergence.MODELS, default="dilute",
                        help="the PDE's transport model (enskog: at the MD's density)")
    args = parser.parse_args()
    results = convergence.run_convergence(args.out, seeds=args.seeds, grids=args.grids, alpha=ALPHA,
                                          run=not args.available, partial=args.partial, model=args.model)
    RESULTS.mkdir(exist_ok=True)
    header = ("# Grid convergence of the spontaneous comparison (benchmarks/bench_convergence.py)\n\n"
              "alpha = 0.7, n = 0.05, N = 2000, PDE (weno, split solver confgas-ssp-rk3-rkl2; transport model "
              f"{args.model}) from the MD's coarse-grained fields at tau = 10 to tau = 150. Seeds: "
              + ", ".join(map(str, args.seeds)) + "; grids: " + ", ".join(f"{n}^2" for n in sorted(args.grids))
              + ".\n\n")
    extra = against(args.out, args.against, results) if args.against else ""
    stem, out = ("convergence", "convergence_spontaneous") if args.model == "dilute" else \
        (f"convergence_{args.model}", f"convergence_spontaneous_{args.model}")
    (RESULTS / f"{out}.md").write_text(header + (args.out / f"{stem}.md").read_text() + extra)
    shutil.copy(args.out / f"{stem}.png", RESULTS / f"{out}.png")


if __name__ == "__main__":
    sys.exit(main())
