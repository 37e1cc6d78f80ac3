"""CLI: ``python -m confgas.pde [scene.toml] [--out DIR] [--set key=value ...]``.

A scene file holds the keys of :mod:`confgas.pde.run` (top level or a ``[pde]`` table); ``--set``
overrides or adds keys (values parsed as TOML, e.g. ``--set grid=[64,64]``), so a run can be
given entirely on the command line.
"""

import argparse
import logging
import sys
import tomllib
from pathlib import Path

from ..errors import UnphysicalStateError
from .run import run_scene


def parse_args(argv=None):
    parser = argparse.ArgumentParser(prog="python -m confgas.pde", description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", type=Path, help="scene file (TOML)")
    parser.add_argument("--out", type=Path, default=Path("pde_out"), help="output directory (default pde_out)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="set a scene key (TOML value), e.g. --set alpha=0.9 --set 'modes=[{k=0.2, rho=1e-3}]'")
    return parser.parse_args(argv)


def build_scene(args) -> dict:
    scene = tomllib.loads(args.scene.read_text()) if args.scene else {}
    pde = scene.get("pde", scene)   # overrides go where run.scene_config reads
    for item in args.set:
        key, _, value = item.partition("=")
        pde.update(tomllib.loads(f"{key.strip()} = {value}"))
    return scene


def main(argv=None) -> int:
    logging.basicConfig(level=logging.WARNING)
    args = parse_args(argv)
    try:
        path = run_scene(build_scene(args), args.out)
    except (ValueError, UnphysicalStateError, RuntimeError) as err:   # RuntimeError: py-pde's solver gave up
        print(f"error: {' '.join(str(err).split())}", file=sys.stderr)
        return 1
    print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
