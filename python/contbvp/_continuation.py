"""Continuation of a BVP's solutions in a parameter ``lam``, and branches."""

import json
import os

import numpy as np

from . import _contbvp
from ._checks import check_common, check_mesh_and_guess, check_params, check_return

DIRECTIONS = {
    1: "Forward",
    -1: "Backward",
    2: "IncreasingLambda",
    -2: "DecreasingLambda",
}


def lambda_event(value, stop=False):
    """An event where ``lam`` reaches ``value`` (AUTO's UZ).

    Parameters
    ----------
    value : float
        The value of ``lam``.
    stop : bool, optional
        End the run at the located point.

    Returns
    -------
    dict
        The event, as the Rust side's ``Event`` serializes.
    """
    return {"kind": {"Lambda": float(value)}, "stop": bool(stop)}


def monitor_event(name, value, stop=False):
    """An event where the monitor ``name`` reaches ``value``.

    Parameters
    ----------
    name : str
        A key of the ``monitors`` given to :func:`continuation`.
    value : float
        The monitor's value.
    stop : bool, optional
        End the run at the located point.
    """
    return {"kind": {"Monitor": {"name": str(name), "value": float(value)}}, "stop": bool(stop)}


def turning_point_event(stop=False):
    """Turning points (folds in ``lam``, AUTO's LP), optionally stopping the
    run at the first one. Turning points are located without this event
    too, unless ``turning_points=False``."""
    return {"kind": "TurningPoint", "stop": bool(stop)}


def bifurcation_event(stop=False):
    """Simple branch points (AUTO's BP): the sign of the bordered Newton
    determinant changes while ``tau`` keeps its own. Located points have
    kind "Bifurcation"; see :attr:`Branch.bifurcations`."""
    return {"kind": "Bifurcation", "stop": bool(stop)}


class BranchPoint:
    """One point of a branch.

    Attributes
    ----------
    kind : str
        "Regular" for a point of the algorithm's steps; for special points
        "Fold" (turning point), "Bifurcation" (branch point), "Cusp",
        "Lambda" or "Monitor" (an event).
    index : int
        The regular point this one is, or follows.
    lam : float
        The parameter.
    sol : Interpolant
        The solution at ``lam`` on its own mesh: ``sol(x)``, ``sol.x``,
        ``sol.y``, ``sol.p``.
    monitors : dict
        The monitors' values (NaN where a monitor has none).
    sigma, tau : float
        The step's length and the tangent's ``lam`` component.
    """

    def __init__(self, fields):
        self.kind = fields["kind"]
        self.index = fields["index"]
        self.lam = fields["lam"]
        self.sigma = fields["sigma"]
        self.tau = fields["tau"]
        self.monitors = fields["monitors"]
        self.sol = fields["sol"]
        self.newton_iterations = fields["newton_iterations"]
        self.determinant_sign = fields["determinant_sign"]

    @property
    def p(self):
        """The unknown parameters at the point."""
        return self.sol.p

    def __repr__(self):
        return f"<BranchPoint {self.kind} #{self.index}: lam = {self.lam:.12g}>"


