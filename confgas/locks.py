"""One run at a time per output folder: :func:`output_folder`, the lock every writer takes.

The lock is ``<folder>/.confgas.lock`` held with ``filelock`` (an OS file lock: released by the
kernel when its process ends, however it ends, so a killed holder leaves no stale lock), and
re-entrant within a process (a scene that runs the PDE into its own folder takes it twice; counted
here, as filelock's own singletons re-initialise their state before 3.14).  Its
holder (process id, host, command, start time) is written to ``<folder>/.confgas.holder`` so that a
second run stops at once with an error naming it.
"""

import contextlib
import json
import os
import socket
import sys
import time
from pathlib import Path

from .errors import FolderInUseError

LOCK, HOLDER = ".confgas.lock", ".confgas.holder"


def holder(folder) -> str:
    """Who holds (or last held) the lock of ``folder``, as text."""
    try:
        info = json.loads((Path(folder) / HOLDER).read_text())
    except (OSError, ValueError):
        return "another process (no holder record)"
    return (f"process {info['pid']} on {info['host']} since {info['since']} "
            f"({' '.join(info['command'])[:200]})")


_HELD = set()    # resolved folders whose lock this process holds (a nested claim just runs)


@contextlib.contextmanager
def output_folder(folder):
    """Hold the lock of ``folder`` (created if missing) while the block runs; FolderInUseError at
    once if another process holds it.  Re-entrant within the process (by resolved path: a nested
    claim holds nothing more, the outermost releases)."""
    from filelock import FileLock, Timeout

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    key = folder.resolve()
    if key in _HELD:
        yield folder
        return
    lock = FileLock(folder / LOCK)
    try:
        lock.acquire(blocking=False)
    except Timeout:
        raise FolderInUseError(f"output folder {folder} is in use by {holder(folder)}: wait for that run, "
                               "or give another --out") from None
    _HELD.add(key)
    try:
        record = dict(pid=os.getpid(), host=socket.gethostname(), command=sys.argv,
                      since=time.strftime("%Y-%m-%d %H:%M:%S"))
        tmp = folder / (HOLDER + ".tmp")
        tmp.write_text(json.dumps(record))
        os.replace(tmp, folder / HOLDER)
        yield folder
    finally:
        _HELD.discard(key)
        lock.release()


def locks_folder(argument, parent=False):
    """Decorator: hold :func:`output_folder` of the decorated function's argument ``argument`` (a
    folder, or with ``parent`` a file whose folder is locked) while it runs."""
    import functools
    import inspect

    def decorate(fn):
        signature = inspect.signature(fn)

        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            path = Path(signature.bind(*args, **kwargs).arguments[argument])
            with output_folder(path.parent if parent else path):
                return fn(*args, **kwargs)
        return wrapper
    return decorate
