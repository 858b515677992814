"""Does the pip package casadi solve a small NLP with IPOPT here?
Rosenbrock with a constraint: min (1-x)^2 + 100 (y-x^2)^2  s.t. x^2 + y^2 <= 1.5.
Known optimum: (x, y) ~ (0.9072, 0.8228) on the constraint (objective ~0.00861)."""
import casadi as ca
x = ca.SX.sym("x", 2)
nlp = {"x": x, "f": (1 - x[0])**2 + 100 * (x[1] - x[0]**2)**2, "g": x[0]**2 + x[1]**2}
solver = ca.nlpsol("s", "ipopt", nlp, {"ipopt.print_level": 0, "print_time": 0})
sol = solver(x0=[-1.0, 2.0], lbg=-ca.inf, ubg=1.5)
print("casadi", ca.__version__, "status", solver.stats()["return_status"],
      "iterations", solver.stats()["iter_count"], "x*", sol["x"].full().ravel().tolist(), "f*", float(sol["f"]))
