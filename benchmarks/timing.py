"""The timing helper the benchmark scripts share (they run as ``python benchmarks/<script>.py``, so this
module is importable as ``timing``)."""

import time


def best_of(fn, repeat=5, warm=False):
    """The shortest wall time of ``repeat`` calls of ``fn`` (after one untimed call if ``warm``)."""
    if warm:
        fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)
