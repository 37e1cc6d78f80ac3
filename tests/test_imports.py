"""Importing the library changes no global state of other packages (issue 11)."""

import subprocess
import sys


def test_import_keeps_the_matplotlib_backend():
    """A notebook user's backend survives ``import confgas`` and every plotting module (they draw
    on :class:`matplotlib.figure.Figure`); before, six modules called ``matplotlib.use("Agg")``."""
    modules = ["confgas.analysis", "confgas.analysis.report", "confgas.analysis.sweep",
               "confgas.analysis.compare_plots", "confgas.analysis.theory_plots", "confgas.pde.plots",
               "confgas.md.plots"]
    code = ("import matplotlib; matplotlib.use('pdf'); import importlib; "
            f"[importlib.import_module(m) for m in {modules!r}]; print(matplotlib.get_backend())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "pdf"
