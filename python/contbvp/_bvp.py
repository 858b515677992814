"""scipy's ``solve_bvp`` interface on the collocation solver."""

import warnings

import numpy as np

from . import _contbvp
from ._checks import check_common, check_mesh_and_guess, check_params, check_return

EPS = np.finfo(float).eps

TERMINATION_MESSAGES = {
    0: "The algorithm converged to the desired accuracy.",
    1: "The maximum number of mesh nodes is exceeded.",
    2: "A singular Jacobian encountered when solving the collocation system.",
    3: "The solver did not meet the tolerances.",
}

# How often the residual control is tightened to meet scipy's criterion.
MAX_TIGHTENINGS = 4


class BVPResult(dict):
    """The result of :func:`solve_bvp`, as scipy's: a dict whose keys are
    also attributes.

    Attributes
    ----------
    sol : Interpolant
        The solution as a callable: ``sol(x)`` has shape (n,) for a scalar
        ``x`` and (n, len(x)) for an array, ``sol(x, 1)`` is its derivative.
    p : ndarray or None, shape (k,)
        The unknown parameters found, None if there were none.
    x : ndarray, shape (m,)
        The final mesh.
    y : ndarray, shape (n, m)
        The solution at the mesh nodes.
    yp : ndarray, shape (n, m)
        Its derivative at the mesh nodes.
    rms_residuals : ndarray, shape (m - 1,)
        scipy's relative residual of each interval: the RMS over the
        interval of (sol'(x) - f(x, sol(x))) / (1 + |f(x, sol(x))|), by
        5-point Lobatto quadrature.
    niter : int
        Mesh passes over all attempts.
    status : int
        0 success, 1 the maximum number of mesh nodes exceeded, 2 a
        singular Jacobian, 3 the tolerances not met (residuals, ``bc_tol``,
        or Newton's method failing on every mesh tried).
    message : str
        A description of the termination.
    success : bool
        ``status == 0``.
    max_error : float
        The solver's own scaled error estimate (1 = the tolerance): the
        verified global error under ``error_control="error"``, the largest
        residual indicator under ``"residual"``.
    parameter_errors : ndarray, shape (k,) or None
        The estimated absolute error of each unknown parameter, from the
        verification's mesh halving (``error_control="error"``); None
        without parameters or without a verification.
    bc_residual : float
        The max norm of the boundary residual.
    stats : dict
        The solver's work (Newton iterations, Jacobians, meshes, seconds).
    """

    def __getattr__(self, name):
        try:
            return self[name]
        except KeyError as e:
            raise AttributeError(name) from e

    __setattr__ = dict.__setitem__
    __delattr__ = dict.__delitem__

    def __repr__(self):
        keys = sorted(self.keys())
        width = max(map(len, keys)) + 1
        return "\n".join(f"{k.rjust(width)}: {self[k]!r}" for k in keys)

    def __dir__(self):
        return list(self.keys())


def _with_params(f, with_params):
    return f if with_params else (lambda *args: f(*args[:-1]))


def rms_residuals(fun_p, sol, p):
    """scipy's relative residuals of ``sol`` for ``fun_p(x, y, p)``."""
    x = sol.x
    h = np.diff(x)
    middle = x[:-1] + 0.5 * h
    shift = 0.5 * h * np.sqrt(3 / 7)
    points = np.concatenate([middle, middle + shift, middle - shift])
    f = np.asarray(fun_p(points, sol(points), p), dtype=float)
    r = (sol(points, 1) - f) / (1 + np.abs(f))
    r2 = np.sum(r * r, axis=0)
    k = h.shape[0]
    return np.sqrt(0.5 * (32 / 45 * r2[:k] + 49 / 90 * (r2[k : 2 * k] + r2[2 * k :])))


