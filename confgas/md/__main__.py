"""Command line: ``python -m confgas.md SCENE.toml|seed|fig5 [--out DIR] [--restart] [key=value ...]``.

``SCENE`` is a TOML file or the name of a packaged scene (seed: Figs. 5-8 from one run; fig5 ...
fig8: the same trajectory, one figure each, drawn from an earlier run file of it when one sits in
the output directory or a sibling); ``key=value``
pairs override scene keys (values parsed as TOML, e.g. ``N=500 tau_max=50``).
"""

import argparse
import sys
import tomllib
from importlib import resources
from pathlib import Path

from .scene import run_scene


def load_scene(name):
    """Parse a scene file, or a packaged scene given by name."""
    path = Path(name)
    if not path.exists():
        path = resources.files("confgas.md") / "scenes" / f"{name}.toml"
    if not path.is_file():
        raise SystemExit(f"scene {name!r}: no such file or packaged scene")
    return tomllib.loads(path.read_text())


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m confgas.md", description=__doc__.splitlines()[0])
    parser.add_argument("scene", help="scene TOML file or packaged scene name")
    parser.add_argument("overrides", nargs="*", help="key=value overrides of md keys ([md] table, else top level)")
    parser.add_argument("--out", type=Path, default=None, help="output directory (default out/md/<scene>)")
    parser.add_argument("--restart", action="store_true",
                        help="continue an interrupted run from its checkpoint (same scene; tau_max may change)")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--rerun", action="store_true",
                        help="run even if a finished run file of the same trajectory sits in the output "
                             "directory or a sibling (by default its figures are drawn from that file)")
    args = parser.parse_args(argv)
    scene = load_scene(args.scene)
    md = scene.get("md", scene)   # the [md] table, or the top level of a scene without one
    for item in args.overrides:
        key, _, value = item.partition("=")
        md[key] = tomllib.loads(f"v = {value}")["v"]
    out = args.out or Path("out") / "md" / Path(args.scene).stem
    reuse = [] if args.rerun else [out, *sorted(p for p in out.parent.glob("*") if p.is_dir() and p != out)]
    path = run_scene(scene, out, restart=args.restart, progress=not args.quiet, reuse=reuse)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
