"""Kinetic theory of the Delta model: closed forms, normal solutions, the Delta* table,
homogeneous evolution and linear modes (seed Secs. 2–3 and Appendix; EQUATIONS.md)."""

from .normal_solutions import SteadyState, steady_state
from .table import Coefficients, TransportTable

__all__ = ["Coefficients", "SteadyState", "TransportTable", "steady_state"]
