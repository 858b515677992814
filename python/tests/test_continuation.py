"""Continuation from Python: Bratu's fold, events, monitors, branch files
(Python and Rust), callback errors and plotting."""

import json
import os
import subprocess

import numpy as np
import pytest

import contbvp
from contbvp import Branch, continuation, lambda_event, monitor_event, turning_point_event

# Bratu's turning point: lambda_c = 8 z^2 / cosh(z)^2 with z tanh z = 1.
LAMBDA_C = 3.513830719125161


def bratu(x, y, lam):
    return np.vstack((y[1], -lam * np.exp(y[0])))


def bratu_bc(ya, yb, lam):
    return np.array([ya[0], yb[0]])


def mid(sol):
    return sol(0.5)[0]


def follow(**kwargs):
    x = np.linspace(0, 1, 11)
    args = dict(monitors={"u(1/2)": mid}, tol=1e-8)
    args.update(kwargs)
    return continuation(bratu, bratu_bc, x, np.zeros((2, x.size)), 0.0, **args)


@pytest.fixture(scope="module")
def to_the_fold():
    return follow(events=[lambda_event(2.0), turning_point_event(stop=True)], steps=60)


def test_bratu_fold_is_located_within_the_tolerance(to_the_fold):
    branch = to_the_fold
    assert branch.success, branch.message
    assert branch.stop == "Event"
    folds = branch.folds
    assert len(folds) == 1
    # The fold's lambda is a constant of its verified solution, held to
    # atol + rtol |lambda| (tol = 1e-8, atol = 1e-3 tol).
    assert abs(folds[0].lam - LAMBDA_C) < 1e-11 + 1e-8 * LAMBDA_C
    # At the fold, u(1/2) = 2 ln cosh z (z tanh z = 1).
    z = 1.19967864025773
    assert abs(folds[0].monitors["u(1/2)"] - 2 * np.log(np.cosh(z))) < 1e-7


def test_lambda_event_lies_at_its_value(to_the_fold):
    (point,) = [p for p in to_the_fold.special if p.kind == "Lambda"]
    assert point.lam == 2.0
    # The lower branch at lambda = 2: u(1/2) = 2 ln cosh(theta/4) with
    # theta = sqrt(2 lambda) cosh(theta/4).
    theta = 1.0
    for _ in range(200):
        theta = np.sqrt(4.0) * np.cosh(theta / 4)
    assert abs(point.sol(0.5)[0] - 2 * np.log(np.cosh(theta / 4))) < 1e-7
    assert point.sol(np.linspace(0, 1, 3)).shape == (2, 3)


def test_branch_arrays_and_points(to_the_fold):
    branch = to_the_fold
    assert branch.lam.shape == (len(branch),)
    assert branch.lam[0] == 0.0
    assert np.all(np.diff(branch.monitor("u(1/2)")) > 0)
    assert branch.points[0].kind == "Regular"
    with pytest.raises(KeyError):
        branch.monitor("nope")


def test_monitor_event_stops_the_sweep_past_the_fold():
    branch = follow(algorithm="sweep", schedule=[0.5] * 40,
                    events=[monitor_event("u(1/2)", 3.0, stop=True)], tol=1e-6)
    assert branch.success, branch.message
    assert len(branch.folds) == 1
    end = branch.special[-1]
    assert end.kind == "Monitor"
    assert abs(end.monitors["u(1/2)"] - 3.0) < 1e-9
    # Past the fold: on the upper branch, lambda = 8 z^2 / cosh(z)^2 with
    # u(1/2) = 2 ln cosh z.
    z = np.arccosh(np.exp(1.5))
    assert abs(end.lam - 8 * z ** 2 / np.cosh(z) ** 2) < 1e-6


def test_json_round_trip_in_python(to_the_fold, tmp_path):
    path = tmp_path / "bratu.json"
    to_the_fold.save(path)
    loaded = Branch.load(path)
    assert loaded.to_json() == to_the_fold.to_json()
    np.testing.assert_array_equal(loaded.lam, to_the_fold.lam)
    assert [p.kind for p in loaded.special] == [p.kind for p in to_the_fold.special]
    assert loaded.stop is None
    assert Branch.from_json(path.read_text()).to_json() == to_the_fold.to_json()
    with pytest.raises(ValueError):
        Branch.from_json('{"monitor_names": []}')


def fixture_binary():
    path = os.environ.get("CONTBVP_BRANCH_FIXTURE")
    if not path:
        pytest.skip("set CONTBVP_BRANCH_FIXTURE to the contbvp-branch-fixture binary "
                    "(cargo build --manifest-path python/Cargo.toml -p contbvp-branch-fixture)")
    return path


