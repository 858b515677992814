"""The problems of scipy's solve_bvp test suite, from their equations and
exact solutions: each gives fun, bc, a mesh and guess, optional p, and the
exact solution (and parameter) to measure true errors against."""

import math
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np


@dataclass
class Problem:
    name: str
    fun: Callable
    bc: Callable
    x: np.ndarray
    y: np.ndarray
    exact: Callable  # x -> values of the components compared, shape (c, len(x))
    p: Optional[np.ndarray] = None
    exact_p: Optional[np.ndarray] = None
    fun_jac: Optional[Callable] = None
    bc_jac: Optional[Callable] = None
    kwargs: dict = field(default_factory=dict)


def exponential():
    """y'' = y, y(0) = 1, y(1) = 0: y = (e^{-x} - e^{x-2}) / (1 - e^{-2})."""
    def fun(x, y):
        return np.vstack((y[1], y[0]))

    def bc(ya, yb):
        return np.array([ya[0] - 1, yb[0]])

    def fun_jac(x, y):
        jac = np.zeros((2, 2, x.size))
        jac[0, 1] = 1
        jac[1, 0] = 1
        return jac

    def bc_jac(ya, yb):
        return np.array([[1.0, 0.0], [0.0, 0.0]]), np.array([[0.0, 0.0], [1.0, 0.0]])

    def exact(x):
        u = (np.exp(-x) - np.exp(x - 2)) / (1 - np.exp(-2))
        du = (-np.exp(-x) - np.exp(x - 2)) / (1 - np.exp(-2))
        return np.vstack((u, du))

    x = np.linspace(0, 1, 5)
    return Problem("exponential", fun, bc, x, np.zeros((2, x.size)), exact,
                   fun_jac=fun_jac, bc_jac=bc_jac)


def sturm_liouville():
    """y'' + k^2 y = 0, y(0) = y(1) = 0, y'(0) = k: the eigenvalue k = pi
    as an unknown parameter, y = sin(pi x)."""
    def fun(x, y, p):
        return np.vstack((y[1], -p[0] ** 2 * y[0]))

    def bc(ya, yb, p):
        return np.array([ya[0], yb[0], ya[1] - p[0]])

    def fun_jac(x, y, p):
        df_dy = np.zeros((2, 2, x.size))
        df_dy[0, 1] = 1
        df_dy[1, 0] = -p[0] ** 2
        df_dp = np.zeros((2, 1, x.size))
        df_dp[1, 0] = -2 * p[0] * y[0]
        return df_dy, df_dp

    def bc_jac(ya, yb, p):
        dya = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
        dyb = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
        dp = np.array([[0.0], [0.0], [-1.0]])
        return dya, dyb, dp

    def exact(x):
        return np.vstack((np.sin(np.pi * x), np.pi * np.cos(np.pi * x)))

    x = np.linspace(0, 1, 5)
    y = np.vstack((np.sin(3 * x), 3 * np.cos(3 * x)))
    return Problem("sturm-liouville", fun, bc, x, y, exact, p=np.array([3.0]),
                   exact_p=np.array([np.pi]), fun_jac=fun_jac, bc_jac=bc_jac)


def shock(eps=1e-3):
    """eps y'' + x y' = -eps pi^2 cos(pi x) - pi x sin(pi x) on [-1, 1],
    y(-1) = -2, y(1) = 0: y = cos(pi x) + erf(x / sqrt(2 eps)) / erf(1 / sqrt(2 eps))."""
    def fun(x, y):
        return np.vstack((
            y[1],
            -(x * y[1] + eps * np.pi ** 2 * np.cos(np.pi * x) + np.pi * x * np.sin(np.pi * x)) / eps,
        ))

    def bc(ya, yb):
        return np.array([ya[0] + 2, yb[0]])

    erf = np.vectorize(math.erf)

    def exact(x):
        return (np.cos(np.pi * x) + erf(x / np.sqrt(2 * eps)) / math.erf(1 / np.sqrt(2 * eps)))[None, :]

    x = np.linspace(-1, 1, 5)
    return Problem("shock", fun, bc, x, np.zeros((2, x.size)), exact, kwargs={"max_nodes": 100_000})


def big(pairs=50):
    """The exponential problem y'' = y, y(0) = 1, y(1) = 0, as `pairs`
    uncoupled copies: a system of 2 * pairs components."""
    def fun(x, y):
        f = np.empty_like(y)
        f[0::2] = y[1::2]
        f[1::2] = y[0::2]
        return f

    def bc(ya, yb):
        return np.concatenate((ya[0::2] - 1, yb[0::2]))

    def exact(x):
        u = (np.exp(-x) - np.exp(x - 2)) / (1 - np.exp(-2))
        return np.tile(u, (pairs, 1))

    x = np.linspace(0, 1, 5)
    return Problem("big", fun, bc, x, np.zeros((2 * pairs, x.size)), exact)


NONLINEAR_BC = dict(io_a=0.01, io_c=1.0e-4, v=0.5, f=0.38)


def nonlinear_bc():
    """phi'' = 0 on [0, 1] with Butler-Volmer boundary conditions
    phi'(0) = -i_A(phi(0)), phi'(1) = i_C(phi(1)): phi is affine,
    phi = alpha + beta x, with (alpha, beta) the root of the two conditions."""
    c = NONLINEAR_BC

    def current(io, h):
        return io * (np.exp(c["f"] * h) - np.exp(-(1 - c["f"]) * h))

    def fun(x, y):
        return np.vstack((y[1], np.zeros_like(x)))

    def bc(ya, yb):
        return np.array([
            current(c["io_a"], -ya[0]) + ya[1],
            current(c["io_c"], c["v"] - yb[0] - 1.0) - yb[1],
        ])

    # The affine solution: Newton's method on (alpha, beta).
    z = np.zeros(2)
    for _ in range(50):
        g = bc(np.array([z[0], z[1]]), np.array([z[0] + z[1], z[1]]))
        h = 1e-7
        jac = np.empty((2, 2))
        for j in range(2):
            dz = np.zeros(2)
            dz[j] = h
            zp, zm = z + dz, z - dz
            jac[:, j] = (bc(np.array([zp[0], zp[1]]), np.array([zp[0] + zp[1], zp[1]]))
                         - bc(np.array([zm[0], zm[1]]), np.array([zm[0] + zm[1], zm[1]]))) / (2 * h)
        z = z - np.linalg.solve(jac, g)
    alpha, beta = z

    def exact(x):
        return np.vstack((alpha + beta * x, np.full_like(x, beta)))

    x = np.linspace(0, 1, 5)
    return Problem("nonlinear-bc", fun, bc, x, np.zeros((2, x.size)), exact)


ALL = [exponential, sturm_liouville, shock, big, nonlinear_bc]


def true_error(problem, sol, p=None):
    """Max absolute error of the compared components on a fine grid, and of
    the parameters."""
    xs = np.linspace(problem.x[0], problem.x[-1], 2001)
    expected = problem.exact(xs)
    values = sol(xs)
    got = values[0::2] if problem.name == "big" else values[: expected.shape[0]]
    err = np.abs(got - expected).max()
    if problem.exact_p is not None:
        err = max(err, np.abs(p - problem.exact_p).max())
    return err
