"""The helpers the benchmark scripts share: timing and the results tables (they run as
``python benchmarks/<script>.py``, so this module is importable as ``timing``)."""

import time
from pathlib import Path

RESULTS = Path(__file__).parent / "results"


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


def write_table(name, lines):
    """Write ``lines`` (a Markdown table and its header) to ``results/<name>`` and print them."""
    text = "\n".join(lines) + "\n"
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / name).write_text(text)
    print(text, end="")
