"""The rolling disk of Section 2.2 (Putkaradze & Rogers) as a direct method:
CasADi direct collocation, solved with IPOPT, warm-started along the path
weights alpha of our continuation's branch.

The optimal control problem is DiskTracking of
models/rolling-control/src/disk.rs (dynamics, running cost, boundary
conditions, horizon) with the mechanics of
models/rolling-mechanics/src/disk.rs; every piece below cites its Rust
source. Our side solves the indirect (Pontryagin) TPBVP of the same problem;
the two must agree at an optimum up to the discretization errors.

Transcription: Gauss-Legendre collocation of degree D on N uniform
intervals of [0, 12]. The state is a polynomial of degree D on each
interval (values at the interval start and at the D collocation points),
continuous across intervals; the control u = theta'' is free at the
collocation points. The cost is integrated with the collocation
quadrature. The path weight alpha is an NLP parameter, so one solver serves
every target.

Branches from the rest guess, each solve warm-started from the previous
solution (WARM_STARTS: its multipliers as well, none, or zero multipliers):
"guarded" (a solve that moves a final rail angle by more than pi/2 is
rejected and a geometric midpoint in alpha is tried first), "guarded_2N"
(the same on 2N intervals, once), and "targets", "targets_primal",
"targets_zero_dual" (one solve per target). The check target is also
re-solved on 2N intervals from each N branch.

Usage: python disk_tracking.py --alphas A1 A2 ... [--check-alpha A]
       [--intervals N] [--degree D] [--repeats R] --out FILE.json
Writes one JSON with, per branch and target, the IPOPT status, solves,
iterations, wall and CPU seconds, J, J + C*T, the tracking error, the
friction coefficient and the final rail angles.
"""

import argparse
import json
import os
import platform
import time

import casadi as ca
import numpy as np

# --- The disk of Section 2.1: rolling-mechanics/src/disk.rs, Disk::section_2_1 ---
M0 = 4.0                      # body mass m_0
RADIUS = 1.0                  # disk radius r
G = 9.81                      # gravity g
MASSES = np.ones(4)           # point masses m_1..m_4
RAILS = np.array([0.9, 19.0 / 30.0, 11.0 / 30.0, 0.1])  # rail radii (paper notes section 4)
M_TOTAL = M0 + MASSES.sum()   # Disk::total_mass, sum over i = 0..4
# The body (i = 0) has zeta_0 = 0 and polar moment d_2 = 1; it enters only
# the contact inertia, as D2 + M0 * R^2 (paper notes section 3).
D2 = 1.0

# --- The optimal control problem: rolling-control/src/disk.rs ---
GAMMA = 0.1                   # gamma_i of Table 2.3 (DiskTracking::section_2_1)
T_A, T_B = 0.0, 12.0          # TIMES
Z_A, Z_B = 0.0, 1.0           # Z_A, Z_B (full displacement, DiskHomotopy::PathWeight)
EPSILON = 0.01                # EPSILON, width of the sigmoid (2.3)
THETA_A = -np.pi / 2          # SECTION_2_1_THETA_A (rolling-mechanics/src/disk.rs)
C_CONST = 50.0                # C of paper notes section 6 (examples/src/disk.rs: cost_with_constant(50.0))
NX, NU = 10, 4                # state [theta (4), theta' (4), phi, phi'] (2.8), control theta''
SAMPLES = 6000                # examples/src/trajectory.rs: SAMPLES, for the tracking error and mu_s


