"""``python -m confgas.analysis report [--out DIR] [--quick] [--rerun-benchmarks]``: the solvers' report;
``python -m confgas.analysis movie OUTDIR [--out FILE] [--fps N] [--every N]``: a spontaneous
comparison's movie (MD particles beside the PDE's fields)."""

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
    mov = sub.add_parser("movie", help="movie of a spontaneous comparison (MD particles, PDE n/n_H and w)")
    mov.add_argument("outdir", help="folder of a scene run with [spontaneous] and snapshots (out/compare_spontaneous)")
    mov.add_argument("--out", default=None, help="movie file, .mp4 (needs ffmpeg) or .gif "
                                                 "(default OUTDIR/spontaneous.mp4, .gif without ffmpeg)")
    mov.add_argument("--fps", type=float, default=8.0, help="frames per second (default 8)")
    mov.add_argument("--every", type=int, default=1, help="use every n-th PDE snapshot (default 1)")
    args = parser.parse_args(argv)
    if args.command == "movie":
        from .movie import spontaneous_movie

        try:
            path = spontaneous_movie(args.outdir, args.out, fps=args.fps, every=args.every)
        except (ValueError, RuntimeError, OSError) as err:    # bad option, no ffmpeg, missing files
            print(f"error: {err}", file=sys.stderr)
            return 1
        print(f"wrote {path}")
        return 0
    path = write_report(args.out, quick=args.quick, rerun_benchmarks=args.rerun_benchmarks)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
