"""Exceptions shared by all solvers."""


class UnphysicalStateError(RuntimeError):
    """A run reached an unphysical state (negative density or temperature, NaN, ...).

    Attributes ``time``, ``where`` and ``cause`` say when, where and why; whatever the run had
    written to disk before is kept.
    """

    def __init__(self, cause: str, time: float | None = None, where: str | None = None):
        self.cause, self.time, self.where = cause, time, where
        parts = [cause]
        if time is not None:
            parts.append(f"at time {time:.6g}")
        if where:
            parts.append(f"at {where}")
        super().__init__(", ".join(parts))


class FolderInUseError(RuntimeError):
    """An output folder is held by another run (:func:`confgas.locks.output_folder`)."""
