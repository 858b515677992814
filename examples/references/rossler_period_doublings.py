"""Independent reference values for the periodic-orbits example.

Rössler's system x' = -y - z, y' = x + a y, z' = b + z (x - c), b = 2,
c = 4, in a. Computed without the toolkit:

- the Hopf point of the inner equilibrium, as the root of the
  Routh-Hurwitz condition p1 p2 = p3 (scipy's brentq);
- the first two period doublings, by single shooting on the Poincaré
  section y = 0 (crossed downwards) with scipy's DOP853 at rtol 1e-12,
  atol 1e-13, the monodromy matrix from the variational equation, and
  brentq on a of (smallest real multiplier + 1). The period-2 doubling is
  computed on the second return.

Usage: python rossler_period_doublings.py [OUT_JSON]
(needs numpy and scipy; about a minute)
"""

import json
import sys

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, fsolve

B, C = 2.0, 4.0


def inner_equilibrium(a):
    x = 0.5 * (C - np.sqrt(C * C - 4 * a * B))
    return np.array([x, -x / a, x / a])


def hopf_condition(a):
    x = inner_equilibrium(a)[0]
    p1, p2, p3 = C - a - x, 1 + x / a + a * (x - C), C - 2 * x
    return p1 * p2 - p3, p2


def field(_t, u, a):
    x, y, z = u[:3]
    f = [-y - z, x + a * y, B + z * (x - C)]
    jac = np.array([[0, -1, -1], [1, a, 0], [z, 0, x - C]])
    return np.concatenate([f, (jac @ u[3:].reshape(3, 3)).ravel()])


def section(_t, u, _a):
    return u[1]


section.direction = -1


def returns(v, a, k):
    """The k-th return to y = 0 from (v[0], 0, v[1]): (time, state+monodromy)."""
    u0 = np.concatenate([[v[0], 0.0, v[1]], np.eye(3).ravel()])
    sol = solve_ivp(field, [0, 100 * k], u0, args=(a,), events=section,
                    method="DOP853", rtol=1e-12, atol=1e-13)
    hits = [(t, y) for t, y in zip(sol.t_events[0], sol.y_events[0]) if t > 1e-3]
    return hits[k - 1]


def orbit(a, v0, k):
    """The k-periodic orbit through the section near v0: (v, T, multipliers)."""
    def residual(v):
        _, u = returns(v, a, k)
        return [u[0] - v[0], u[2] - v[1]]

    v = fsolve(residual, v0, xtol=1e-13)
    t, u = returns(v, a, k)
    return v, t, np.linalg.eigvals(u[3:].reshape(3, 3))


def attractor_on_section(a):
    def flow(_t, u, a):
        return field(_t, np.concatenate([u, np.eye(3).ravel()]), a)[:3]

    sol = solve_ivp(flow, [0, 2000], [1.0, 0.0, 0.0], args=(a,), rtol=1e-10, atol=1e-11)
    sol = solve_ivp(flow, [0, 100], sol.y[:, -1], args=(a,), events=section,
                    rtol=1e-10, atol=1e-12)
    return sol.y_events[0][0][[0, 2]]


def period_doubling(k, a_lo, a_hi):
    """Brackets [a_lo, a_hi]: the k-periodic orbit is stable at a_lo."""
    v0, _, _ = orbit(a_lo, attractor_on_section(a_lo), k)

    def flip(a):
        return min(orbit(a, v0, k)[2].real) + 1.0

    a = brentq(flip, a_lo, a_hi, xtol=1e-14)
    v, t, mu = orbit(a, v0, k)
    return {"a": a, "period": t, "x0": [v[0], 0.0, v[1]],
            "multipliers": sorted(mu.real.tolist())}


def main():
    a_hopf = brentq(lambda a: hopf_condition(a)[0], 0.1, 0.15, xtol=1e-15)
    out = {
        "system": "Rössler b = 2, c = 4, parameter a",
        "scipy": scipy.__version__,
        "hopf": {"a": a_hopf, "omega": float(np.sqrt(hopf_condition(a_hopf)[1])),
                 "x": inner_equilibrium(a_hopf).tolist()},
        "period_doubling_1": period_doubling(1, 0.33, 0.34),
        "period_doubling_2": period_doubling(2, 0.37, 0.38),
    }
    text = json.dumps(out, indent=2)
    print(text)
    if len(sys.argv) > 1:
        with open(sys.argv[1], "w", encoding="utf-8") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
