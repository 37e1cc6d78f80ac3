"""Lazy package attributes, so that a subpackage's command-line ``--help`` imports no solver."""

import importlib


def attributes(package: str, public: dict, first: str | None = None):
    """A module ``__getattr__`` for ``package``: the names of ``public`` (name -> submodule) and
    the submodules themselves, imported on first use; ``first`` (a submodule) is imported before
    any of them (e.g. the one that runs a stale-cache guard)."""

    def __getattr__(name):
        if name.startswith("_"):
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        if first is not None:
            importlib.import_module(first, package)
        if name in public:
            return getattr(importlib.import_module(f".{public[name]}", package), name)
        try:
            return importlib.import_module(f".{name}", package)
        except ModuleNotFoundError as err:
            if err.name != f"{package}.{name}":
                raise
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__
