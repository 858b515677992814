"""The problems side by side with scipy's solve_bvp at equal tolerance: the
true errors against the exact solutions, both within reach of tol, ours
never far behind scipy's."""

import numpy as np
import pytest

scipy_integrate = pytest.importorskip("scipy.integrate")

from contbvp import solve_bvp

import problems


@pytest.mark.parametrize("make", problems.ALL, ids=lambda f: f.__name__)
@pytest.mark.parametrize("tol", [1e-3, 1e-6])
def test_true_errors_beside_scipy(make, tol):
    problem = make()
    args = dict(problem.kwargs, tol=tol)
    if problem.p is not None:
        args["p"] = problem.p
    ours = solve_bvp(problem.fun, problem.bc, problem.x, problem.y, **args)
    theirs = scipy_integrate.solve_bvp(problem.fun, problem.bc, problem.x, problem.y, **args)
    assert ours.status == 0, ours.message
    assert theirs.status == 0, theirs.message
    ours_error = problems.true_error(problem, ours.sol, ours.p)
    theirs_error = problems.true_error(problem, theirs.sol, theirs.p)
    print(f"{problem.name} tol={tol:g}: contbvp {ours_error:.2e} on {ours.x.size} nodes, "
          f"scipy {theirs_error:.2e} on {theirs.x.size} nodes")
    # Both meet scipy's own criterion; ours is within 10 tol of the exact
    # solution, and never more than 10x (plus rounding) behind scipy's.
    assert np.all(ours.rms_residuals < tol)
    assert ours_error < 10 * tol
    assert ours_error < 10 * theirs_error + 1e-12
