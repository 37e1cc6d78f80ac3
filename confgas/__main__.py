"""Command line: ``python -m confgas run <scene> [<scene> ...] [--out DIR]`` and ``python -m confgas list``."""

import argparse
import sys

from .analysis import packaged_scenes, run_scene


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m confgas", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run scenes (packaged names or TOML paths)")
    run.add_argument("scenes", nargs="+")
    run.add_argument("--out", default=None, help="output folder (default out/<scene name>; one scene only)")
    sub.add_parser("list", help="list the packaged scenes")
    args = parser.parse_args(argv)
    if args.command == "list":
        print("\n".join(packaged_scenes()))
        return 0
    if args.out and len(args.scenes) > 1:
        parser.error("--out takes one scene")
    for scene in args.scenes:
        try:
            outdir = run_scene(scene, args.out)
        except (ValueError, RuntimeError) as err:   # bad input, or a run that went unphysical / failed
            print(f"error: {err}", file=sys.stderr)
            return 2
        print(f"{scene}: wrote {outdir}")
        print((outdir / "summary.md").read_text(), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
