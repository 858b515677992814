"""The three BVP continuation problems of the AUTO-07p side of the
benchmark, written for bifpy (AUTO-07p driven from Python), with their
exact reference values.

Each problem is a general BVP in AUTO's form (IPS = 4): a first-order
system u'(t) = f(u, PAR) on t in [0, 1], NBC boundary conditions
g(u(0), u(1), PAR) = 0, continued in PAR(1) (bifpy: parameters[0]).
The callbacks follow bifpy's conventions (bifpy.auto._worker):

    func(state, parameters) -> list of NDIM values
    stpnt(state, parameters, t)  (fills state[:] and parameters[:] in place)
    bcnd(state_at_0, state_at_1, parameters) -> list of NBC values

They use only arithmetic and math.exp/math.cosh, so the same functions
run both through bifpy's interpreted path (Python callbacks called by
the Fortran through ctypes) and through transpile=True (traced with
sympy into a Fortran equation file, compiled and linked with AUTO into
a standalone executable, as AUTO's own demos are).

Every AUTO constant a problem sets is in its `settings` dict and is
explained in its `settings_doc`; anything not set is AUTO-07p's own
default (bifpy merges in the defaults of AUTO's manual,
bifpy.auto._capi._SETTINGS_DEFAULTS).

Exact reference values are computed here with mpmath (30 digits) and
checked against the numbers quoted in the task:

    Bratu fold      lambda_c = theta^2 / (2 cosh^2(theta/4)),
                    (theta/4) tanh(theta/4) = 1   -> 3.513830719125161...
    catenary fold   L* = z*/cosh z*, z* tanh z* = 1 -> 0.66274341934918...
"""

from __future__ import annotations

import dataclasses
import math
from typing import Callable

import mpmath

from bifpy import auto

mpmath.mp.dps = 30

# --------------------------------------------------------------------------
# Exact references
# --------------------------------------------------------------------------

# z tanh z = 1 is the fold condition of both problems: for Bratu with
# z = theta/4, for the catenary directly.
_Z_STAR = mpmath.findroot(lambda z: z * mpmath.tanh(z) - 1, 1.2)
BRATU_THETA_C = 4 * _Z_STAR
BRATU_LAMBDA_C = float(BRATU_THETA_C**2 / (2 * mpmath.cosh(BRATU_THETA_C / 4) ** 2))
CATENARY_Z_STAR = float(_Z_STAR)
CATENARY_L_STAR = float(_Z_STAR / mpmath.cosh(_Z_STAR))
CATENARY_C_STAR = CATENARY_L_STAR / CATENARY_Z_STAR  # = 1/cosh z*, the sag at the fold

assert abs(BRATU_LAMBDA_C - 3.513830719125161) < 1e-15, BRATU_LAMBDA_C
assert abs(CATENARY_L_STAR - 0.66274341934918) < 1e-14, CATENARY_L_STAR


def bratu_theta(lam: float, upper: bool = False) -> float:
    """theta with lam = theta^2 / (2 cosh^2(theta/4)) on the lower
    (theta < theta_c) or upper branch of Bratu's problem."""
    g = lambda th: th**2 / (2 * mpmath.cosh(th / 4) ** 2) - lam
    if lam == 0:
        return 0.0
    if upper:
        return float(mpmath.findroot(g, (BRATU_THETA_C, 60), solver="anderson"))
    return float(mpmath.findroot(g, (0, BRATU_THETA_C), solver="anderson"))


def bratu_exact(x: float, theta: float) -> float:
    """u(x) = -2 ln( cosh((x - 1/2) theta/2) / cosh(theta/4) )."""
    return -2.0 * math.log(math.cosh((x - 0.5) * theta / 2) / math.cosh(theta / 4))


def catenary_z(L: float, deep: bool = False) -> float:
    """z = L/c on the shallow (z < z*) or deep branch of z/cosh z = L."""
    g = lambda z: z / mpmath.cosh(z) - L
    bracket = (_Z_STAR, 20) if deep else (0, _Z_STAR)
    return float(mpmath.findroot(g, bracket, solver="anderson"))


def catenary_exact(s: float, L: float, z: float) -> float:
    """u(s) = c cosh(L s / c) with c = L / z, s in [-1, 1]."""
    c = L / z
    return c * math.cosh(z * s)


# --------------------------------------------------------------------------
# Problem container
# --------------------------------------------------------------------------

@dataclasses.dataclass
class Problem:
    name: str
    description: str
    func: Callable
    stpnt: Callable
    bcnd: Callable
    settings: dict
    settings_doc: dict
    icu: tuple = (1,)
    reference: dict = dataclasses.field(default_factory=dict)
    # nodal_error(normalized_time, state_rows, lam) -> max |u - u_exact|
    # over the stored points of one labelled solution, or None.
    nodal_error: Callable | None = None
    fold_expected: bool = True


