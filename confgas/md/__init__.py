"""Event-driven molecular dynamics of the Delta model of inelastic hard disks (seed Sec. 4).

``EDMD`` (engine) runs the dynamics; ``initial`` builds random initial states with an optional
imposed Fourier mode; ``observables`` computes T, a2 and the Fourier components (4.1)-(4.6);
``storage`` writes H5MD files and checkpoints; ``scene.run_scene`` runs a TOML scene.
"""

from ..lazy import attributes

_PUBLIC = {"EDMD": "engine", "EventLog": "engine", "ImposedMode": "initial", "random_state": "initial"}
__all__ = sorted(_PUBLIC)
__getattr__ = attributes(__name__, _PUBLIC)   # imported on first use: --help loads no solver