def solve_bvp(
    fun,
    bc,
    x,
    y,
    p=None,
    S=None,
    fun_jac=None,
    bc_jac=None,
    tol=1e-3,
    max_nodes=1000,
    verbose=0,
    bc_tol=None,
    *,
    order=6,
    error_control="residual",
    threads=None,
):
    """Solve a boundary value problem for a system of ODEs.

    The interface of :func:`scipy.integrate.solve_bvp`: solves
    ``dy / dx = f(x, y, p)`` on ``a <= x <= b`` with ``bc(y(a), y(b), p) = 0``
    by Lobatto IIIA collocation of order 4 or 6 on an adaptive mesh.

    Parameters
    ----------
    fun : callable
        ``fun(x, y)`` or, with parameters, ``fun(x, y, p)``: the right-hand
        side, vectorized: ``x`` has shape (m,), ``y`` shape (n, m), ``p``
        shape (k,); returns shape (n, m).
    bc : callable
        ``bc(ya, yb)`` or ``bc(ya, yb, p)``: the boundary residuals, shape
        (n + k,).
    x : array_like, shape (m,)
        The initial mesh, strictly increasing, from a to b.
    y : array_like, shape (n, m)
        The initial guess at the mesh nodes.
    p : array_like, shape (k,), optional
        The initial guess of unknown parameters; none if omitted.
    S : None
        scipy's singular term ``S y / (x - a)``. Not supported: a ValueError
        if given (rewrite the problem in a regular form, or start the
        interval at a small ``a > 0`` with the series solution there).
    fun_jac : callable, optional
        ``fun_jac(x, y)`` returning ``df_dy`` of shape (n, n, m), or
        ``fun_jac(x, y, p)`` returning ``(df_dy, df_dp)`` with ``df_dp`` of
        shape (n, k, m). Central finite differences if omitted (one
        vectorized call of ``fun`` per perturbed unknown).
    bc_jac : callable, optional
        ``bc_jac(ya, yb)`` returning ``(dbc_dya, dbc_dyb)``, or
        ``bc_jac(ya, yb, p)`` returning ``(dbc_dya, dbc_dyb, dbc_dp)``, of
        shapes (n + k, n), (n + k, n), (n + k, k). Finite differences if
        omitted.
    tol : float, optional
        The tolerance, 1e-3 by default. With ``error_control="residual"``,
        scipy's meaning: every interval's relative residual
        (``rms_residuals``) below ``tol``. With ``"error"``, a bound on the
        verified global error: ``|y - y_exact| <= tol * (1 + |y|)``
        componentwise at and between the nodes.
    max_nodes : int, optional
        The largest number of mesh nodes, 1000 by default; exceeding it
        ends the solve with status 1.
    verbose : {0, 1, 2}, optional
        0 silent, 1 a termination report, 2 also one line per mesh pass.
    bc_tol : float, optional
        The tolerance on the max norm of the boundary residuals; ``tol``
        by default.
    order : {6, 4}, keyword-only
        The collocation order: 6 (four Lobatto points, the default: fewer
        nodes for the same tolerance) or 4 (three points, scipy's scheme).
    error_control : {"residual", "error"}, keyword-only
        What ``tol`` bounds: scipy's residuals (the default) or the
        verified global error, which costs about twice the work.
    threads : int, optional, keyword-only
        Threads of the solver's passes: 1 for the calling thread only, k > 1
        for a pool of k; by default passes move to the global pool once they
        are slow enough to gain. Python callbacks run one at a time either
        way; the solution is the same bit for bit.

    Returns
    -------
    BVPResult
        With the fields of scipy's result: ``sol``, ``p``, ``x``, ``y``,
        ``yp``, ``rms_residuals``, ``niter``, ``status``, ``message``,
        ``success``; and ``max_error``, ``parameter_errors``, ``bc_residual``,
        ``stats``.

    Raises
    ------
    ValueError, TypeError
        For malformed arguments or callback returns, with the shapes.
        Failures of the solver are a ``status``, not an exception; an
        exception raised in a callback stops the solve and propagates.

    Notes
    -----
    The solver is adaptive-mesh Lobatto IIIA collocation with condensed
    interior stages and a structured elimination of the Newton matrix.
    Under ``error_control="residual"`` its own control holds
    ``h * RMS(sol' - f) <= tol * (1 + |y|)`` on every interval (its
    ``rtol`` and ``atol`` are both ``tol``); since that is not scipy's
    criterion, the result is then checked against scipy's
    (``rms_residuals < tol``) and re-solved from itself with the solver's
    tolerances tightened until it holds (at most four times), so that
    status 0 means what it means in scipy. Under ``"error"`` the solver's
    mesh-halving estimate of the global error is held below ``tol`` with
    ``rtol = atol = tol`` and ``max_nodes`` counts the halved mesh, which
    is the one returned; ``rms_residuals`` are reported, not held.

    Examples
    --------
    Bratu's problem ``y'' + exp(y) = 0, y(0) = y(1) = 0``:

    >>> import numpy as np
    >>> from contbvp import solve_bvp
    >>> def fun(x, y):
    ...     return np.vstack((y[1], -np.exp(y[0])))
    >>> def bc(ya, yb):
    ...     return np.array([ya[0], yb[0]])
    >>> x = np.linspace(0, 1, 5)
    >>> res = solve_bvp(fun, bc, x, np.zeros((2, x.size)))
    >>> res.status, round(float(res.sol(0.5)[0]), 4)
    (0, 0.1405)
    """
    x, y = check_mesh_and_guess(x, y)
    p, with_params = check_params(p)
    if S is not None:
        raise ValueError(
            "contbvp.solve_bvp does not support the singular term `S`: rewrite the problem "
            "in a regular form, or start the interval at a small a > 0 with the series "
            "solution there."
        )
    if verbose not in (0, 1, 2):
        raise ValueError("`verbose` must be in [0, 1, 2].")
    check_common(order, error_control, threads)
    if not np.isfinite(tol) or tol <= 0:
        raise ValueError(f"`tol` must be finite and positive, got {tol!r}.")
    if tol < 100 * EPS:
        warnings.warn(f"`tol` is too low, setting to {100 * EPS:.2e}", stacklevel=2)
        tol = 100 * EPS
    bc_tol = tol if bc_tol is None else float(bc_tol)
    if not np.isfinite(bc_tol) or bc_tol <= 0:
        raise ValueError(f"`bc_tol` must be finite and positive, got {bc_tol!r}.")
    max_nodes = int(max_nodes)
    n, m = y.shape
    k = p.shape[0]

    fun_p = _with_params(fun, with_params)
    bc_p = _with_params(bc, with_params)
    check_return("fun", fun_p(x, y, p), (n, m))
    check_return("bc", bc_p(y[:, 0], y[:, -1], p), (n + k,))
    if fun_jac is not None:
        jac = _with_params(fun_jac, with_params)(x, y, p)
        if with_params:
            if not (isinstance(jac, tuple) and len(jac) == 2):
                raise TypeError("`fun_jac` must return (df_dy, df_dp) when `p` is given.")
            check_return("fun_jac", jac[0], (n, n, m))
            check_return("fun_jac", jac[1], (n, k, m))
        else:
            check_return("fun_jac", jac, (n, n, m))
    if bc_jac is not None:
        jac = _with_params(bc_jac, with_params)(y[:, 0], y[:, -1], p)
        shapes = [(n + k, n), (n + k, n)] + ([(n + k, k)] if with_params else [])
        if not (isinstance(jac, tuple) and len(jac) == len(shapes)):
            raise TypeError(f"`bc_jac` must return a tuple of {len(shapes)} arrays.")
        for block, shape in zip(jac, shapes):
            check_return("bc_jac", block, shape)

    if error_control == "error":
        max_intervals = max((max_nodes - 1) // 2, 1)
    else:
        max_intervals = max(max_nodes - 1, 1)
    rtol = atol = tol
    start = None
    niter = 0
    history = []
    for _ in range(MAX_TIGHTENINGS + 1):
        kind, detail, sol = _contbvp.solve(
            fun, bc, fun_jac, bc_jac, x, y.T.ravel(), n, p, with_params,
            order, error_control, rtol, atol, bc_tol, max_intervals, threads, start,
        )
        if sol is not None:
            niter += len(sol.stats["mesh_history"])
            history += sol.stats["mesh_history"]
        if kind != "success" or error_control == "error":
            break
        residuals = rms_residuals(fun_p, sol, sol.p)
        worst = residuals.max()
        if worst < tol or rtol < 1e-12:
            break
        factor = np.clip((0.5 * tol / worst) ** ((order + 1) / order), 1e-3, 0.5)
        rtol = max(rtol * factor, 1e-13)
        atol = max(atol * factor, 1e-13)
        start = sol

    if sol is None:
        yp = check_return("fun", fun_p(x, y, p), (n, m))
        sol = _contbvp.Interpolant.hermite(x, y, yp, p)
    residuals = rms_residuals(fun_p, sol, sol.p)
    status = {
        "success": 0,
        "mesh_limit": 1,
        "singular": 2,
    }.get(kind, 3)
    if status == 0 and error_control == "residual" and not residuals.max() < tol:
        status = 3
        detail = (
            f"the largest relative residual {residuals.max():.2e} exceeds tol = {tol:.2e} "
            "after tightening the solver's tolerances"
        )
    message = TERMINATION_MESSAGES[status]
    if detail:
        message += f" ({detail})"
    if verbose == 2:
        print(f"{'Mesh':>6} {'Intervals':>10} {'Newton':>7} {'Estimate':>10}")
        for i, rec in enumerate(history):
            estimate = rec["max_error"] if rec["max_error"] is not None else rec["max_local_error"]
            shown = "-" if estimate is None else f"{estimate:.2e}"
            print(f"{i + 1:>6} {rec['intervals']:>10} {rec['newton_iterations']:>7} {shown:>10}")
    if verbose >= 1:
        print(message)
        print(
            f"Solved in {niter} iterations, number of nodes {sol.x.size}.\n"
            f"Maximum relative residual: {residuals.max():.2e}\n"
            f"Maximum boundary residual: {sol.bc_residual:.2e}"
        )
    errors = sol.parameter_errors
    return BVPResult(
        sol=sol,
        p=sol.p if with_params else None,
        x=sol.x,
        y=sol.y,
        yp=sol.yp,
        rms_residuals=residuals,
        niter=niter,
        status=status,
        message=message,
        success=status == 0,
        max_error=sol.max_error,
        parameter_errors=errors if with_params and errors.size else None,
        bc_residual=sol.bc_residual,
        stats=sol.stats,
    )
