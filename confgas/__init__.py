"""confgas: hydrodynamics of confined (quasi-2D) granular gases in the Delta model.

Layers (imports point down only)::

    confgas.analysis   scenes, mode projections, comparisons, reports
    confgas.pde        nonlinear Navier-Stokes on py-pde      confgas.md   event-driven MD
    confgas.theory     closed forms, normal solutions, Delta* table, homogeneous state, linear modes
    confgas.params / confgas.io / confgas.errors   validation, HDF5 helpers, exceptions

Units: m = sigma = k_B = 1.  Equation numbers such as ``(2.19)`` refer to the seed paper
(Brey, Buzon, Garcia de Soria, Maynar, PRE 2016); the physics it implements is documented in ``docs/``
(``docs/<page>.md#<section>``).
"""

__version__ = "0.1.0"
