"""Boundary value problems and their continuation.

``contbvp`` solves two-point boundary value problems of ODEs with the
adaptive Lobatto IIIA collocation solver of the Rust toolkit of the same
name, behind the interface of :func:`scipy.integrate.solve_bvp`, and
follows their solutions as a parameter changes, through turning points.

Functions
---------
solve_bvp
    scipy's ``solve_bvp``: the same arguments, callbacks and result.
continuation
    Follow a branch of solutions in a parameter ``lam`` (pseudo-arclength
    or sweep continuation) with its turning points and events.
lambda_event, monitor_event, turning_point_event, bifurcation_event
    Events to locate during a continuation.

Classes
-------
Branch, BranchPoint
    A traced branch and its points; JSON files shared with the Rust side.
BVPResult
    The result of :func:`solve_bvp`.
"""

from ._bvp import BVPResult, solve_bvp
from ._continuation import (
    Branch,
    BranchPoint,
    bifurcation_event,
    continuation,
    lambda_event,
    monitor_event,
    turning_point_event,
)
from ._contbvp import Interpolant

__all__ = [
    "BVPResult",
    "Branch",
    "BranchPoint",
    "Interpolant",
    "bifurcation_event",
    "continuation",
    "lambda_event",
    "monitor_event",
    "solve_bvp",
    "turning_point_event",
]
