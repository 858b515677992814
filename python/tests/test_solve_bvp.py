"""solve_bvp on the problems of scipy's test suite: exact solutions, the
status codes of the failures, errors, and the result's shape."""

import numpy as np
import pytest

from contbvp import solve_bvp

import problems


def solve(problem, **kwargs):
    args = dict(problem.kwargs)
    args.update(kwargs)
    if problem.p is not None:
        args["p"] = problem.p
    return solve_bvp(problem.fun, problem.bc, problem.x, problem.y, **args)


@pytest.mark.parametrize("make", problems.ALL, ids=lambda f: f.__name__)
@pytest.mark.parametrize("order", [4, 6])
@pytest.mark.parametrize("error_control", ["residual", "error"])
def test_problems_meet_the_tolerance(make, order, error_control):
    problem = make()
    tol = 1e-6
    res = solve(problem, tol=tol, order=order, error_control=error_control)
    assert res.status == 0, res.message
    assert res.success
    assert problems.true_error(problem, res.sol, res.p) < 100 * tol
    if error_control == "residual":
        assert np.all(res.rms_residuals < tol)
    assert res.bc_residual < tol


@pytest.mark.parametrize("make", [problems.exponential, problems.sturm_liouville],
                         ids=lambda f: f.__name__)
def test_analytic_jacobians_give_the_same_solution(make):
    problem = make()
    fd = solve(problem, tol=1e-8)
    exact = solve(problem, tol=1e-8, fun_jac=problem.fun_jac, bc_jac=problem.bc_jac)
    assert exact.status == 0
    assert problems.true_error(problem, exact.sol, exact.p) < 1e-6
    np.testing.assert_allclose(exact.sol(problem.x), fd.sol(problem.x), atol=1e-7)


def test_result_fields_have_scipy_shapes():
    problem = problems.sturm_liouville()
    res = solve(problem, tol=1e-4)
    n, m = res.y.shape
    assert n == 2
    assert res.x.shape == (m,)
    assert res.yp.shape == (n, m)
    assert res.rms_residuals.shape == (m - 1,)
    assert res.p.shape == (1,)
    assert isinstance(res.niter, int) and res.niter >= 1
    assert res.message and isinstance(res.message, str)
    np.testing.assert_allclose(res.sol(res.x), res.y, atol=1e-12)
    np.testing.assert_allclose(res.sol(res.x, 1), res.yp, atol=1e-9)
    assert res.sol(0.5).shape == (2,)
    assert res.sol(np.linspace(0, 1, 7)).shape == (2, 7)
    # yp is f at the nodes, as in scipy.
    np.testing.assert_allclose(res.yp, problem.fun(res.x, res.y, res.p), rtol=1e-12, atol=1e-12)
    assert res["status"] == res.status


def test_the_parameters_error_is_estimated():
    # Sturm-Liouville's eigenvalue p = pi: the verification's estimate of
    # its error is the error itself to within 25 % on meshes of 4 or more
    # intervals, where Richardson's estimate is asymptotic (on the 2
    # intervals that order 6 takes at tol 1e-3 it is 0.76 times the error);
    # residual control (the default) estimates none.
    problem = problems.sturm_liouville()
    for order in (4, 6):
        for tol in (1e-4, 1e-5, 1e-6):
            res = solve(problem, tol=tol, error_control="error", order=order)
            error = abs(res.p[0] - np.pi)
            assert res.x.size - 1 >= 4
            assert res.parameter_errors.shape == (1,)
            assert error > 1e3 * np.finfo(float).eps * np.pi
            assert 0.8 * error < res.parameter_errors[0] < 1.25 * error, (order, tol, error, res.parameter_errors)
    assert solve(problem, tol=1e-4).parameter_errors is None


def test_without_parameters_p_is_none():
    res = solve(problems.exponential())
    assert res.p is None
    assert res.parameter_errors is None


def test_max_nodes_exceeded_is_status_1():
    res = solve(problems.shock(), max_nodes=10)
    assert res.status == 1
    assert not res.success
    assert "maximum number of mesh nodes" in res.message
    assert res.x.size <= 10


def test_singular_jacobian_is_status_2():
    x = np.linspace(0, 1, 5)
    res = solve_bvp(lambda x, y: np.vstack((y[1], np.zeros_like(x))),
                    lambda ya, yb: np.array([ya[0], ya[0]]), x, np.zeros((2, x.size)))
    assert res.status == 2
    assert "singular" in res.message.lower()
    assert res.sol(0.5).shape == (2,)