# Constants shared by all problems and why they have these values. The
# values are AUTO-07p's documented defaults unless the comment says
# otherwise.
COMMON_DOC = {
    "IPS": "4: general boundary value problem (AUTO's demos exp, bvp, tim)",
    "NCOL": "4 Gauss collocation points per mesh interval (AUTO default)",
    "IAD": "3: adapt the mesh every 3 continuation steps (AUTO default)",
    "ILP": "1: detect and locate folds (LP labels) (AUTO default)",
    "ISP": "1: detect branch points for BVPs, no Floquet multipliers (demo exp)",
    "ITMX": "8: max iterations to locate a special point (demos exp, tim; default 9)",
    "ITNW": "5: max Newton-Chord iterations per step (AUTO default)",
    "NWTN": "3: after 3 iterations the Jacobian is frozen (Newton-Chord) (AUTO default)",
    "JAC": "0: AUTO differentiates FUNC and BCND by finite differences (AUTO default)",
    "NPR": "0: no periodic solution saves, only labelled points go to fort.8 (AUTO default)",
    "IID": "2: normal diagnostics in fort.9 (AUTO default)",
    "MXBF": "10 (AUTO default; no branch switching happens here)",
    "IPLT": "principal solution measure; see per problem",
}


def _bvp_settings(**overrides) -> dict:
    base = dict(
        ips=auto.IPS_GENERAL_BVP,
        ncol=4, iad=3, ilp=1, isp=1, itmx=8, itnw=5, nwtn=3, jac=0,
        npr=0, iid=2, mxbf=10,
        rl0=-1e300, rl1=1e300, a0=-1e300, a1=1e300,
    )
    base.update(overrides)
    return base


# --------------------------------------------------------------------------
# 1. Bratu: u'' + lambda e^u = 0, u(0) = u(1) = 0   (AUTO demo exp)
# --------------------------------------------------------------------------

def bratu_func(state, parameters):
    # y1 = u, y2 = u'
    return [state[1], -parameters[0] * math.exp(state[0])]


def bratu_stpnt(state, parameters, t):
    parameters[0] = 0.0
    state[0] = 0.0
    state[1] = 0.0


def bratu_bcnd(u0, u1, parameters):
    return [u0[0], u1[0]]


def _bratu_nodal_error(times, rows, lam, upper=False):
    theta = bratu_theta(lam, upper=upper)
    return max(abs(row[0] - bratu_exact(t, theta)) for t, row in zip(times, rows))


def bratu_problem(ntst: int = 10) -> Problem:
    settings = _bvp_settings(
        ndim=2, npar=1, nbc=2, nint=0,
        ntst=ntst,
        nmx=300,
        iplt=1, a1=5.0,
        ds=0.01, dsmin=0.001, dsmax=0.2, iads=1,
        epsl=1e-7, epsu=1e-7, epss=1e-4,
    )
    doc = dict(COMMON_DOC)
    doc.update({
        "NDIM": "2 (y1 = u, y2 = u')",
        "NBC": "2: u(0) = 0, u(1) = 0",
        "NTST": f"{ntst} mesh intervals (demo exp uses 10)",
        "NMX": "300: a safety cap only; the run ends at A1 (about 75 steps)",
        "IPLT": "1: the solution measure is max u(1) = max u",
        "A1": "5.0: stop at the first point with max u > 5 (the 'max u >= 5' end)",
        "RL0/RL1, A0": "unbounded (+-1e300); demo exp uses RL0=0, RL1=4, A1=50",
        "DS": "0.01 first step, positive: lambda increases from 0 (demo exp)",
        "DSMIN": "0.001 (demo exp)",
        "DSMAX": "0.2 (demo exp)",
        "IADS": "1: adapt the step size every step (AUTO default)",
        "EPSL": "1e-7 relative Newton convergence in PAR (demo exp, AUTO default)",
        "EPSU": "1e-7 relative Newton convergence in u (demo exp, AUTO default)",
        "EPSS": "1e-4 relative accuracy of special-point location (demo exp; default 1e-5)",
        "start": "lambda = 0, u = 0 (exact), from STPNT",
    })
    return Problem(
        name="bratu" if ntst == 10 else f"bratu_ntst{ntst}",
        description="Bratu u'' + lambda e^u = 0, u(0)=u(1)=0, from lambda=0 around the fold until max u > 5",
        func=bratu_func, stpnt=bratu_stpnt, bcnd=bratu_bcnd,
        settings=settings, settings_doc=doc,
        reference={
            "fold_lambda_exact": BRATU_LAMBDA_C,
            "fold_max_u_exact": 2 * math.log(math.cosh(float(BRATU_THETA_C) / 4)),
            "fold_formula": "(theta/4) tanh(theta/4) = 1, lambda = theta^2/(2 cosh^2(theta/4))",
            "solution_formula": "u = -2 ln(cosh((x-1/2) theta/2)/cosh(theta/4))",
        },
        nodal_error=_bratu_nodal_error,
    )