def accelerations(x, u):
    """phi'' (Disk::phi_ddot_at, (1.8)-(1.9), F_e = 0) and the sums
    (sum m_i A_i, sum m_i B_i) of Disk::acceleration_sums ((1.11)/(1.12)).
    The body term i = 0 (zeta_0 = 0) adds nothing to either sum and
    M0 * R^2 to the contact inertia (Disk::contact_inertia)."""
    theta, theta_dot = x[0:4], x[4:8]
    phi, w = x[8], x[9]
    s, c = ca.sin(phi), ca.cos(phi)
    inertia = D2 + M0 * RADIUS**2
    numerator = 0
    terms = []
    for i in range(4):
        r_i, m_i = RAILS[i], MASSES[i]
        st, ct = ca.sin(theta[i]), ca.cos(theta[i])
        # CircularRail::point (rolling-mechanics/src/rail.rs), planar rail
        # B = I: the E_1 and E_3 components of zeta = r_i [cos, 0, sin].
        z1, z3 = r_i * ct, r_i * st           # zeta
        d1, d3 = -r_i * st, r_i * ct          # zeta'
        dd1, dd3 = -z1, -z3                   # zeta''
        td, tdd = theta_dot[i], u[i]
        a, b = s * RADIUS + z1, c * RADIUS + z3
        inertia += m_i * (a * a + b * b)
        numerator += m_i * ((w * w * RADIUS + G) * (z3 * s - z1 * c)
                            + b * (-2 * w * td * d3 + td * td * dd1 + tdd * d1)
                            - a * (2 * w * td * d1 + td * td * dd3 + tdd * d3))
        terms.append((m_i, z1, z3, d1, d3, dd1, dd3, td, tdd))
    phi_ddot = numerator / inertia
    sum_a, sum_b = 0, 0
    for m_i, z1, z3, d1, d3, dd1, dd3, td, tdd in terms:
        sum_a += m_i * (-phi_ddot * z3 - w * w * z1 - 2 * w * td * d3 + td * td * dd1 + tdd * d1)
        sum_b += m_i * (phi_ddot * z1 - w * w * z3 + 2 * w * td * d1 + td * td * dd3 + tdd * d3)
    return phi_ddot, sum_a, sum_b


def model_functions():
    """CasADi functions of the model: f(x, u) (DiskTracking::dynamics, (2.9)),
    the friction ratio |f_s|/N (Disk::friction, Disk::normal_force,
    (1.11)-(1.12)) and the final conditions psi(x_b) (DiskTracking::final_conditions,
    (2.11) read as in paper notes section 2)."""
    x, u = ca.SX.sym("x", NX), ca.SX.sym("u", NU)
    phi_ddot, sum_a, sum_b = accelerations(x, u)
    f = ca.Function("f", [x, u], [ca.vertcat(x[4:8], u, x[9], phi_ddot)])
    s, c = ca.sin(x[8]), ca.cos(x[8])
    normal = sum_a * s + sum_b * c + M_TOTAL * G
    friction = -(phi_ddot * M_TOTAL * RADIUS - sum_a * c + sum_b * s)
    ratio = ca.Function("ratio", [x, u], [ca.fabs(friction) / normal, normal])
    # psi[0]: e_1 component of Lambda~(phi) times the system CM
    # (Disk::final_cm_projection, Disk::system_cm, body_to_spatial).
    cm1 = sum(MASSES[i] * RAILS[i] * ca.cos(x[i]) for i in range(4)) / M_TOTAL
    cm3 = sum(MASSES[i] * RAILS[i] * ca.sin(x[i]) for i in range(4)) / M_TOTAL
    psi = ca.vertcat(c * cm1 - s * cm3,          # CM on the vertical through the GC
                     x[4:8],                      # theta'(b) = 0
                     gc_position(x[8]) - Z_B,     # z(b) = z_b
                     -x[9] * RADIUS)              # z'(b) = 0
    final = ca.Function("psi", [x], [psi])
    return f, ratio, final


def gc_position(phi):
    """z = z_a - r (phi - phi_a), phi_a = 0 (DiskTracking::gc_position, (1.10))."""
    return -phi * RADIUS + Z_A