def test_a_branch_written_by_rust_loads_in_python(tmp_path):
    path = tmp_path / "from-rust.json"
    subprocess.run([fixture_binary(), "write", str(path)], check=True)
    branch = Branch.load(path)
    assert branch.monitor_names == ["u(1/2)"]
    kinds = [p.kind for p in branch.special]
    # lambda = 2 is crossed on both sides of the fold before u(1/2) = 3.
    assert kinds == ["Lambda", "Fold", "Lambda", "Monitor"]
    fold = branch.folds[0]
    assert abs(fold.lam - LAMBDA_C) < 1e-8
    # The solutions are interpolants that satisfy Bratu's equation.
    for point in branch.points[1:]:
        assert abs(point.sol(0.5)[0] - point.monitors["u(1/2)"]) < 1e-14
    assert abs(branch.special[-1].monitors["u(1/2)"] - 3.0) < 1e-9


def test_a_branch_written_by_python_loads_in_rust(to_the_fold, tmp_path):
    binary = fixture_binary()
    path = tmp_path / "from-python.json"
    to_the_fold.save(path)
    out = subprocess.run([binary, "read", str(path)], check=True, capture_output=True, text=True)
    summary = json.loads(out.stdout)
    assert summary["monitor_names"] == ["u(1/2)"]
    assert summary["lambda"] == list(to_the_fold.lam)
    assert summary["folds"] == 1
    assert [s["kind"] for s in summary["special"]] == [p.kind for p in to_the_fold.special]
    assert [s["lambda"] for s in summary["special"]] == [p.lam for p in to_the_fold.special]


def test_a_monitor_exception_propagates():
    def broken(sol):
        raise KeyError("monitor broke")

    with pytest.raises(KeyError, match="monitor broke"):
        follow(monitors={"m": broken}, steps=3, tol=1e-5)


def test_a_callback_exception_propagates():
    def fun(x, y, lam):
        if lam > 1.0:
            raise FloatingPointError("fun broke at lam > 1")
        return bratu(x, y, lam)

    x = np.linspace(0, 1, 11)
    with pytest.raises(FloatingPointError, match="fun broke") as info:
        continuation(fun, bratu_bc, x, np.zeros((2, x.size)), 0.0, steps=30, tol=1e-5)
    assert any(entry.name == "fun" for entry in info.traceback)


def test_bad_arguments_raise():
    x = np.linspace(0, 1, 5)
    y = np.zeros((2, 5))
    with pytest.raises(ValueError, match="algorithm"):
        continuation(bratu, bratu_bc, x, y, 0.0, algorithm="newton")
    with pytest.raises(ValueError, match="unknown pseudo-arclength option"):
        continuation(bratu, bratu_bc, x, y, 0.0, options={"nope": 1})
    with pytest.raises(ValueError, match="not registered"):
        continuation(bratu, bratu_bc, x, y, 0.0, events=[monitor_event("m", 1.0)])
    with pytest.raises(ValueError, match=r"shape \(2, 5\)"):
        continuation(lambda x, y, lam: y[:1], bratu_bc, x, y, 0.0)


def test_plot_draws_the_branch(to_the_fold):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    to_the_fold.plot("u(1/2)", ax=ax)
    line = ax.get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), to_the_fold.lam)
    assert ax.get_ylabel() == "u(1/2)"
    plt.close(fig)


def test_module_exports():
    assert callable(contbvp.solve_bvp)
    assert callable(contbvp.continuation)


def test_elastica_branch_points_from_python():
    """y'' + lam sin y = 0, y(0) = y(pi) = 0: on the trivial branch the
    branch points lie at lam = k^2 (here 1 and 4), and no turning point."""

    def fun(x, y, lam):
        return np.vstack((y[1], -lam * np.sin(y[0])))

    def bc(ya, yb, lam):
        return np.array([ya[0], yb[0]])

    x = np.linspace(0, np.pi, 9)
    branch = continuation(
        fun,
        bc,
        x,
        np.zeros((2, x.size)),
        0.5,
        events=[contbvp.bifurcation_event()],
        lambda_bounds=(0.0, 5.0),
        steps=40,
        tol=1e-8,
    )
    assert branch.success, branch.message
    located = [p.lam for p in branch.bifurcations]
    assert len(located) == 2, located
    for k, lam in zip((1, 2), located):
        assert abs(lam - k * k) < 1e-8 * k * k, located
    assert branch.folds == []