class Branch:
    """A traced branch: its regular points, located special points, and why
    the run stopped.

    Save and load it with :meth:`save` and :meth:`load` (the JSON files of
    the Rust side's ``Branch::write_json`` and ``Branch::read_json``).

    Attributes
    ----------
    points : list of BranchPoint
        The regular points, in order.
    special : list of BranchPoint
        The located folds and events, in the order found.
    monitor_names : list of str
    stop : str or None
        The stop reason's kind ("Completed", "Event", "Bound", "StepFloor",
        "Budget", "Failed", ...); None for a branch loaded from a file.
    message : str or None
        The stop reason in words.
    success : bool or None
        Whether the run ended as configured (its last step, a stopping
        event or a bound) rather than because it could not go on.
    """

    def __init__(self, rust, stop=None, message=None, success=None):
        self._rust = rust
        self.stop = stop
        self.message = message
        self.success = success
        self.points = [BranchPoint(d) for d in rust.points()]
        self.special = [BranchPoint(d) for d in rust.special()]
        self.monitor_names = list(rust.monitor_names)

    @property
    def folds(self):
        """The located turning points."""
        return [p for p in self.special if p.kind == "Fold"]

    @property
    def bifurcations(self):
        """The located simple branch points."""
        return [p for p in self.special if p.kind == "Bifurcation"]

    @property
    def lam(self):
        """``lam`` at the regular points, shape (len(points),)."""
        return np.array([p.lam for p in self.points])

    def monitor(self, name):
        """The monitor ``name`` at the regular points."""
        if name not in self.monitor_names:
            raise KeyError(f"no monitor {name!r}; the monitors are {self.monitor_names}")
        return np.array([p.monitors[name] for p in self.points])

    def determinant_changes(self):
        """Pairs of consecutive regular points (indices) between which the
        sign of the bordered Newton determinant changed: a branch point lies
        between them."""
        return self._rust.determinant_changes()

    def to_json(self):
        """The branch as the JSON text of the Rust side's ``Branch::to_json``."""
        return self._rust.to_json()

    def to_csv(self):
        """A CSV summary, one row per point along the branch."""
        return self._rust.to_csv()

    def save(self, path):
        """Write the branch file to ``path`` (atomically)."""
        self._rust.write_json(os.fspath(path))

    @classmethod
    def load(cls, path):
        """Read and validate the branch file at ``path``."""
        return cls(_contbvp.RustBranch.read_json(os.fspath(path)))

    @classmethod
    def from_json(cls, text):
        """The branch in the JSON ``text``, validated."""
        return cls(_contbvp.RustBranch.from_json(text))

    def plot(self, monitor=None, ax=None, **kwargs):
        """Draw the bifurcation diagram, ``monitor`` against ``lam``, with
        the special points marked and labelled.

        Parameters
        ----------
        monitor : str, optional
            The monitor to plot; the first one by default.
        ax : matplotlib.axes.Axes, optional
            Where to draw; the current axes by default.
        **kwargs
            Passed on to ``ax.plot`` for the branch's line.

        Returns
        -------
        matplotlib.axes.Axes
        """
        try:
            import matplotlib.pyplot as plt
        except ImportError as e:
            raise ImportError("Branch.plot needs matplotlib: pip install matplotlib") from e
        if monitor is None:
            if not self.monitor_names:
                raise ValueError("the branch has no monitors to plot; pass monitors= to continuation")
            monitor = self.monitor_names[0]
        values = self.monitor(monitor)
        if ax is None:
            ax = plt.gca()
        kwargs.setdefault("marker", ".")
        ax.plot(self.lam, values, **kwargs)
        for point in self.special:
            ax.plot(point.lam, point.monitors[monitor], "o", color="black")
            ax.annotate(point.kind, (point.lam, point.monitors[monitor]),
                        textcoords="offset points", xytext=(5, 5))
        ax.set_xlabel("lam")
        ax.set_ylabel(monitor)
        return ax

    def __len__(self):
        return len(self.points)

    def __repr__(self):
        ends = f", lam from {self.points[0].lam:.6g} to {self.points[-1].lam:.6g}" if self.points else ""
        return (f"<Branch: {len(self.points)} points{ends}, {len(self.special)} special; "
                f"stop: {self.stop}>")