def test_no_solution_is_status_3():
    # Bratu's problem beyond its turning point (lambda = 5 > 3.5138) has none.
    x = np.linspace(0, 1, 5)
    res = solve_bvp(lambda x, y: np.vstack((y[1], -5 * np.exp(y[0]))),
                    lambda ya, yb: np.array([ya[0], yb[0]]), x, np.zeros((2, x.size)))
    assert res.status == 3
    assert not res.success


def test_bad_shapes_raise_with_the_shapes():
    problem = problems.exponential()
    with pytest.raises(ValueError, match="1 dimensional"):
        solve_bvp(problem.fun, problem.bc, np.zeros((2, 2)), problem.y)
    with pytest.raises(ValueError, match="strictly increasing"):
        solve_bvp(problem.fun, problem.bc, problem.x[::-1], problem.y)
    with pytest.raises(ValueError, match="5 columns, but actually has 4"):
        solve_bvp(problem.fun, problem.bc, problem.x, problem.y[:, :4])
    with pytest.raises(ValueError, match=r"shape \(2, 5\), but actually has \(3, 5\)"):
        solve_bvp(lambda x, y: np.vstack((y, y[:1])), problem.bc, problem.x, problem.y)
    with pytest.raises(ValueError, match=r"`bc` return is expected to have shape \(2,\)"):
        solve_bvp(problem.fun, lambda ya, yb: ya[:1], problem.x, problem.y)
    with pytest.raises(ValueError, match="1 dimensional"):
        solve_bvp(problem.fun, problem.bc, problem.x, problem.y, p=[[1.0]])
    with pytest.raises(ValueError, match="singular term"):
        solve_bvp(problem.fun, problem.bc, problem.x, problem.y, S=np.zeros((2, 2)))
    with pytest.raises(TypeError, match="complex"):
        solve_bvp(problem.fun, problem.bc, problem.x, problem.y + 0j)
    with pytest.raises(ValueError, match="order"):
        solve_bvp(problem.fun, problem.bc, problem.x, problem.y, order=5)
    with pytest.raises(ValueError, match="verbose"):
        solve_bvp(problem.fun, problem.bc, problem.x, problem.y, verbose=3)


def test_a_callback_exception_propagates_with_its_traceback():
    calls = []

    def failing_fun(x, y):
        calls.append(x.size)
        if len(calls) > 3:
            raise ZeroDivisionError("boom inside fun")
        return np.vstack((y[1], y[0]))

    problem = problems.exponential()
    with pytest.raises(ZeroDivisionError, match="boom inside fun") as info:
        solve_bvp(failing_fun, problem.bc, problem.x, problem.y)
    assert any(entry.name == "failing_fun" for entry in info.traceback)
    # The solve stopped at the first failure.
    assert len(calls) == 4


def test_a_malformed_return_during_the_solve_raises_value_error():
    problem = problems.exponential()
    calls = []

    def fun(x, y):
        calls.append(1)
        return np.vstack((y[1], y[0])) if len(calls) < 3 else y[:1]

    with pytest.raises(ValueError, match=r"actually has \(1, "):
        solve_bvp(fun, problem.bc, problem.x, problem.y)


def test_one_callback_per_pass():
    # The collocation passes and the error indicators call fun once for all
    # their points; the finite-difference Jacobian once per perturbed unknown.
    problem = problems.exponential()
    sizes = []

    def fun(x, y):
        sizes.append(x.size)
        return problem.fun(x, y)

    res = solve_bvp(fun, problem.bc, problem.x, problem.y, tol=1e-8, error_control="error",
                    fun_jac=problem.fun_jac, bc_jac=problem.bc_jac, order=4)
    assert res.status == 0
    stats = res.stats
    estimates = sum(m["max_local_error"] is not None for m in stats["mesh_history"])
    # The check of the guess, the residual passes, the error indicators of
    # each converged mesh, scipy's residuals of the result.
    assert len(sizes) == 1 + stats["residual_evaluations"] + estimates + 1
    # Each pass hands over all its points at once: on the largest mesh of N
    # intervals, the 2N + 1 collocation points of order 4, or the indicators'
    # three points per interval (five-point Lobatto without the nodes).
    largest = max(m["intervals"] for m in stats["mesh_history"])
    assert max(sizes) == max(2 * largest + 1, 3 * largest)


def test_threads_give_the_same_solution():
    problem = problems.shock()
    one = solve(problem, tol=1e-5, threads=1)
    two = solve(problem, tol=1e-5, threads=2)
    np.testing.assert_array_equal(one.y, two.y)