# --------------------------------------------------------------------------
# 2. Catenary: u'' = (L^2 + u'^2)/u on s in [-1, 1], u(+-1) = 1
#    Shifted to t in [0, 1]: s = 2t - 1, d/dt = 2 d/ds.
#    y1 = u, y2 = du/ds:  y1' = 2 y2,  y2' = 2 (L^2 + y2^2) / y1.
# --------------------------------------------------------------------------

CATENARY_L0 = 0.3
CATENARY_Z0 = catenary_z(CATENARY_L0)           # shallow branch
CATENARY_C0 = CATENARY_L0 / CATENARY_Z0         # c cosh(L/c) = 1


def catenary_func(state, parameters):
    L = parameters[0]
    return [2.0 * state[1], 2.0 * (L * L + state[1] * state[1]) / state[0]]


def catenary_stpnt(state, parameters, t):
    # exact shallow solution at L = 0.3: u = c cosh(L s/c), du/ds = L sinh(L s/c)
    s = 2.0 * t - 1.0
    parameters[0] = CATENARY_L0
    state[0] = CATENARY_C0 * math.cosh(CATENARY_Z0 * s)
    state[1] = CATENARY_L0 * math.sinh(CATENARY_Z0 * s)


def catenary_bcnd(u0, u1, parameters):
    return [u0[0] - 1.0, u1[0] - 1.0]


def _catenary_nodal_error(times, rows, L, deep=False):
    z = catenary_z(L, deep=deep)
    return max(abs(row[0] - catenary_exact(2 * t - 1, L, z)) for t, row in zip(times, rows))


CATENARY_MIN_U_STOP = 0.3


def catenary_problem(ntst: int = 20) -> Problem:
    settings = _bvp_settings(
        ndim=2, npar=1, nbc=2, nint=0,
        ntst=ntst,
        nmx=300,
        iplt=-1, a0=CATENARY_MIN_U_STOP,
        ds=0.01, dsmin=0.001, dsmax=0.2, iads=1,
        epsl=1e-7, epsu=1e-7, epss=1e-4,
    )
    doc = dict(COMMON_DOC)
    doc.update({
        "NDIM": "2 (y1 = u, y2 = du/ds), t = (s+1)/2 in [0, 1]",
        "NBC": "2: u(-1) = 1, u(1) = 1",
        "NTST": f"{ntst} mesh intervals (AUTO default 20)",
        "NMX": "300: a safety cap only; the run ends at A0",
        "IPLT": "-1: the solution measure is min u(1) = min u (the sag)",
        "A0": f"{CATENARY_MIN_U_STOP}: stop at the first point with min u < {CATENARY_MIN_U_STOP} "
              "on the deep branch (there L ~ 0.56, past the fold at min u = 1/cosh z* = 0.5524)",
        "RL0/RL1, A1": "unbounded (+-1e300)",
        "DS": "0.01 first step, positive: L increases from 0.3",
        "DSMIN": "0.001", "DSMAX": "0.2", "IADS": "1",
        "EPSL": "1e-7", "EPSU": "1e-7", "EPSS": "1e-4 (same as Bratu)",
        "start": f"L = 0.3, exact shallow catenary c cosh(L s/c), c = {CATENARY_C0:.15f}, from STPNT",
    })
    return Problem(
        name="catenary" if ntst == 20 else f"catenary_ntst{ntst}",
        description="catenary u'' = (L^2 + u'^2)/u, u(+-1) = 1, from L = 0.3 (shallow) through the fold "
                    "until min u < 0.3 on the deep branch",
        func=catenary_func, stpnt=catenary_stpnt, bcnd=catenary_bcnd,
        settings=settings, settings_doc=doc,
        reference={
            "fold_lambda_exact": CATENARY_L_STAR,
            "fold_min_u_exact": CATENARY_C_STAR,
            "fold_formula": "L* = z*/cosh z*, z* tanh z* = 1",
            "solution_formula": "u = c cosh(L s/c), c cosh(L/c) = 1",
            "start_c": CATENARY_C0,
        },
        nodal_error=_catenary_nodal_error,
    )


