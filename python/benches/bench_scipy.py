"""Times contbvp.solve_bvp against scipy.integrate.solve_bvp on the test
problems at equal tolerance (same mesh, guess and callbacks; best of k
runs), with the true errors of both.

    python python/benches/bench_scipy.py
"""

import os
import sys
import time

import numpy as np
from scipy.integrate import solve_bvp as scipy_solve_bvp

from contbvp import solve_bvp

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
import problems  # noqa: E402


def best_of(k, f):
    best, result = float("inf"), None
    for _ in range(k):
        start = time.perf_counter()
        result = f()
        best = min(best, time.perf_counter() - start)
    return best, result


def main():
    print("| problem | tol | contbvp ms | nodes | true error | scipy ms | nodes | true error | speed-up |")
    print("|---|---|---|---|---|---|---|---|---|")
    for make in problems.ALL:
        problem = make()
        for tol in (1e-3, 1e-6):
            args = dict(problem.kwargs, tol=tol)
            if problem.p is not None:
                args["p"] = problem.p
            run = lambda solver: solver(problem.fun, problem.bc, problem.x, problem.y, **args)
            ours_t, ours = best_of(5, lambda: run(solve_bvp))
            theirs_t, theirs = best_of(5, lambda: run(scipy_solve_bvp))
            ours_e = problems.true_error(problem, ours.sol, ours.p)
            theirs_e = problems.true_error(problem, theirs.sol, theirs.p)
            print(f"| {problem.name} | {tol:g} | {1e3 * ours_t:.2f} | {ours.x.size} | {ours_e:.1e} "
                  f"| {1e3 * theirs_t:.2f} | {theirs.x.size} | {theirs_e:.1e} | {theirs_t / ours_t:.1f}× |")


if __name__ == "__main__":
    main()
