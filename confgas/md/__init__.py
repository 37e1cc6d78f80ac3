"""Event-driven molecular dynamics of the Delta model of inelastic hard disks (seed Sec. 4).

``EDMD`` (engine) runs the dynamics; ``initial`` builds random initial states with an optional
imposed Fourier mode; ``observables`` computes T, a2 and the Fourier components (4.1)-(4.6);
``storage`` writes H5MD files and checkpoints; ``scene.run_scene`` runs a TOML scene.
"""

from pathlib import Path

from numba.core.registry import CPUDispatcher

from ..numba_cache import refresh
from . import collision, kernels
from .engine import EDMD, EventLog
from .initial import ImposedMode, random_state

# the event kernels inline collision.collide: recompile them when collision.py changes (Numba's
# cache checks only kernels.py itself).  initial._place and collision.collide embed no other file.
_KERNELS = [f for f in vars(kernels).values()
            if isinstance(f, CPUDispatcher) and f.py_func.__module__ == kernels.__name__]
refresh(_KERNELS, [Path(collision.__file__)])

__all__ = ["EDMD", "EventLog", "ImposedMode", "random_state"]
