"""``python -m confgas.analysis report [--out DIR] [--quick] [--rerun-benchmarks]``: the solvers' report."""

import argparse
import sys

from .report import write_report


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m confgas.analysis", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("report", help="error against run time and the extreme-case matrix")
    rep.add_argument("--out", default="out/report")
    rep.add_argument("--quick", action="store_true", help="skip the slowest extreme cases")
    rep.add_argument("--rerun-benchmarks", action="store_true", help="re-run benchmarks/ (their --quick form)")
    args = parser.parse_args(argv)
    path = write_report(args.out, quick=args.quick, rerun_benchmarks=args.rerun_benchmarks)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