def desired_path(t):
    """z_d(t) (2.2)-(2.6) at full displacement (DiskTracking::desired_path),
    with S(t) = (1 + tanh(-t/eps))/2 (rolling-control/src/homotopy.rs: sigmoid).
    It depends on t only, so it is evaluated in numpy at the quadrature nodes."""
    sigmoid = lambda v: 0.5 * (1.0 + np.tanh(-v / EPSILON))
    w, y = sigmoid(t - T_A), sigmoid(T_B - t)
    frac = (t - T_A) / (T_B - T_A)
    tilde = ((Z_B - Z_A) * frac + Z_A) * np.sin(frac * 4.5 * np.pi)
    return (w * Z_A + tilde * (1 - w)) * (1 - y) + Z_B * y


def lagrange_basis(nodes, at):
    """Values at the points `at` of the Lagrange polynomials through `nodes`."""
    out = np.ones((len(at), len(nodes)))
    for j, nj in enumerate(nodes):
        for r, nr in enumerate(nodes):
            if r != j:
                out[:, j] *= (at - nr) / (nj - nr)
    return out


class Collocation:
    """Gauss-Legendre direct collocation of DiskTracking on N uniform intervals."""

    def __init__(self, intervals, degree):
        self.n, self.d = intervals, degree
        self.h = (T_B - T_A) / intervals
        tau = np.array(ca.collocation_points(degree, "legendre"))
        self.nodes = np.concatenate(([0.0], tau))
        # C[r, j]: derivative at tau_j of the r-th Lagrange polynomial through
        # (0, tau); D[r]: its value at 1; B[j]: quadrature weight of tau_j.
        self.C = np.zeros((degree + 1, degree + 1))
        self.D = lagrange_basis(self.nodes, np.array([1.0]))[0]
        self.B = np.zeros(degree + 1)
        for r in range(degree + 1):
            p = np.poly1d([1.0])
            for m in range(degree + 1):
                if m != r:
                    p *= np.poly1d([1.0, -self.nodes[m]]) / (self.nodes[r] - self.nodes[m])
            self.C[r] = np.polyder(p)(self.nodes)
            self.B[r] = np.polyint(p)(1.0)
        self.t_start = T_A + self.h * np.arange(intervals)
        f, self.ratio, final = model_functions()

        # Decision variables: mesh states X (NX x N+1), collocation states
        # Xc[j] and controls U[j] (NX x N, NU x N) for j = 1..D.
        X = ca.SX.sym("X", NX, intervals + 1)
        Xc = [ca.SX.sym(f"Xc{j}", NX, intervals) for j in range(degree)]
        U = [ca.SX.sym(f"U{j}", NU, intervals) for j in range(degree)]
        alpha = ca.SX.sym("alpha")
        fmap = f.map(intervals)
        g, cost = [], 0
        coeffs = [X[:, :-1]] + Xc
        for j in range(degree):
            # Collocation equations: h f(x_kj, u_kj) = p'(tau_j).
            slope = sum(self.C[r, j + 1] * coeffs[r] for r in range(degree + 1))
            g.append(ca.vec(self.h * fmap(Xc[j], U[j]) - slope))
            # Running cost L (2.15) (DiskTracking::running_cost), Gauss quadrature.
            t = self.t_start + self.nodes[j + 1] * self.h
            dev = gc_position(Xc[j][8, :]) - desired_path(t)[None, :]
            effort = 0.5 * GAMMA * ca.sum1(U[j] ** 2)
            cost += self.B[j + 1] * self.h * ca.sum2(0.5 * alpha * dev**2 + effort)
        # Continuity: the interval's polynomial at tau = 1 is the next mesh state.
        g.append(ca.vec(sum(self.D[r] * coeffs[r] for r in range(degree + 1)) - X[:, 1:]))
        g.append(final(X[:, -1]))  # psi (2.11)
        self.w = ca.vertcat(ca.vec(X), *[ca.vec(v) for v in Xc], *[ca.vec(v) for v in U])
        self.g = ca.vertcat(*g)
        self.sizes = (NX * (intervals + 1), NX * intervals * degree, NU * intervals * degree)
        nlp = {"x": self.w, "p": alpha, "f": cost, "g": self.g}
        # IPOPT with its defaults (MUMPS, exact Hessian, tol 1e-8) but for
        # output. The second solver has warm_start_init_point, so that it takes
        # the given multipliers as well as the primal guess; the first
        # initializes them itself (least squares), from the primal guess only.
        quiet = {"ipopt.print_level": 0, "print_time": False}
        self.solvers = {
            False: ca.nlpsol("disk", "ipopt", nlp, quiet),
            True: ca.nlpsol("disk_dual", "ipopt", nlp, {**quiet, "ipopt.warm_start_init_point": "yes"}),
        }
        # Initial conditions sigma (2.10), Table 2.1 (DiskTracking::initial_conditions):
        # theta(a) = theta_a, theta'(a) = 0, phi(a) = 0, phi'(a) = 0, as bounds.
        self.lbw = -np.inf * np.ones(self.w.shape[0])
        self.ubw = np.inf * np.ones(self.w.shape[0])
        x_a = np.concatenate((THETA_A * np.ones(4), np.zeros(6)))
        self.lbw[:NX], self.ubw[:NX] = x_a, x_a

    def unpack(self, w):
        """Mesh states (N+1 x NX), collocation states and controls (N x D x ...)."""
        nm, nc, _ = self.sizes
        X = w[:nm].reshape(self.n + 1, NX)
        Xc = w[nm:nm + nc].reshape(self.d, self.n, NX).transpose(1, 0, 2)
        U = w[nm + nc:].reshape(self.d, self.n, NU).transpose(1, 0, 2)
        return X, Xc, U

    def pack(self, X, Xc, U):
        """The inverse of unpack."""
        return np.concatenate((X.ravel(), Xc.transpose(1, 0, 2).ravel(),
                               U.transpose(1, 0, 2).ravel()))

    def sample(self, w, t):
        """States and controls at the times t from the collocation polynomials:
        the state of degree D through the interval's D + 1 values, u of
        degree D - 1 through its collocation values."""
        X, Xc, U = self.unpack(w)
        k = np.minimum(((t - T_A) / self.h).astype(int), self.n - 1)
        tau = (t - self.t_start[k]) / self.h
        xs, us = np.empty((len(t), NX)), np.empty((len(t), NU))
        for kk in np.unique(k):
            sel = k == kk
            lx = lagrange_basis(self.nodes, tau[sel])
            lu = lagrange_basis(self.nodes[1:], tau[sel])
            xs[sel] = lx @ np.vstack((X[kk], Xc[kk]))
            us[sel] = lu @ U[kk]
        return xs, us

    def rest_guess(self):
        """The disk at rest on theta_a, u = 0: the state our start homotopy
        begins from (examples/src/bin/rolling-disk.rs, `rest`)."""
        x = np.zeros(NX)
        x[:4] = THETA_A
        X = np.tile(x, (self.n + 1, 1))
        Xc = np.tile(x, (self.n, self.d, 1))
        return self.pack(X, Xc, np.zeros((self.n, self.d, NU)))

    def interpolate(self, other, w_other):
        """This grid's variables from another grid's solution (a warm start)."""
        t_mesh = T_A + self.h * np.arange(self.n + 1)
        t_col = (self.t_start[:, None] + self.nodes[None, 1:] * self.h).ravel()
        X, _ = other.sample(w_other, t_mesh)
        Xc, U = other.sample(w_other, t_col)
        return self.pack(X, Xc.reshape(self.n, self.d, NX), U.reshape(self.n, self.d, NU))

    def solve(self, alpha, w0, lam=None):
        """One IPOPT solve at alpha from the primal guess w0 and, if given,
        the multipliers lam = (lam_g, lam_x) of a previous solution."""
        args = dict(x0=w0, p=alpha, lbx=self.lbw, ubx=self.ubw, lbg=0, ubg=0)
        if lam is not None:
            args.update(lam_g0=lam[0], lam_x0=lam[1])
        solver = self.solvers[lam is not None]
        wall, cpu = time.perf_counter(), time.process_time()
        sol = solver(**args)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        st = solver.stats()
        # IPOPT regularizes the Hessian when the KKT matrix has the wrong
        # inertia; none in the last step means the reduced Hessian was
        # positive definite there: a strict local minimum, not a saddle.
        return sol, {"status": st["return_status"], "success": bool(st["success"]),
                     "iterations": st["iter_count"], "wall_s": wall, "cpu_s": cpu,
                     "final_step_regularization": st["iterations"]["regularization_size"][-1]}

    def theta_b(self, sol):
        """Final rail angles theta_i(b)."""
        return np.array(sol["x"]).ravel()[NX * self.n:NX * self.n + 4]

    def characterize(self, sol):
        """J, J + C*T, the tracking error, max f_s/N (the least friction
        coefficient), min N and theta(b), as examples/src/disk.rs
        (characterize, trajectory, tracking_error) computes them for our
        solutions: on SAMPLES + 1 uniform samples, integrals by Simpson's rule."""
        w = np.array(sol["x"]).ravel()
        t = np.linspace(T_A, T_B, SAMPLES + 1)
        xs, us = self.sample(w, t)
        dev2 = (gc_position(xs[:, 8]) - desired_path(t)) ** 2
        weights = np.ones(SAMPLES + 1)
        weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
        tracking = (t[1] - t[0]) / 3.0 * weights @ dev2
        ratio, normal = (np.array(v).ravel() for v in self.ratio.map(SAMPLES + 1)(xs.T, us.T))
        J = float(sol["f"])  # the collocation quadrature of L, what IPOPT minimizes
        return {"J": J, "J_plus_CT": J + C_CONST * (T_B - T_A), "tracking_error": tracking,
                "mu_s_min": float(ratio.max()), "normal_min": float(normal.min()),
                "theta_b": self.theta_b(sol).tolist(),
                "max_constraint_violation": float(np.abs(np.array(sol["g"])).max())}


