"""The examples of scipy's solve_bvp documentation, solved with contbvp:
Bratu's problem with its two solutions, and a Sturm-Liouville eigenvalue
problem with the eigenvalue as an unknown parameter. Prints the results
and, with matplotlib installed, writes scipy_examples.png.

    python python/examples/scipy_examples.py
"""

import numpy as np

from contbvp import solve_bvp


def bratu():
    """y'' + exp(y) = 0, y(0) = y(1) = 0, from two guesses."""
    def fun(x, y):
        return np.vstack((y[1], -np.exp(y[0])))

    def bc(ya, yb):
        return np.array([ya[0], yb[0]])

    x = np.linspace(0, 1, 5)
    y_a = np.zeros((2, x.size))
    y_b = np.zeros((2, x.size))
    y_b[0] = 3
    res_a = solve_bvp(fun, bc, x, y_a)
    res_b = solve_bvp(fun, bc, x, y_b)
    # Closed form: y'(0) = theta tanh(theta / 4), theta = sqrt(2) cosh(theta / 4),
    # one root per solution.
    for name, res, theta in (("lower", res_a, 1.0), ("upper", res_b, 10.0)):
        for _ in range(200):
            theta = (np.sqrt(2) * np.cosh(theta / 4) if name == "lower"
                     else 4 * np.arccosh(theta / np.sqrt(2)))
        exact = theta * np.tanh(theta / 4)
        print(f"Bratu, {name} solution: status {res.status}, {res.x.size} nodes, "
              f"y'(0) = {res.sol(0.0)[1]:.10f} (closed form {exact:.10f})")
    return res_a, res_b


def sturm_liouville():
    """y'' + k^2 y = 0, y(0) = y(1) = 0, y'(0) = k: the eigenvalue k."""
    def fun(x, y, p):
        return np.vstack((y[1], -p[0] ** 2 * y[0]))

    def bc(ya, yb, p):
        return np.array([ya[0], yb[0], ya[1] - p[0]])

    x = np.linspace(0, 1, 5)
    y = np.zeros((2, x.size))
    y[0, 1] = 1
    y[0, 3] = -1
    res = solve_bvp(fun, bc, x, y, p=[6])
    print(f"Sturm-Liouville: status {res.status}, k = {res.p[0]:.10f} (2 pi = {2 * np.pi:.10f})")
    return res


def main():
    res_a, res_b = bratu()
    res_sl = sturm_liouville()
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    x_plot = np.linspace(0, 1, 100)
    left.plot(x_plot, res_a.sol(x_plot)[0], label="y_a")
    left.plot(x_plot, res_b.sol(x_plot)[0], label="y_b")
    left.set_title("Bratu's problem")
    left.legend()
    right.plot(x_plot, res_sl.sol(x_plot)[0])
    right.set_title(f"Sturm-Liouville, k = {res_sl.p[0]:.6f}")
    for ax in (left, right):
        ax.set_xlabel("x")
    fig.savefig("scipy_examples.png", dpi=80)


if __name__ == "__main__":
    main()
