"""The standard set of contbvp-benches solved with scipy.integrate.solve_bvp.

Mirrors benches/src/lib.rs: same problems, intervals, continuation
parameters, uniform initial meshes, initial guesses and error measures.
scipy gets analytic Jacobians (fun_jac, bc_jac), its strongest setting;
tol is scipy's relative residual tolerance, bc_tol its default (= tol),
max_nodes = 10**6. Timing: one warm-up call, then
k = clamp(ceil(0.5 s / t1), 3, 50) timed calls, best of k (the same rule as
the Rust side's best_of).

Usage: python standard_set.py [OUT_JSON]
"""

import json
import math
import os
import platform
import sys
import time

import numpy as np
import scipy
from scipy.integrate import solve_bvp

TOLERANCES = [1e-6, 1e-8]
LINEAR_SEED = 20_240_917
TROESCH_SLOPE_MU5 = 4.575_046_140e-2
MASK = (1 << 64) - 1


class SplitMix64:
    """Bit-for-bit the generator of benches/src/lib.rs."""

    def __init__(self, seed):
        self.state = seed & MASK

    def next_u64(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & MASK
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        return z ^ (z >> 31)

    def uniform(self):
        return (self.next_u64() >> 11) * (1.0 / (1 << 53))

    def symmetric(self):
        return 2.0 * self.uniform() - 1.0


def linear_system(n, seed):
    rng = SplitMix64(seed)
    a = [rng.symmetric() for _ in range(n * n)]
    ba = []
    for k in range(n * n):
        identity = 1.0 if k // n == k % n else 0.0
        ba.append(identity + 0.05 * rng.symmetric())
    bb = [0.05 * rng.symmetric() for _ in range(n * n)]
    c = [rng.symmetric() for _ in range(n)]
    d = [rng.symmetric() for _ in range(n)]
    omega = [1.0 + 4.0 * rng.uniform() for _ in range(n)]
    r = lambda v: np.array(v).reshape(n, n)
    return r(a), r(ba), r(bb), np.array(c), np.array(d), np.array(omega)


def bratu_theta(lam, lower=True):
    c = math.sqrt(2.0 * lam)
    theta = 1.0 if lower else 10.0
    for _ in range(100):
        g = theta - c * math.cosh(theta / 4.0)
        dg = 1.0 - c * math.sinh(theta / 4.0) / 4.0
        theta -= g / dg
    return theta


def bratu_exact(x):
    theta = bratu_theta(1.0)
    return -2.0 * np.log(np.cosh((x - 0.5) * theta / 2.0) / math.cosh(theta / 4.0))


def layer_exact(eps, s):
    return np.expm1(-s / eps) / math.expm1(-1.0 / eps)


def nodal_error(exact):
    return lambda sol: float(np.max(np.abs(sol.y[0] - exact(sol.x))))


def jac2(lower_left, lower_right):
    """2x2xm Jacobian [[0, 1], [ll, lr]]."""
    m = lower_left.shape[0]
    j = np.zeros((2, 2, m))
    j[0, 1] = 1.0
    j[1, 0] = lower_left
    j[1, 1] = lower_right
    return j


def case_bratu():
    fun = lambda x, y: np.vstack([y[1], -np.exp(y[0])])
    jac = lambda x, y: jac2(-np.exp(y[0]), np.zeros_like(x))
    bc = lambda ya, yb: np.array([ya[0], yb[0]])
    bcj = lambda ya, yb: (np.array([[1.0, 0], [0, 0]]), np.array([[0, 0], [1.0, 0]]))
    guess = lambda x: np.zeros((2, x.size))
    return dict(interval=(0.0, 1.0), intervals=10, fun=fun, jac=jac, bc=bc, bcj=bcj,
                guess=guess, error=nodal_error(bratu_exact))


def case_troesch(mu=5.0):
    fun = lambda x, y: np.vstack([y[1], mu * np.sinh(mu * y[0])])
    jac = lambda x, y: jac2(mu * mu * np.cosh(mu * y[0]), np.zeros_like(x))
    bc = lambda ya, yb: np.array([ya[0], yb[0] - 1.0])
    bcj = lambda ya, yb: (np.array([[1.0, 0], [0, 0]]), np.array([[0, 0], [1.0, 0]]))
    guess = lambda x: np.vstack([x, np.ones_like(x)])
    return dict(interval=(0.0, 1.0), intervals=10, fun=fun, jac=jac, bc=bc, bcj=bcj,
                guess=guess, error=lambda sol: abs(float(sol.y[1, 0]) - TROESCH_SLOPE_MU5))


def case_layer(eps):
    fun = lambda x, y: np.vstack([y[1], -y[1] / eps])
    jac = lambda x, y: jac2(np.zeros_like(x), np.full_like(x, -1.0 / eps))
    bc = lambda ya, yb: np.array([ya[0], yb[0] - 1.0])
    bcj = lambda ya, yb: (np.array([[1.0, 0], [0, 0]]), np.array([[0, 0], [1.0, 0]]))
    guess = lambda x: np.vstack([x, np.ones_like(x)])
    return dict(interval=(0.0, 1.0), intervals=10, fun=fun, jac=jac, bc=bc, bcj=bcj,
                guess=guess, error=nodal_error(lambda s: layer_exact(eps, s)))


def case_eigenvalue():
    fun = lambda x, y, p: np.vstack([y[1], -p[0] * y[0]])

    def jac(x, y, p):
        dfdp = np.zeros((2, 1, x.size))
        dfdp[1, 0] = -y[0]
        return jac2(np.full_like(x, -p[0]), np.zeros_like(x)), dfdp

    bc = lambda ya, yb, p: np.array([ya[0], yb[0], ya[1] - 1.0])
    bcj = lambda ya, yb, p: (
        np.array([[1.0, 0], [0, 0], [0, 1.0]]),
        np.array([[0, 0], [1.0, 0], [0, 0]]),
        np.zeros((3, 1)),
    )
    guess = lambda x: np.vstack([x * (1.0 - x), 1.0 - 2.0 * x])
    return dict(interval=(0.0, 1.0), intervals=10, fun=fun, jac=jac, bc=bc, bcj=bcj,
                guess=guess, p=[8.0], error=lambda sol: abs(float(sol.p[0]) - math.pi ** 2))


def case_periodic():
    fun = lambda x, y: np.vstack(
        [y[1], np.cos(x) + np.sin(x) ** 3 - y[1] - y[0] - y[0] ** 3])
    jac = lambda x, y: jac2(-1.0 - 3.0 * y[0] ** 2, np.full_like(x, -1.0))
    bc = lambda ya, yb: np.array([ya[0] - yb[0], ya[1] - yb[1]])
    bcj = lambda ya, yb: (np.eye(2), -np.eye(2))
    guess = lambda x: np.zeros((2, x.size))
    return dict(interval=(0.0, 2.0 * math.pi), intervals=20, fun=fun, jac=jac, bc=bc,
                bcj=bcj, guess=guess, error=nodal_error(np.sin))


def case_cubic():
    fun = lambda x, y: np.vstack([y[1], 2.0 * y[0] ** 3])
    jac = lambda x, y: jac2(6.0 * y[0] ** 2, np.zeros_like(x))
    bc = lambda ya, yb: np.array([ya[0] - 1.0, yb[0] - 0.5])
    bcj = lambda ya, yb: (np.array([[1.0, 0], [0, 0]]), np.array([[0, 0], [1.0, 0]]))
    guess = lambda x: np.vstack([1.0 - 0.5 * x, np.full_like(x, -0.5)])
    return dict(interval=(0.0, 1.0), intervals=10, fun=fun, jac=jac, bc=bc, bcj=bcj,
                guess=guess, error=nodal_error(lambda s: 1.0 / (1.0 + s)))


def case_linear(n):
    a, ba, bb, c, d, omega = linear_system(n, LINEAR_SEED)
    exact = lambda s: c[:, None] + d[:, None] * np.sin(omega[:, None] * np.atleast_1d(s)[None, :])
    dexact = lambda s: (d * omega)[:, None] * np.cos(omega[:, None] * s[None, :])
    y0, y1 = exact(0.0)[:, 0], exact(1.0)[:, 0]
    fun = lambda x, y: dexact(x) + a @ (y - exact(x))
    jac = lambda x, y: np.repeat(a[:, :, None], x.size, axis=2)
    bc = lambda ya, yb: ba @ (ya - y0) + bb @ (yb - y1)
    bcj = lambda ya, yb: (ba, bb)
    guess = lambda x: np.zeros((n, x.size))
    err = lambda sol: float(np.max(np.abs(sol.y - exact(sol.x))))
    return dict(interval=(0.0, 1.0), intervals=10, fun=fun, jac=jac, bc=bc, bcj=bcj,
                guess=guess, error=err)


CASES = [
    ("bratu", case_bratu),
    ("troesch", case_troesch),
    ("layer-1e-3", lambda: case_layer(1e-3)),
    ("layer-1e-4", lambda: case_layer(1e-4)),
    ("eigenvalue", case_eigenvalue),
    ("periodic", case_periodic),
    ("cubic", case_cubic),
    ("linear-8", lambda: case_linear(8)),
]


def best_of(f, budget=0.5, min_reps=3, max_reps=50):
    start = time.perf_counter()
    result = f()
    first = time.perf_counter() - start
    reps = min(max(math.ceil(budget / max(first, 1e-9)), min_reps), max_reps)
    best = math.inf
    for _ in range(reps):
        start = time.perf_counter()
        result = f()
        best = min(best, time.perf_counter() - start)
    return best, reps, result


def environment():
    env = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        "OPENBLAS_L2_SIZE": os.environ.get("OPENBLAS_L2_SIZE"),
        "NVPL_BLAS_DEBUG_CPU_TYPE": os.environ.get("NVPL_BLAS_DEBUG_CPU_TYPE"),
    }
    try:
        from threadpoolctl import threadpool_info

        env["blas"] = [
            {k: info.get(k) for k in ("internal_api", "version", "architecture",
                                      "num_threads", "threading_layer")}
            for info in threadpool_info()
        ]
    except ImportError:
        env["blas"] = "threadpoolctl not installed"
    return env


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.normpath(os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "results", "scipy_standard_set.json"))
    rows = []
    for name, make in CASES:
        case = make()
        a, b = case["interval"]
        mesh = np.linspace(a, b, case["intervals"] + 1)
        y_guess = case["guess"](mesh)
        for tol in TOLERANCES:
            kwargs = dict(fun_jac=case["jac"], bc_jac=case["bcj"], tol=tol, max_nodes=10 ** 6)
            if "p" in case:
                kwargs["p"] = case["p"]
            run = lambda: solve_bvp(case["fun"], case["bc"], mesh, y_guess, **kwargs)
            t, reps, sol = best_of(run)
            row = dict(problem=name, tol=tol, nodes=int(sol.x.size), error=case["error"](sol),
                       time=t, reps=reps, status=int(sol.status), niter=int(sol.niter))
            rows.append(row)
            print(f"{name:<11} tol {tol:.0e}: nodes {row['nodes']:>6} err {row['error']:.2e} "
                  f"time {1e3 * t:9.3f} ms (best of {reps}) status {row['status']} "
                  f"niter {row['niter']}", flush=True)
    report = dict(environment=environment(), rows=rows)
    print(json.dumps(report["environment"]))
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        json.dump(report, f, indent=1)
    print(f"written to {out}")


if __name__ == "__main__":
    main()
