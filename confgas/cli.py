"""The one command-line convention of ``python -m confgas``, ``confgas.md``, ``confgas.pde`` and
``confgas.analysis`` (see :data:`CONVENTION`).  Imports only argparse at once, so that ``--help``
answers at once: each command imports what it needs (its solvers, tomllib) when it runs."""

import argparse
import sys
from pathlib import Path

EXIT_ERROR = 2          # bad input or a failed run; argparse's usage errors exit with it too
OUT = Path("out")       # default output folder: out/<scene name>/
FOLDERS = {             # packaged scene folders (below the confgas package) -> the command running them
    "scenes": "python -m confgas run",
    "md/scenes": "python -m confgas.md",
    "pde/scenes": "python -m confgas.pde",
}
# python -m confgas run paper: the seed's Figs. 1-8 (scene -> its folder; Figs. 5-8 from one MD run)
PAPER = {"fig1": "scenes", "fig2": "scenes", "fig3": "scenes", "fig4": "scenes", "seed": "md/scenes"}
CONVENTION = """\
conventions (the same for python -m confgas, confgas.md, confgas.pde, confgas.analysis):
  SCENE            a packaged scene (python -m confgas list) or a TOML file
  --set KEY=VALUE  override a scene key, repeatable: KEY is its dotted path in the scene file
                   (model.alpha, imposed.seeds, md.mode.amplitude), VALUE a TOML value (500, 0.9,
                   '"fd"', [64,64], '{k=0.2, rho=1e-3}'); confgas.md and confgas.pde also take the
                   keys of their own table ([md], [pde]) without the prefix: --set N=500
  --out DIR        output folder; default out/<scene name>/ (the scene's name key, else its file name)
  errors           one line on stderr, exit status 2"""
ERRORS = (ValueError, RuntimeError, OSError, KeyError)   # bad input, a run that failed, missing files/keys


class Parser(argparse.ArgumentParser):
    """An argument parser with the conventions as epilog and one-line usage errors."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("epilog", CONVENTION)
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):
        self.exit(EXIT_ERROR, f"{self.prog}: error: {message} (see --help)\n")


def add_scene_options(parser):
    """The ``--set`` and ``--out`` options."""
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="override a scene key (TOML value; repeatable)")
    parser.add_argument("--out", type=Path, default=None, metavar="DIR",
                        help="output folder (default out/<scene name>/)")


def guarded(prog, command, args) -> int:
    """``command(args)`` with the error convention: bad input or a failed run becomes one line
    ``<prog>: error: ...`` on stderr and exit status :data:`EXIT_ERROR`; with the environment
    variable ``CONFGAS_DEBUG`` set (not empty or 0) the exception propagates, traceback and all.
    ``CONFGAS_LOG`` (e.g. ``INFO``) is the level of the log on stderr, which tells every reuse of a saved
    result (:mod:`confgas.reuse`); default WARNING."""
    import logging
    import os

    level = os.environ.get("CONFGAS_LOG", "WARNING").upper()
    if level not in logging.getLevelNamesMapping():
        print(f"{prog}: error: CONFGAS_LOG = {level!r} is not a logging level (DEBUG, INFO, WARNING, ERROR)",
              file=sys.stderr)
        return EXIT_ERROR
    logging.basicConfig(level=level, format="%(name)s: %(message)s")
    if os.environ.get("CONFGAS_DEBUG", "0") not in ("", "0"):
        return command(args) or 0
    try:
        return command(args) or 0
    except KeyError as err:       # a key the input lacks (a missing scene key, HDF5 object)
        message = f"missing {err}"
    except ERRORS as err:
        message = str(err)
    print(f"{prog}: error: {' '.join(message.split())}", file=sys.stderr)
    return EXIT_ERROR


def scene_folder(folder) -> Path:
    """The packaged scene folder ``confgas/<folder>``."""
    from importlib import resources

    return Path(str(resources.files("confgas").joinpath(folder)))


def packaged(folder) -> list[str]:
    """Names of the packaged scenes in ``confgas/<folder>``."""
    return sorted(p.stem for p in scene_folder(folder).glob("*.toml"))


def find_scene(name, folder) -> Path:
    """The TOML file ``name``, else the packaged scene ``confgas/<folder>/<name>.toml``."""
    path = Path(name)
    if path.is_file():
        return path
    scene = scene_folder(folder) / f"{name}.toml"
    if not scene.is_file():
        raise ValueError(f"scene {name!r}: no such file and no packaged scene of that name; packaged in "
                         f"confgas/{folder}: {', '.join(packaged(folder))} (all: python -m confgas list)")
    return scene


def _merge(target: dict, update: dict):
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(target.get(key), dict):
            _merge(target[key], value)
        else:
            target[key] = value


def apply_overrides(scene: dict, items, table=None) -> dict:
    """Merge ``--set KEY=VALUE`` items into ``scene`` (in place; returned).  With ``table`` (a
    tool's own table, "md" or "pde"), keys go where that tool reads them: into the table if the
    scene has one, else the top level, with or without the ``table.`` prefix."""
    import tomllib

    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ValueError(f"--set {item!r}: expected KEY=VALUE, e.g. --set N=500")
        try:
            update = tomllib.loads(f"{key} = {value}")
        except tomllib.TOMLDecodeError as err:
            raise ValueError(f"--set {item!r}: not a TOML key = value ({err}); strings need quotes, "
                             "e.g. --set 'scheme=\"fd\"'") from None
        target = scene
        if table:
            if key.split(".")[0] == table and isinstance(update[table], dict):
                update = update[table]
            target = scene.get(table, scene)
        _merge(target, update)
    return scene


def read_scene(name, folder, overrides=(), table=None) -> tuple[dict, str]:
    """(scene dict with the overrides applied, scene name) of a file or packaged scene.  The name
    is the scene's ``name`` key (top level, else in ``table``), else the file's stem."""
    import tomllib

    path = find_scene(name, folder)
    try:
        scene = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"scene {path}: {err}") from None
    apply_overrides(scene, overrides, table)
    return scene, scene_name(scene, table, path.stem)


def scene_name(scene, table, default) -> str:
    section = scene.get(table, {}) if table else {}
    return str(scene.get("name") or section.get("name") or default)


def output_dir(out, name) -> Path:
    """``out`` if given, else ``out/<name>``."""
    return Path(out) if out else OUT / name


def _description(path) -> str:
    import tomllib

    text = path.read_text()
    scene = tomllib.loads(text)
    found = scene.get("description") or next((t["description"] for t in scene.values()
                                              if isinstance(t, dict) and "description" in t), None)
    comment = next((line.lstrip("# ") for line in text.splitlines() if line.startswith("#")), "")
    return found or comment


def listing() -> str:
    """Every packaged scene of the three folders, with the command that runs it and what it is."""
    lines = []
    for folder, command in FOLDERS.items():
        lines.append(f"{command} SCENE   (confgas/{folder})")
        lines += [f"  {name:<24} {_description(scene_folder(folder) / f'{name}.toml')}" for name in packaged(folder)]
        if folder == "scenes":
            lines.append(f"  {'paper':<24} the seed's Figs. 1-8: {', '.join(PAPER)} (Figs. 5-8 from one MD run)")
    return "\n".join(lines)