# --------------------------------------------------------------------------
# 3. tim-kind scaling problem (AUTO demo tim): NDIM/2 uncoupled Bratu pairs
#    u_i'' + lambda (1 + eps_i) e^{u_i} = 0, u_i(0) = u_i(1) = 0,
#    eps_i = 0.1 (i-1)/(m-1), i = 1..m, m = NDIM/2.
# --------------------------------------------------------------------------

def tim_eps(ndim: int) -> list[float]:
    m = ndim // 2
    return [0.1 * i / (m - 1) for i in range(m)]


def make_tim_callbacks(ndim: int):
    eps = tim_eps(ndim)
    m = ndim // 2

    def func(state, parameters):
        lam = parameters[0]
        out = []
        for i in range(m):
            out.append(state[2 * i + 1])
            out.append(-lam * (1.0 + eps[i]) * math.exp(state[2 * i]))
        return out

    def stpnt(state, parameters, t):
        parameters[0] = 0.0
        for i in range(ndim):
            state[i] = 0.0

    def bcnd(u0, u1, parameters):
        out = []
        for i in range(m):
            out.append(u0[2 * i])
            out.append(u1[2 * i])
        return out

    return func, stpnt, bcnd, eps


TIM_STEPS = 10


def tim_problem(ndim: int, ntst: int) -> Problem:
    func, stpnt, bcnd, eps = make_tim_callbacks(ndim)
    settings = _bvp_settings(
        ndim=ndim, npar=1, nbc=ndim, nint=0,
        ntst=ntst,
        nmx=TIM_STEPS + 1,
        iplt=0,
        ds=0.01, dsmin=0.01, dsmax=0.05, iads=0,
        epsl=1e-4, epsu=1e-4, epss=1e-4,
    )
    doc = dict(COMMON_DOC)
    doc.update({
        "NDIM": f"{ndim} = {ndim // 2} uncoupled Bratu pairs (demo tim: 10)",
        "NBC": f"{ndim}: u_i(0) = u_i(1) = 0",
        "NTST": f"{ntst} (demo tim: 100)",
        "NMX": f"{TIM_STEPS + 1}: the start point plus {TIM_STEPS} continuation steps "
               "(AUTO counts the start as point 1; demo tim: NMX = 10)",
        "IPLT": "0: L2 norm (AUTO default)",
        "ILP": "1 as everywhere here (demo tim: 0); no fold is reached in 10 steps",
        "DS": "0.01 (demo tim)", "DSMIN": "0.01 (demo tim)", "DSMAX": "0.05 (demo tim)",
        "IADS": "0: fixed step size DS (demo tim)",
        "EPSL": "1e-4 (demo tim)", "EPSU": "1e-4 (demo tim)", "EPSS": "1e-4 (demo tim)",
        "FUNC": "e^u by math.exp (demo tim uses a 25-term Taylor series FEXP to make "
                "FUNC expensive on purpose; not copied)",
        "eps_i": f"0.1 (i-1)/(m-1), i = 1..m: lambda_i from lambda to 1.1 lambda",
        "start": "lambda = 0, u = 0 (exact)",
    })

    def nodal_error(times, rows, lam):
        worst = 0.0
        for i, e in enumerate(eps):
            theta = bratu_theta(lam * (1 + e))
            for t, row in zip(times, rows):
                worst = max(worst, abs(row[2 * i] - bratu_exact(t, theta)))
        return worst

    return Problem(
        name=f"tim_ndim{ndim}_ntst{ntst}",
        description=f"{ndim // 2} uncoupled Bratu pairs u_i'' + lambda(1+eps_i) e^u_i = 0, "
                    f"NDIM={ndim}, NTST={ntst}, {TIM_STEPS} steps from lambda = 0",
        func=func, stpnt=stpnt, bcnd=bcnd,
        settings=settings, settings_doc=doc,
        reference={
            "eps": eps,
            "fold_lambda_exact_first_pair_to_fold": BRATU_LAMBDA_C / (1 + max(eps)),
            "solution_formula": "u_i exact Bratu lower branch at lambda (1 + eps_i)",
        },
        nodal_error=nodal_error,
        fold_expected=False,
    )


TIM_NDIMS = (10, 20, 40)
TIM_NTSTS = (100, 200, 400)


def all_problems() -> list[Problem]:
    probs = [bratu_problem(), catenary_problem()]
    for ndim in TIM_NDIMS:
        for ntst in TIM_NTSTS:
            probs.append(tim_problem(ndim, ntst))
    return probs


def problem_by_name(name: str) -> Problem:
    for p in all_problems():
        if p.name == name:
            return p
    if name.startswith("bratu_ntst"):
        return bratu_problem(int(name[len("bratu_ntst"):]))
    if name.startswith("catenary_ntst"):
        return catenary_problem(int(name[len("catenary_ntst"):]))
    raise KeyError(name)
