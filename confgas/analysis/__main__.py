"""``python -m confgas.analysis``: the solvers' report and the comparison movie (conventions:
:mod:`confgas.cli`)."""

import sys

from .. import cli

PROG = "python -m confgas.analysis"
DESCRIPTION = """\
The solvers' report (error against run time, MD statistical error, the extreme-case matrix) and the
movie of a spontaneous-fluctuation comparison (MD particles beside the PDE's fields). Scenes run
with python -m confgas run.

  python -m confgas.analysis report --quick            into out/report/report.md
  python -m confgas.analysis movie out/compare_spontaneous --every 2
  python -m confgas.analysis list                      every packaged scene"""


def build_parser():
    parser = cli.Parser(prog=PROG, description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("report", help="error against run time and the extreme-case matrix",
                         description="Write the solvers' report, report.md with its figures.")
    rep.add_argument("--out", default=cli.OUT / "report", metavar="DIR", help="output folder (default out/report/)")
    rep.add_argument("--quick", action="store_true", help="skip the slowest extreme cases")
    rep.add_argument("--rerun-benchmarks", action="store_true",
                     help="re-run benchmarks/ in their --quick form, into DIR/benchmarks/ (the committed full "
                          "results in benchmarks/results/ are left as they are)")
    mov = sub.add_parser("movie", help="movie of a spontaneous comparison (MD particles, PDE n/n_H and w)",
                         description="Movie of a spontaneous comparison: MD particles beside the PDE's n/n_H and w.")
    mov.add_argument("outdir", help="folder of a scene run with [spontaneous] and snapshots (out/compare_spontaneous)")
    mov.add_argument("--out", default=None, metavar="FILE",
                     help="movie file, .mp4 (needs ffmpeg) or .gif (default OUTDIR/spontaneous.mp4, "
                          ".gif without ffmpeg)")
    mov.add_argument("--fps", type=float, default=8.0, help="frames per second (default 8)")
    mov.add_argument("--every", type=int, default=1, help="use every n-th PDE snapshot (default 1)")
    sub.add_parser("list", help="list every packaged scene", description="List every packaged scene.", epilog=None)
    return parser


def run(args):
    if args.command == "list":
        print(cli.listing())
        return
    if args.command == "movie":
        from .movie import spontaneous_movie

        path = spontaneous_movie(args.outdir, args.out, fps=args.fps, every=args.every)
    else:
        from .report import write_report

        path = write_report(args.out, quick=args.quick, rerun_benchmarks=args.rerun_benchmarks)
    print(f"wrote {path}")


def main(argv=None) -> int:
    return cli.guarded(PROG, run, build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
