#!/usr/bin/env python3
"""AUTO-07p side of the continuation benchmark, driven through bifpy.

For each problem of problems.py and each variant below, run the whole
continuation 3 times, time each run with time.perf_counter() around the
call, and write results/<problem>.json.

Variants (all the same AUTO-07p code, commit in `versions`):

  interp     bifpy.auto.run(..., transpile=False): bifpy's default path.
             AUTO (libbifpy.so, as pip built it) runs in a forked child
             and calls the Python func/bcnd through ctypes at every
             collocation point. Timed: the whole auto.run() call.
  native     bifpy.auto.run(..., transpile=True): bifpy traces func/
             stpnt/bcnd with sympy, writes a Fortran equation file,
             compiles it with gfortran, links it with AUTO's own main
             program (libbifpy.a, main.o as pip built them), runs the
             executable and parses fort.7/fort.8. Timed: the whole
             auto.run() call (tracing + compile + link + AUTO + parsing).
  native_exe The executable built by `native`, re-run by itself in a
             fresh directory with the same fort.2 (AUTO alone, no Python,
             no compiler). Timed: subprocess.run of the executable.
  native_O2  The same generated equation file and the same vendored
             AUTO source, both compiled with gfortran -O2 (build_o2.sh;
             pip's build of bifpy 0.3.0 passes no -O flag, i.e. -O0).
             Timed: subprocess.run of the executable. Skipped if
             build/ has not been made.

Each JSON holds, per variant: the 3 wall times and their minimum, the
CPU seconds (user+sys of this process and its children), AUTO's own
"Total Time" (its CPU timer, native variants), steps, the located fold
(LP label) and its error against the exact value, nodal errors of the
stored solutions against the exact solutions, Newton iteration counts
from fort.9, and the versions.

Usage (from the repository root):
    /work/venv-auto/bin/python benches/auto/run_auto.py            # all
    /work/venv-auto/bin/python benches/auto/run_auto.py bratu catenary
    /work/venv-auto/bin/python benches/auto/run_auto.py --variants native,native_exe,native_O2 tim_ndim40_ntst400
    /work/venv-auto/bin/python benches/auto/run_auto.py --table     # print the table of results/*.json
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import importlib.metadata
import json
import os
import pathlib
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import problems as P  # noqa: E402
from bifpy import auto  # noqa: E402
from bifpy.auto import _parsing  # noqa: E402  (to read fort.7/8 of the -O2 executable)

RESULTS = HERE / "results"
O2_AUTO = HERE / "build" / "bifpy-0.3.0" / "auto"
REPEATS = 3
ALL_VARIANTS = ("interp", "native", "native_exe", "native_O2")


# --------------------------------------------------------------------------
# environment
# --------------------------------------------------------------------------

def _cmd_version(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True).stdout.splitlines()[0].strip()
    except Exception as e:  # pragma: no cover
        return f"unavailable ({e})"


def versions() -> dict:
    upstream = None
    for cand in (O2_AUTO / "UPSTREAM_COMMIT",):
        if cand.exists():
            upstream = cand.read_text().strip()
    cpu = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "bifpy": importlib.metadata.version("bifpy"),
        "auto07p": "AUTO-07p as vendored by bifpy 0.3.0 (auto/UPSTREAM_COMMIT "
                   + (upstream or "44cc1c42a888179bdbd608a40613caee9cbc4675")
                   + ", newer than tag v0.9.3)",
        "auto07p_upstream_commit": upstream or "44cc1c42a888179bdbd608a40613caee9cbc4675",
        "libbifpy_build_flags": "pip build: gfortran -c -fPIC (no -O flag = -O0); "
                                "native_O2: gfortran -O2 (build_o2.sh)",
        "gfortran": _cmd_version(["gfortran", "--version"]),
        "python": platform.python_version(),
        "numpy": importlib.metadata.version("numpy"),
        "sympy": importlib.metadata.version("sympy"),
        "mpmath": importlib.metadata.version("mpmath"),
        "cpu": cpu,
        "nproc": os.cpu_count(),
    }


def _cpu_now():
    me = resource.getrusage(resource.RUSAGE_SELF)
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime, ch.ru_utime + ch.ru_stime


# --------------------------------------------------------------------------
# reading AUTO's output
# --------------------------------------------------------------------------

_TOTAL_TIME = re.compile(r"Total Time\s+([0-9.Ee+-]+)")


def auto_total_time(stdout_text: str):
    m = _TOTAL_TIME.search(stdout_text)
    return float(m.group(1)) if m else None


def fort9_counts(path: pathlib.Path) -> dict:
    """Newton iterations (iterate rows with IT >= 1 in the 'BR PT IT'
    blocks, including those of fold location), the sum of AUTO's
    per-step 'Iterations :' lines, and 'Retrying step' notes."""
    if not path.exists():
        return {}
    rows = 0
    per_step = 0
    retries = 0
    in_block = False
    for line in path.read_text().splitlines():
        s = line.split()
        if len(s) >= 3 and s[0] == "BR" and s[2] == "IT":
            in_block = True
            continue
        if in_block:
            if len(s) >= 5 and s[0].isdigit() and s[1].isdigit() and s[2].isdigit():
                if int(s[2]) >= 1:
                    rows += 1
                continue
            in_block = False
        if "Iterations   :" in line:
            per_step += int(line.split(":")[-1])
        if "Retrying step" in line:
            retries += 1
    return {"newton_iterations_fort9_rows": rows, "newton_iterations_per_step_sum": per_step,
            "steps_retried": retries}


def read_output_dir(d: pathlib.Path):
    r = _parsing.parse_fort7(d / "fort.7")
    sols, meta = _parsing.parse_fort8_boundary_value_solutions(d / "fort.8")
    return _parsing.attach_boundary_value_solutions(r, sols, meta)


def summarize(problem: P.Problem, result) -> dict:
    """Steps, fold, end point and their errors against the exact values."""
    if len(result.branches) != 1:
        raise RuntimeError(f"expected 1 branch, got {len(result.branches)}")
    pts = result.branches[0].points
    first, last = pts[0], pts[-1]
    out = {
        "points_in_fort7": len(pts),
        "steps": last.point_number - first.point_number,
        "start_par": first.parameters[0],
        "end_par": last.parameters[0],
        "end_type": last.point_type.name,
        "end_solution_measure": last.solution_measure,
        "labels": [(p.label, p.point_type.name, p.point_number, p.parameters[0])
                   for p in pts if p.label],
    }
    folds = [p for p in pts if p.point_type == auto.PointType.FOLD]
    out["folds_found"] = len(folds)
    ref = problem.reference
    if folds:
        lp = folds[0]
        lam = lp.parameters[0]
        out["fold_par"] = lam
        out["fold_point_number"] = lp.point_number
        out["fold_solution_measure"] = lp.solution_measure
        if "fold_lambda_exact" in ref:
            out["fold_par_exact"] = ref["fold_lambda_exact"]
            out["fold_error"] = abs(lam - ref["fold_lambda_exact"])
            out["fold_relative_error"] = out["fold_error"] / abs(ref["fold_lambda_exact"])
            # fort.7/fort.8 print PAR with 11 significant digits
            out["fold_print_resolution"] = 0.5e-10 * 10 ** int(f"{abs(lam):e}".split("e")[1])
        bvs = lp.boundary_value_solution
        if bvs is not None and problem.name.startswith("bratu"):
            th = float(P.BRATU_THETA_C)
            out["fold_solution_nodal_error_vs_exact_fold"] = max(
                abs(row[0] - P.bratu_exact(t, th)) for t, row in zip(bvs.normalized_time, bvs.state))
        if bvs is not None and problem.name.startswith("catenary"):
            out["fold_solution_nodal_error_vs_exact_fold"] = max(
                abs(row[0] - P.catenary_exact(2 * t - 1, P.CATENARY_L_STAR, P.CATENARY_Z_STAR))
                for t, row in zip(bvs.normalized_time, bvs.state))
    bvs = last.boundary_value_solution
    if bvs is not None and problem.nodal_error is not None:
        lam = last.parameters[0]
        out["end_mesh_points"] = len(bvs.normalized_time)
        if problem.name.startswith("bratu"):
            past = bool(folds)
            out["end_nodal_error"] = problem.nodal_error(bvs.normalized_time, bvs.state, lam, upper=past)
            out["end_max_u"] = max(row[0] for row in bvs.state)
        elif problem.name.startswith("catenary"):
            past = bool(folds)
            out["end_nodal_error"] = problem.nodal_error(bvs.normalized_time, bvs.state, lam, deep=past)
            out["end_min_u"] = min(row[0] for row in bvs.state)
        else:
            out["end_nodal_error"] = problem.nodal_error(bvs.normalized_time, bvs.state, lam)
        out["end_nodal_error_note"] = ("max over the NTST*NCOL+1 stored points of |u - u_exact(PAR at end)|; "
                                       "PAR itself is read with 11 significant digits")
    return out


# --------------------------------------------------------------------------
# variants
# --------------------------------------------------------------------------

def run_bifpy(problem: P.Problem, transpile: bool):
    cpu0 = _cpu_now()
    t0 = time.perf_counter()
    result = auto.run(problem.func, problem.stpnt, problem.settings, icu=list(problem.icu),
                      bcnd=problem.bcnd, transpile=transpile, keep_output=True)
    t1 = time.perf_counter()
    cpu1 = _cpu_now()
    return result, t1 - t0, (cpu1[0] - cpu0[0]) + (cpu1[1] - cpu0[1])


def run_exe(exe: pathlib.Path, fort2: pathlib.Path):
    work = pathlib.Path(tempfile.mkdtemp(prefix="auto-exe-"))
    shutil.copy2(fort2, work / "fort.2")
    cpu0 = _cpu_now()
    t0 = time.perf_counter()
    proc = subprocess.run([str(exe)], cwd=work, capture_output=True, text=True)
    t1 = time.perf_counter()
    cpu1 = _cpu_now()
    if proc.returncode != 0:
        raise RuntimeError(f"{exe} exited {proc.returncode}: {proc.stdout}{proc.stderr}")
    return work, proc.stdout, t1 - t0, cpu1[1] - cpu0[1]


def build_o2_exe(model_f90: pathlib.Path, dest: pathlib.Path) -> pathlib.Path:
    lib = O2_AUTO / "lib" / "libbifpy.a"
    main_o = O2_AUTO / "native" / "main.o"
    inc = O2_AUTO / "include"
    obj = dest / "model_O2.o"
    exe = dest / "model_O2_exe"
    subprocess.run(["gfortran", "-O2", "-c", "-I", str(inc), "-o", str(obj), str(model_f90)], check=True)
    subprocess.run(["gfortran", "-O2", "-o", str(exe), str(main_o), str(obj), str(lib)], check=True)
    return exe


_COLLECTED = re.compile(r"Collected\s*:\s*(\d+)")


def callgrind_instructions(exe: pathlib.Path, fort2: pathlib.Path):
    """Instructions executed by the executable (valgrind --tool=callgrind),
    a count that does not depend on what else the machine is doing."""
    work = pathlib.Path(tempfile.mkdtemp(prefix="auto-cg-"))
    shutil.copy2(fort2, work / "fort.2")
    proc = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", str(exe)],
                          cwd=work, capture_output=True, text=True)
    shutil.rmtree(work, ignore_errors=True)
    m = _COLLECTED.search(proc.stderr)
    return int(m.group(1)) if m else None


def variant_record(times, cpus, summary, extra=None):
    rec = {
        "wall_seconds": times,
        "wall_seconds_best": min(times),
        "cpu_seconds": cpus,
        "cpu_seconds_best": min(cpus),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "loadavg_at_end": os.getloadavg(),
    }
    rec.update(summary)
    if extra:
        rec.update(extra)
    return rec


def bench_problem(problem: P.Problem, variants, repeats: int, interp_cap: float,
                  callgrind: bool = False) -> dict:
    rec = {
        "problem": problem.name,
        "description": problem.description,
        "settings": {k: v for k, v in problem.settings.items()},
        "settings_doc": problem.settings_doc,
        "icu": list(problem.icu),
        "reference": problem.reference,
        "repeats": repeats,
        "timing": "time.perf_counter() around each call; best of the runs is wall_seconds_best; "
                  "cpu = user+sys of this process and its waited-for children",
        "versions": versions(),
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "loadavg_before": os.getloadavg(),
        "variants": {},
    }
    kept_native_dir = None

    if "interp" in variants:
        times, cpus, summ, f9 = [], [], None, {}
        for k in range(repeats):
            result, wall, cpu = run_bifpy(problem, transpile=False)
            times.append(wall)
            cpus.append(cpu)
            d = pathlib.Path(result.output_directory)
            if summ is None:
                summ = summarize(problem, result)
                f9 = fort9_counts(d / "fort.9")
            shutil.rmtree(d, ignore_errors=True)
            print(f"  interp     run {k + 1}: {wall:8.3f} s", flush=True)
            if wall > interp_cap and k + 1 < repeats:
                print(f"  interp     > {interp_cap} s: stopping after {k + 1} run(s)", flush=True)
                break
        rec["variants"]["interp"] = variant_record(times, cpus, summ, f9)

    if any(v in variants for v in ("native", "native_exe", "native_O2")):
        times, cpus, totals, summ, f9 = [], [], [], None, {}
        for k in range(repeats):
            result, wall, cpu = run_bifpy(problem, transpile=True)
            d = pathlib.Path(result.output_directory)
            times.append(wall)
            cpus.append(cpu)
            totals.append(auto_total_time((d / "stdout.txt").read_text()))
            if summ is None:
                summ = summarize(problem, result)
                f9 = fort9_counts(d / "fort.9")
            if kept_native_dir is None:
                kept_native_dir = d
            else:
                shutil.rmtree(d, ignore_errors=True)
            print(f"  native     run {k + 1}: {wall:8.3f} s", flush=True)
        if "native" in variants:
            rec["variants"]["native"] = variant_record(times, cpus, summ,
                                                       dict(f9, auto_total_time_cpu=totals))

        if "native_exe" in variants:
            times, cpus, totals, summ2 = [], [], [], None
            for k in range(repeats):
                work, out, wall, cpu = run_exe(kept_native_dir / "model_exe", kept_native_dir / "fort.2")
                times.append(wall)
                cpus.append(cpu)
                totals.append(auto_total_time(out))
                if summ2 is None:
                    summ2 = summarize(problem, read_output_dir(work))
                    f9 = fort9_counts(work / "fort.9")
                shutil.rmtree(work, ignore_errors=True)
                print(f"  native_exe run {k + 1}: {wall:8.3f} s", flush=True)
            rec["variants"]["native_exe"] = variant_record(times, cpus, summ2,
                                                           dict(f9, auto_total_time_cpu=totals))

        if "native_O2" in variants:
            if not (O2_AUTO / "lib" / "libbifpy.a").exists():
                rec["variants"]["native_O2"] = {"skipped": "build/ missing: run benches/auto/build_o2.sh"}
            else:
                exe = build_o2_exe(kept_native_dir / "model.f90", kept_native_dir)
                times, cpus, totals, summ3 = [], [], [], None
                for k in range(repeats):
                    work, out, wall, cpu = run_exe(exe, kept_native_dir / "fort.2")
                    times.append(wall)
                    cpus.append(cpu)
                    totals.append(auto_total_time(out))
                    if summ3 is None:
                        summ3 = summarize(problem, read_output_dir(work))
                        f9 = fort9_counts(work / "fort.9")
                    shutil.rmtree(work, ignore_errors=True)
                    print(f"  native_O2  run {k + 1}: {wall:8.3f} s", flush=True)
                extra = dict(f9, auto_total_time_cpu=totals)
                if callgrind:
                    extra["callgrind_instructions"] = callgrind_instructions(exe, kept_native_dir / "fort.2")
                    print(f"  native_O2  callgrind: {extra['callgrind_instructions']} instructions", flush=True)
                rec["variants"]["native_O2"] = variant_record(times, cpus, summ3, extra)
        if kept_native_dir is not None:
            rec["generated_equation_file"] = (kept_native_dir / "model.f90").read_text()
            shutil.rmtree(kept_native_dir, ignore_errors=True)

    rec["loadavg_after"] = os.getloadavg()
    return rec


# --------------------------------------------------------------------------
# table
# --------------------------------------------------------------------------

def _fmt(x, spec):
    return "–" if x is None else format(x, spec)


def table() -> str:
    rows = []
    header = ("| problem | variant | wall best [s] | 3 runs [s] | CPU best [s] | steps | Newton its | "
              "fold PAR | fold error | end PAR | end nodal error | instructions |")
    rows.append(header)
    rows.append("|" + "---|" * 12)
    files = sorted(RESULTS.glob("*.json"), key=lambda p: _order(p.stem))
    for f in files:
        rec = json.loads(f.read_text())
        if "variants" not in rec:
            continue
        for vname in ALL_VARIANTS:
            v = rec["variants"].get(vname)
            if v is None or "skipped" in v:
                continue
            runs = ", ".join(f"{t:.3f}" for t in v["wall_seconds"])
            rows.append(
                f"| {rec['problem']} | {vname} | {v['wall_seconds_best']:.3f} | {runs} | "
                f"{v['cpu_seconds_best']:.3f} | {v['steps']} | {v.get('newton_iterations_fort9_rows', '–')} | "
                f"{_fmt(v.get('fold_par'), '.11g')} | {_fmt(v.get('fold_error'), '.1e')} | "
                f"{v['end_par']:.6g} | {_fmt(v.get('end_nodal_error'), '.1e')} | "
                f"{_fmt(v.get('callgrind_instructions'), '.3e')} |")
    return "\n".join(rows)


def _order(stem):
    names = [p.name for p in P.all_problems()]
    return (names.index(stem) if stem in names else len(names), stem)


# --------------------------------------------------------------------------

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("problems", nargs="*", help="problem names (default: all); see problems.all_problems()")
    ap.add_argument("--variants", default=",".join(ALL_VARIANTS))
    ap.add_argument("--repeats", type=int, default=REPEATS)
    ap.add_argument("--interp-cap", type=float, default=300.0,
                    help="stop repeating the interp variant once one run takes longer than this [s]")
    ap.add_argument("--callgrind", action="store_true",
                    help="also count the instructions of the native_O2 executable with valgrind (slow, ~50x)")
    ap.add_argument("--table", action="store_true", help="print the table of results/*.json and exit")
    args = ap.parse_args(argv)
    if args.table:
        print(table())
        return 0
    variants = [v for v in args.variants.split(",") if v]
    for v in variants:
        if v not in ALL_VARIANTS:
            ap.error(f"unknown variant {v}")
    names = args.problems or [p.name for p in P.all_problems()]
    RESULTS.mkdir(exist_ok=True)
    for name in names:
        problem = P.problem_by_name(name)
        print(f"{name}:", flush=True)
        rec = bench_problem(problem, variants, args.repeats, args.interp_cap, args.callgrind)
        path = RESULTS / f"{name}.json"
        if path.exists():
            # keep variants measured earlier that this call did not run
            old = json.loads(path.read_text())
            for vname, v in old.get("variants", {}).items():
                rec["variants"].setdefault(vname, v)
        path.write_text(json.dumps(rec, indent=1) + "\n")
        for vname, v in rec["variants"].items():
            if "skipped" in v:
                print(f"  {vname}: skipped ({v['skipped']})")
                continue
            print(f"  {vname:10s} best {v['wall_seconds_best']:.3f} s, steps {v['steps']}, "
                  f"fold {v.get('fold_par')}, fold error {v.get('fold_error')}, "
                  f"end nodal error {v.get('end_nodal_error')}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
