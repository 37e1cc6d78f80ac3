"""``python -m confgas.md``: run an MD scene (conventions: :mod:`confgas.cli`)."""

import sys

from .. import cli

PROG = "python -m confgas.md"
DESCRIPTION = """\
Event-driven molecular dynamics of the Delta model (inelastic hard disks): run a scene into
OUT/md.h5 (H5MD) with its figures.

  python -m confgas.md seed                   the seed's Figs. 5-8 and T(tau) from one run, into out/seed/
  python -m confgas.md fig6                   one of fig5 ... fig8 (same trajectory): drawn from a finished
                                              run file of it in the output folder or a sibling, if there is one
  python -m confgas.md my.toml --set N=500 --set tau_max=100 --out runs/a
  python -m confgas.md my.toml --out runs/a --restart     continue an interrupted run from its checkpoint
  python -m confgas.md list                   every packaged scene"""


def build_parser():
    parser = cli.Parser(prog=PROG, description=DESCRIPTION)
    parser.add_argument("scene", metavar="SCENE", help="scene (packaged name or TOML file), or list")
    cli.add_scene_options(parser)
    parser.add_argument("--restart", action="store_true",
                        help="continue the interrupted run in the output folder from its checkpoint (same "
                             "scene; tau_max may change); refused with exit status 2 when that run is "
                             "finished or has no checkpoint")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--rerun", action="store_true",
                        help="run even if a finished run file of the same trajectory sits in the output "
                             "folder or a sibling (by default its figures are drawn from that file)")
    return parser


def run(args):
    if args.scene == "list":
        print(cli.listing())
        return
    scene, name = cli.read_scene(args.scene, "md/scenes", args.set, table="md")
    out = cli.output_dir(args.out, name)
    from .scene import run_scene

    reuse = [] if args.rerun else [out, *sorted(p for p in out.parent.glob("*") if p.is_dir() and p != out)]
    print(run_scene(scene, out, restart=args.restart, progress=not args.quiet, reuse=reuse))


def main(argv=None) -> int:
    return cli.guarded(PROG, run, build_parser().parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