# At most pi/2 change of any theta_i(b) from one accepted solution to the
# next: our examples' guard against a step onto the extremal on which a mass
# makes one more revolution (docs/paper-reproduction.md, "How a branch is
# checked").
THETA_GUARD = np.pi / 2
# Guarded bisection gives up below this ratio of consecutive alphas.
MIN_RATIO = 1.0 + 1e-6


# What each solve after the first is given besides the previous solution's
# primal values: its multipliers, none (IPOPT computes least-squares
# multipliers), or zeros (what CasADi passes when warm_start_init_point is
# set but no multipliers are given).
WARM_STARTS = {
    "primal+dual": lambda sol: (sol["lam_g"], sol["lam_x"]),
    "primal": lambda sol: None,
    "primal+zero dual": lambda sol: (0 * sol["lam_g"], 0 * sol["lam_x"]),
}


def branch(grid, alphas, guarded, warm="primal+dual"):
    """Solve the targets `alphas` in order from the rest guess, each
    warm-started from the previous solution as WARM_STARTS[warm] says.

    guarded=False: one solve per target, as given (the guard is only
    reported). guarded=True: a solve that fails or moves some theta_i(b) by
    more than THETA_GUARD is rejected, and the geometric mean of the last
    accepted alpha and the attempted one is tried first; the record of a
    target then sums the work of every solve since the previous target,
    rejected ones included. Returns the records and the accepted solutions
    at the targets."""
    records, sols, w0, lam, last = [], [], grid.rest_guess(), None, None
    for target in alphas:
        pending, solves = [target], []
        while pending:
            alpha = pending[-1]
            sol, st = grid.solve(alpha, w0, lam)
            theta_b = grid.theta_b(sol)
            jump = last is not None and bool(np.abs(theta_b - last[1]).max() > THETA_GUARD)
            st.update(alpha=alpha, guard_tripped=jump)
            solves.append(st)
            if guarded and (jump or not st["success"]):
                if last is None or alpha / last[0] < MIN_RATIO:
                    raise RuntimeError(f"guarded continuation stalled before alpha = {alpha}")
                pending.append(np.sqrt(last[0] * alpha))
                continue
            pending.pop()
            w0, lam, last = np.array(sol["x"]).ravel(), WARM_STARTS[warm](sol), (alpha, theta_b)
        records.append({
            "alpha": target, "status": solves[-1]["status"], "success": solves[-1]["success"],
            "guard_tripped": solves[-1]["guard_tripped"], "solves": len(solves),
            "iterations": sum(s["iterations"] for s in solves),
            "final_step_regularization": solves[-1]["final_step_regularization"],
            "wall_s": sum(s["wall_s"] for s in solves), "cpu_s": sum(s["cpu_s"] for s in solves),
            "solve_log": solves, **grid.characterize(sol)})
        sols.append(w0)
    return records, sols


