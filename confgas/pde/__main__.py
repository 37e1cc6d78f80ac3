"""``python -m confgas.pde``: run a PDE scene (conventions: :mod:`confgas.cli`)."""

import logging
import sys
from pathlib import Path

from .. import cli

PROG = "python -m confgas.pde"
DESCRIPTION = """\
Nonlinear 2D Navier-Stokes equations of the Delta model (on py-pde): run a scene into OUT/pde.h5
with a plot of its mode amplitudes. The scene keys (top level or a [pde] table) are those of
confgas.pde.run; a run can be given on the command line alone.

  python -m confgas.pde fig4                  packaged scene (seed Fig. 4 on 32^2), into out/fig4/
  python -m confgas.pde my.toml --set grid=[64,64] --out runs/a
  python -m confgas.pde --set alpha=0.9 --set delta_star0=1e-3 --set t_end=100 \\
      --set 'modes=[{k=0.2, rho=1e-3, w_perp=1e-4}]'      no scene file: into out/pde/
  python -m confgas.pde my.toml --out runs/a --restart     continue an interrupted run from its checkpoint
  python -m confgas.pde list                  every packaged scene"""


def parse_args(argv=None):
    parser = cli.Parser(prog=PROG, description=DESCRIPTION)
    parser.add_argument("scene", nargs="?", metavar="SCENE", help="scene (packaged name or TOML file), or list")
    cli.add_scene_options(parser)
    parser.add_argument("--restart", action="store_true",
                        help="continue the interrupted run in the output folder from its checkpoint, bit for bit "
                             "(same scene; t_end may change); refused with exit status 2 when that run is "
                             "finished or has no checkpoint")
    return parser.parse_args(argv)


def build_scene(args) -> dict:
    """The scene of the command line: its file (or none), a relative ``fields`` name in it taken
    beside the file, then the ``--set`` overrides (relative to the working directory)."""
    if not args.scene:
        return cli.apply_overrides({}, args.set, table="pde")
    scene = cli.read_scene(args.scene, "pde/scenes")[0]
    table = scene.get("pde", scene)
    if isinstance(table.get("fields"), str):
        table["fields"] = str(cli.find_scene(args.scene, "pde/scenes").resolve().parent / table["fields"])
    return cli.apply_overrides(scene, args.set, table="pde")


def run(args):
    if args.scene == "list":
        print(cli.listing())
        return
    from .run import run_scene

    scene = build_scene(args)
    name = cli.scene_name(scene, "pde", Path(args.scene).stem if args.scene else "pde")
    print(run_scene(scene, cli.output_dir(args.out, name), restart=args.restart))


def main(argv=None) -> int:
    logging.basicConfig(level=logging.WARNING)
    return cli.guarded(PROG, run, parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
