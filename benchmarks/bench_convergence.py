"""Grid convergence of the spontaneous comparison in the seed's clustering regime (issue 9, item 2):
:func:`confgas.analysis.convergence.run_convergence` over MD seeds and grids.

    .venv/bin/python benchmarks/bench_convergence.py [--seeds 1 2 3 4] [--grids 64 128 256] [--out DIR]

Runs (or reuses, from ``DIR``, default ``out/convergence``) every seed x grid (``--available``:
compares only the complete runs in ``DIR``; ``--partial``: also unfinished ones, as far as they got
-- one still being written needs ``HDF5_USE_FILE_LOCKING=FALSE``) and copies the table and figure to
``benchmarks/results/convergence_spontaneous.{md,png}``.
"""

import argparse
import shutil
import sys
from pathlib import Path

from confgas.analysis.convergence import run_convergence

RESULTS = Path(__file__).parent / "results"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--grids", type=int, nargs="+", default=[64, 128, 256])
    parser.add_argument("--out", type=Path, default=Path("out/convergence"))
    parser.add_argument("--available", action="store_true", help="only the complete runs already in --out")
    parser.add_argument("--partial", action="store_true", help="with --available: also unfinished runs")
    args = parser.parse_args()
    run_convergence(args.out, seeds=args.seeds, grids=args.grids, run=not args.available, partial=args.partial)
    RESULTS.mkdir(exist_ok=True)
    header = ("# Grid convergence of the spontaneous comparison (benchmarks/bench_convergence.py)\n\n"
              "alpha = 0.7, n = 0.05, N = 2000, PDE (weno, split solver confgas-ssp-rk3-rkl2) from the MD's "
              "coarse-grained fields at tau = 10 to tau = 150. Seeds: " + ", ".join(map(str, args.seeds))
              + "; grids: " + ", ".join(f"{n}^2" for n in sorted(args.grids)) + ".\n\n")
    (RESULTS / "convergence_spontaneous.md").write_text(header + (args.out / "convergence.md").read_text())
    shutil.copy(args.out / "convergence.png", RESULTS / "convergence_spontaneous.png")


if __name__ == "__main__":
    sys.exit(main())