def discretization_check(grid, fine, w, alpha):
    """The target alpha solved on the fine grid from the grid's solution w
    (interpolated, primal only), and the largest state difference between
    the two at the grid's mesh points."""
    sol, st = fine.solve(alpha, fine.interpolate(grid, w))
    t = T_A + grid.h * np.arange(grid.n + 1)
    x_coarse, _ = grid.sample(w, t)
    x_fine, _ = fine.sample(np.array(sol["x"]).ravel(), t)
    return {"alpha": alpha, "intervals": fine.n, **st, **fine.characterize(sol),
            "max_state_difference": float(np.abs(x_coarse - x_fine).max())}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--alphas", type=float, nargs="+", required=True,
                    help="the path weights, in continuation order (first: 0.1)")
    ap.add_argument("--intervals", type=int, default=120, help="N, uniform intervals")
    ap.add_argument("--degree", type=int, default=3, help="Gauss-Legendre points per interval")
    ap.add_argument("--check-alpha", type=float, default=272.0,
                    help="the target also solved on 2N intervals for the discretization error")
    ap.add_argument("--repeats", type=int, default=3, help="timed runs of each branch")
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    k = args.alphas.index(args.check_alpha)

    wall = time.perf_counter()
    grid = Collocation(args.intervals, args.degree)
    setup_s = time.perf_counter() - wall
    wall = time.perf_counter()
    fine = Collocation(2 * args.intervals, args.degree)
    fine_setup_s = time.perf_counter() - wall
    modes = {}
    for mode, on, guarded, warm, repeats in (
            ("guarded", grid, True, "primal+dual", args.repeats),
            ("guarded_2N", fine, True, "primal+dual", 1),
            ("targets", grid, False, "primal+dual", args.repeats),
            ("targets_primal", grid, False, "primal", args.repeats),
            ("targets_zero_dual", grid, False, "primal+zero dual", args.repeats)):
        runs = [branch(on, args.alphas, guarded, warm) for _ in range(repeats)]
        modes[mode] = {"intervals": on.n, "guarded": guarded, "warm_start": warm,
                       "runs": [records for records, _ in runs]}
        if on is grid:
            modes[mode]["check_2N"] = discretization_check(grid, fine, runs[-1][1][k], args.check_alpha)
    result = {
        "casadi": ca.__version__, "numpy": np.__version__, "python": platform.python_version(),
        "transcription": f"Gauss-Legendre direct collocation, degree {args.degree}, "
                         f"{args.intervals} uniform intervals",
        "ipopt_options": "defaults (MUMPS, exact Hessian, tol 1e-8); warm_start_init_point yes "
                         "when multipliers are given",
        "unknowns": int(grid.w.shape[0]), "constraints": int(grid.g.shape[0]),
        "unknowns_2N": int(fine.w.shape[0]),
        "setup_s": setup_s, "setup_2N_s": fine_setup_s,
        "nproc": os.cpu_count(), "loadavg_at_end": os.getloadavg(), "modes": modes}
    with open(args.out, "w") as fh:
        json.dump(result, fh, indent=1)


if __name__ == "__main__":
    main()
