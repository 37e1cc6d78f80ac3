"""One rule for reusing a saved result.

A result (a task's output, an MD trajectory, a PDE run, a transport table) may be reused when the
fingerprint stored with it equals the one asked for now.  A fingerprint (:func:`fingerprint`) covers

* the settings that determine the result (JSON, keys sorted);
* the code that makes it (:func:`code_hash`): the files defining the given functions or modules and every
  confgas module they import, directly or through others, at module level or inside functions (a static
  walk of the import statements), with the packages' ``__init__`` files that run on import; so an edit of
  the plotting code does not redo an MD run, an edit of the engine does;
* the files it is made from (their contents), e.g. the MD run a PDE run starts from.

:func:`decide` compares and logs every decision on the logger ``confgas.reuse`` at INFO (shown by the
command line with ``CONFGAS_LOG=INFO``).
"""

import ast
import hashlib
import inspect
import json
import logging
from functools import lru_cache
from pathlib import Path

LOG = logging.getLogger("confgas.reuse")
PACKAGE = Path(__file__).resolve().parent   # the confgas package directory


def _module_file(parts) -> Path | None:
    """The file of the confgas module ``confgas.<parts...>`` (a package's ``__init__.py``), or None."""
    base = PACKAGE.joinpath(*parts)
    for cand in (base.with_suffix(".py"), base / "__init__.py"):
        if cand.is_file():
            return cand
    return None


def _package_parts(path: Path) -> list[str]:
    """Dotted parts below confgas of the package that contains ``path``."""
    rel = path.resolve().relative_to(PACKAGE)
    return list(rel.parts[:-1])


def _imports(path: Path) -> set[Path]:
    """The confgas module files that ``path`` imports (module level and inside functions)."""
    try:
        tree = ast.parse(path.read_text())
    except (OSError, SyntaxError):
        return set()
    inside = path.resolve().is_relative_to(PACKAGE)
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            targets = [a.name.split(".")[1:] for a in node.names if a.name.split(".")[0] == "confgas"]
            bases = []
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if not inside:
                    continue
                pkg = _package_parts(path)
                base = pkg[:len(pkg) - (node.level - 1)] if node.level > 1 else pkg
            elif node.module and node.module.split(".")[0] == "confgas":
                base = []
            else:
                continue
            mod = base + (node.module.split(".")[1:] if not node.level and node.module else
                          (node.module.split(".") if node.module else []))
            targets = [mod] + [mod + [a.name] for a in node.names]   # a name may be a submodule
            bases = [mod]
        else:
            continue
        for parts in targets + bases:
            for k in range(len(parts) + 1):   # the packages on the way run their __init__ on import
                f = _module_file(parts[:k])
                if f is not None:
                    found.add(f)
    return found


@lru_cache(maxsize=256)
def _closure(start: tuple) -> tuple:
    todo, seen = [Path(p) for p in start], set()
    while todo:
        p = todo.pop()
        if p in seen:
            continue
        seen.add(p)
        todo.extend(_imports(p) - seen)
    return tuple(sorted(str(p) for p in seen))


def _file_key(path: Path):
    st = path.stat()
    return str(path), st.st_mtime_ns, st.st_size


@lru_cache(maxsize=256)
def _content_hash(key) -> str:
    return hashlib.sha1(Path(key[0]).read_bytes()).hexdigest()


def code_files(*targets) -> list[Path]:
    """The files of :func:`code_hash`: those defining ``targets`` (functions, classes, modules or paths) and
    their import closure within confgas.  A target without a source file (a builtin, code typed at a
    prompt) adds nothing: its settings still count."""
    start = []
    for t in targets:
        try:
            src = t if isinstance(t, (str, Path)) else inspect.getsourcefile(t)
        except TypeError:   # builtins
            src = None
        if src is not None:
            start.append(str(Path(src).resolve()))
    return [Path(p) for p in _closure(tuple(sorted(start)))]


def code_hash(*targets) -> str:
    """Content hash of :func:`code_files` (paths below the package relative to it, so a moved checkout keeps
    its hash)."""
    digest = hashlib.sha1()
    for f in code_files(*targets):
        name = str(f.relative_to(PACKAGE)) if f.is_relative_to(PACKAGE) else f.name
        digest.update(name.encode() + b"\0" + _content_hash(_file_key(f)).encode())
    return digest.hexdigest()


def fingerprint(settings, *, code=(), inputs=()) -> str:
    """Hash of ``settings`` (JSON-able), the code of ``code`` (:func:`code_hash`) and the contents of the files
    ``inputs``."""
    digest = hashlib.sha1(json.dumps(settings, sort_keys=True, default=repr).encode())
    if code:
        digest.update(code_hash(*code).encode())
    for f in inputs:
        digest.update(_content_hash(_file_key(Path(f).resolve())).encode())
    return digest.hexdigest()


def decide(what, stored, wanted) -> bool:
    """True when the stored fingerprint equals the wanted one; logs the decision (INFO)."""
    if stored is None:
        LOG.info("compute %s: nothing saved", what)
        return False
    if stored == wanted:
        LOG.info("reuse %s: same settings, code and inputs", what)
        return True
    LOG.info("recompute %s: saved with other settings, code or inputs", what)
    return False