def continuation(
    fun,
    bc,
    x,
    y,
    lam,
    p=None,
    *,
    monitors=None,
    events=(),
    algorithm="pseudo-arclength",
    steps=50,
    step=None,
    min_step=None,
    max_step=None,
    direction=1,
    schedule=None,
    turning_points=True,
    lambda_bounds=None,
    tol=1e-6,
    order=6,
    error_control="error",
    max_nodes=50_000,
    threads=None,
    options=None,
    verbose=False,
):
    """Follow the branch of solutions of a BVP in the parameter ``lam``.

    Solves ``dy / dx = f(x, y, p, lam)``, ``bc(y(a), y(b), p, lam) = 0`` at
    the given ``lam`` from the guess, then traces its branch with
    pseudo-arclength predictor-corrector continuation (Algorithm 1) or the
    sweep method (Algorithm 2), through turning points, locating them and
    the events on the way.

    Parameters
    ----------
    fun : callable
        ``fun(x, y, lam)`` or, with parameters, ``fun(x, y, p, lam)``,
        vectorized as in :func:`solve_bvp`.
    bc : callable
        ``bc(ya, yb, lam)`` or ``bc(ya, yb, p, lam)``.
    x, y : array_like
        The initial mesh (m,) and guess (n, m) at the first ``lam``.
    lam : float
        The first value of the parameter.
    p : array_like, optional
        The guess of unknown parameters.
    monitors : dict, optional
        ``{name: f}`` with ``f(sol) -> float`` of a solution
        (:class:`Interpolant`); recorded at every point, watched by
        :func:`monitor_event`.
    events : sequence, optional
        From :func:`lambda_event`, :func:`monitor_event`,
        :func:`turning_point_event`, :func:`bifurcation_event`, or dicts in the Rust side's ``Event``
        serialization (for event kinds without a helper).
    algorithm : {"pseudo-arclength", "sweep"}
        Algorithm 1 or Algorithm 2.
    steps : int
        Points after the first (Algorithm 1; for the sweep, the length of
        the default schedule).
    step, min_step, max_step : float, optional
        Algorithm 1's first, smallest and largest steplength (defaults 0.1,
        1e-4, 0.5); for the sweep, ``step`` is every step's largest σ
        unless ``schedule`` is given.
    direction : {1, -1, 2, -2}
        The first step: 1 as computed (Algorithm 1: ``lam`` increasing), -1
        reversed, 2 ``lam`` increasing, -2 decreasing.
    schedule : sequence of float, optional
        The sweep's σ_max of each step.
    turning_points : bool
        Locate turning points (default True).
    lambda_bounds : (float, float), optional
        End the run where ``lam`` leaves this interval.
    tol : float
        The solver's relative tolerance (absolute and boundary tolerances
        ``1e-3 * tol``), default 1e-6.
    order : {6, 4}
    error_control : {"error", "residual"}
        The solver's control of its solves; the verified global error by
        default.
    max_nodes : int
        The largest mesh of a solve.
    threads : int, optional
        As for :func:`solve_bvp`.
    options : dict, optional
        Further options of the algorithm by their Rust names
        (``PredictorCorrectorOptions`` or ``SweepOptions``), e.g.
        ``{"polish": False, "max_corrections": 5}``; an unknown name is a
        ValueError.
    verbose : bool
        Progress lines on stderr.

    Returns
    -------
    Branch
        Its points, special points and stop reason. A run that cannot go
        on stops and keeps what it computed (``branch.success`` is False).

    Notes
    -----
    Jacobians are central finite differences. The continuation's augmented
    problems pass ``fun``'s batched calls through (one call per pass over a
    mesh, as a solve makes), and the rest of a step (tangents, inner
    products, event values) makes calls of its own: a step costs a few
    solves' worth of calls.
    """
    x, y = check_mesh_and_guess(x, y)
    p, with_params = check_params(p)
    check_common(order, error_control, threads)
    n, m = y.shape
    k = p.shape[0]
    lam = float(lam)
    extra = (p, lam) if with_params else (lam,)
    check_return("fun", fun(x, y, *extra), (n, m))
    check_return("bc", bc(y[:, 0], y[:, -1], *extra), (n + k,))
    if algorithm not in ("pseudo-arclength", "sweep"):
        raise ValueError(f'`algorithm` must be "pseudo-arclength" or "sweep", got {algorithm!r}.')
    if direction not in DIRECTIONS:
        raise ValueError(f"`direction` must be one of 1, -1, 2, -2, got {direction!r}.")
    if algorithm == "pseudo-arclength":
        settings = {"max_steps": int(steps), "direction": DIRECTIONS[direction]}
        for key, value in (("initial_step", step), ("min_step", min_step), ("max_step", max_step)):
            if value is not None:
                settings[key] = float(value)
    else:
        if schedule is None:
            schedule = [0.1 if step is None else float(step)] * int(steps)
        settings = {"step_schedule": [float(s) for s in schedule],
                    "direction": DIRECTIONS[direction]}
    settings.update(options or {})
    if monitors is None:
        monitors = {}
    monitor_list = list(monitors.items()) if isinstance(monitors, dict) else list(monitors)
    for name, f in monitor_list:
        if not callable(f):
            raise TypeError(f"monitor {name!r} is not callable")
    event_texts = []
    for e in events:
        if not isinstance(e, dict):
            raise TypeError(f"events must be made by lambda_event, monitor_event or turning_point_event, got {e!r}")
        event_texts.append(json.dumps(e))
    if lambda_bounds is not None:
        lo, hi = (float(v) for v in lambda_bounds)
        if not lo < hi:
            raise ValueError(f"`lambda_bounds` must be (lo, hi) with lo < hi, got {lambda_bounds!r}")
        lambda_bounds = (lo, hi)
    rust, stop, message, success = _contbvp.continuation(
        fun, bc, x, y.T.ravel(), n, p, with_params, lam,
        order, error_control, tol, 1e-3 * tol, 1e-3 * tol, int(max_nodes) - 1, threads,
        algorithm, json.dumps(settings), monitor_list, event_texts, bool(turning_points),
        lambda_bounds, not verbose,
    )
    return Branch(rust, stop, message, success)
