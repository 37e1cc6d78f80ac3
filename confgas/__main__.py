"""``python -m confgas``: run scenes and list the packaged ones (conventions: :mod:`confgas.cli`)."""

import sys
import time

from . import cli

PROG = "python -m confgas"
DESCRIPTION = """\
Run confgas scenes (kinetic theory, MD, PDE and their comparisons), each into one folder with
run.h5, summary.md and PNG figures.

  python -m confgas run fig4 compare_imposed     two packaged scenes, into out/fig4/, out/compare_imposed/
  python -m confgas run paper                    the seed's Figs. 1-8 (fig1-fig4, one MD run), into out/paper/
  python -m confgas run my.toml --set model.alpha=0.8 --out runs/a
  python -m confgas list                         every packaged scene"""


def build_parser():
    parser = cli.Parser(prog=PROG, description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run scenes (packaged names, paper, or TOML files)",
                         description="Run scenes (packaged names, paper, or TOML files), one after the other.")
    run.add_argument("scenes", nargs="+", metavar="SCENE")
    cli.add_scene_options(run)
    sub.add_parser("list", help="list every packaged scene", description="List every packaged scene.", epilog=None)
    return parser


def run_paper(out):
    """The seed's Figs. 1-8 into ``out/<scene>/`` (:data:`confgas.cli.PAPER`); writes ``summary.md``."""
    from .analysis import run_scene
    from .md.scene import run_scene as run_md

    start, lines = time.perf_counter(), ["# The seed's Figs. 1-8", ""]
    for name, folder in cli.PAPER.items():
        if folder == "md/scenes":        # one trajectory for Figs. 5-8; a rerun only redraws them
            run_md(cli.read_scene(name, folder)[0], out / name, progress=False, reuse=[out / name])
        else:
            run_scene(cli.find_scene(name, folder), out / name)
        lines += [f"* {name}/{png.name}" for png in sorted((out / name).glob("*.png"))]
    lines += ["", f"Wall time {time.perf_counter() - start:.0f} s."]
    (out / "summary.md").write_text("\n".join(lines) + "\n")


def run(args):
    if args.out and len(args.scenes) > 1:
        raise ValueError(f"--out takes one scene, got {len(args.scenes)}: {' '.join(args.scenes)}")
    for name in args.scenes:
        if name == "paper":
            if args.set:
                raise ValueError("--set: not with paper (a fixed set of scenes; run them one by one to change them)")
            outdir = cli.output_dir(args.out, "paper")
            run_paper(outdir)
        else:
            from .analysis import run_scene

            outdir = run_scene(cli.find_scene(name, "scenes"), args.out, overrides=args.set)   # out/<name>/
        print(f"{name}: wrote {outdir}")
        print((outdir / "summary.md").read_text(), end="")


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.command == "list":
        print(cli.listing())
        return 0
    return cli.guarded(PROG, run, args)


if __name__ == "__main__":
    sys.exit(main())
