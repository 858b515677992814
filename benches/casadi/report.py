"""Runs both sides of the rolling-disk comparison one after the other and
writes benches/results/casadi_disk.json and casadi_disk.md.

Ours: the rolling-disk binary (Section 2.2, indirect method, sweep
continuation in mu), timed as a child process. Its branch gives the alpha
targets: the steps' path weights and the located alpha = 272. CasADi:
disk_tracking.py on those targets, in its own process. Called by run.sh.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def children_cpu():
    """User + system CPU seconds of the waited-for children so far."""
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def run_ours(binary, out, threads=None):
    """One run of the rolling-disk binary: wall and CPU seconds, and the
    points of its branch read from summary.json and branch.json."""
    env = dict(os.environ)
    if threads is not None:
        env["RAYON_NUM_THREADS"] = str(threads)
    cpu, wall = children_cpu(), time.perf_counter()
    subprocess.run([binary, "--out", str(out), "--quiet"], env=env, check=True,
                   stdout=subprocess.DEVNULL)
    wall, cpu = time.perf_counter() - wall, children_cpu() - cpu
    summary = json.loads((out / "summary.json").read_text())
    branch = json.loads((out / "branch.json").read_text())
    n = branch["points"][0]["solution"]["dims"]["n"]
    theta_b = lambda p: p["solution"]["y"][-n:-n + 4]  # theta(b): first entries of the last node
    # The binary records cumulative continuation seconds per point; a step's
    # time is the difference. The first point is the start homotopy's end.
    points, before = [], 0.0
    for step, p in zip(summary["steps"], branch["points"]):
        seconds = p["seconds"] - before + (summary["start_seconds"] if step["j"] == 0 else 0.0)
        before = p["seconds"]
        points.append({"alpha": step["weight"], "kind": "start" if step["j"] == 0 else "step",
                       "j": step["j"], "seconds": seconds,
                       "newton_iterations": step["newton_iterations"],
                       "mesh_nodes": step["mesh_nodes"], "J": step["J"],
                       "J_plus_CT": step["J_with_C"], "tracking_error": step["tracking_error"],
                       "mu_s_min": None, "theta_b": theta_b(p)})
    points[0]["mu_s_min"] = summary["start"]["mu_s_min"]
    points[-1]["mu_s_min"] = summary["end"]["mu_s_min"]
    for loc, p in zip(summary["located"], branch["special"]):
        inside = next(q["j"] for q in points if q["alpha"] > loc["weight"])
        points.append({"alpha": loc["weight"], "kind": "located", "j": None,
                       "seconds": None, "inside_step": inside,
                       "newton_iterations": p["newton_iterations"],
                       "mesh_nodes": len(p["solution"]["mesh"]), "J": loc["J"],
                       "J_plus_CT": loc["J_with_C"], "tracking_error": loc["tracking_error"],
                       "mu_s_min": loc["mu_s_min"], "theta_b": theta_b(p)})
    points.sort(key=lambda q: q["alpha"])
    return {"wall_s": wall, "cpu_s": cpu, "threads": threads or "default (rayon: all cores)",
            "start_s": summary["start_seconds"], "continuation_s": summary["continuation_seconds"],
            "work": summary["work"], "points": points}


def fmt(v, digits=4):
    return "–" if v is None else f"{v:.{digits}f}"


def med(xs):
    return statistics.median(xs)


MODES = {  # CasADi branch: its label in the tables
    "guarded": "guarded N",
    "guarded_2N": "guarded 2N",
    "targets": "targets N",
    "targets_primal": "targets N, primal only",
    "targets_zero_dual": "targets N, zero multipliers",
}


def same_extremal(p, x):
    """Whether a CasADi solution x is on our extremal at our point p: J within
    1e-4 relative and every theta_i(b) within 0.01."""
    return (abs(x["J"] - p["J"]) < 1e-4 * abs(p["J"])
            and max(abs(a - b) for a, b in zip(x["theta_b"], p["theta_b"])) < 0.01)


def table(machine, ours, casadi):
    """The markdown report: machine, per-target timings, per-target results
    of every branch, the check target on two grids, and the totals."""
    runs = ours["runs"]
    points = runs[0]["points"]
    modes = casadi["modes"]
    th = lambda v: "(" + ", ".join(f"{x:.3f}" for x in v) + ")"
    m = machine
    lines = [f"Measured {m['date']} (repository HEAD {m['commit']}) on `nproc` = {m['nproc']} "
             f"({m['cpu']}); "
             f"load average (1, 5, 15 min) {m['load_before']} before, {m['load_after']} after. "
             f"Other jobs may have been running: wall times are upper bounds, CPU times are the "
             f"steadier figure.", ""]
    lines += [f"Ours: `rolling-disk` (release; {m['binary']}), relative tolerance 1e-8, "
              f"{len(runs)} runs. "
              f"CasADi {casadi['casadi']} + IPOPT ({casadi['ipopt_options']}): "
              f"{casadi['transcription']} ({casadi['unknowns']} unknowns, "
              f"{casadi['constraints']} constraints; 2N: {casadi['unknowns_2N']} unknowns); "
              f"{len(modes['guarded']['runs'])} runs of each branch on N, one on 2N; medians. "
              f"Every CasADi solve is warm-started from the previous target's solution, with its "
              f"multipliers unless the branch says otherwise (*primal only*: IPOPT's own "
              f"least-squares multipliers; *zero multipliers*: `warm_start_init_point` with "
              f"zeros). *guarded*: a solve that moves some θ_i(b) by more than π/2 is rejected "
              f"and the geometric mean of the α's is tried first (our examples' revolution "
              f"guard); *targets*: one solve per target.", ""]
    head = "| α | ours [s] | ours Newton its |"
    rule = "|---|---|---|"
    for label in MODES.values():
        head += f" {label} [s] | solves / its |"
        rule += "---|---|"
    lines += [head, rule]
    for i, p in enumerate(points):
        if p["kind"] == "located":
            ours_s = f"(in step {p['inside_step']})"
        else:
            ours_s = fmt(med([r["points"][i]["seconds"] for r in runs]), 2)
        its = "start homotopy" if p["kind"] == "start" else p["newton_iterations"]
        row = f"| {p['alpha']:.2f} | {ours_s} | {its} |"
        for mode in MODES:
            rs = modes[mode]["runs"]
            row += (f" {fmt(med([r[i]['wall_s'] for r in rs]), 3)} "
                    f"| {rs[0][i]['solves']} / {rs[0][i]['iterations']} |")
        lines.append(row)
    tot = lambda rs, key: [sum(x[key] for x in r) for r in rs]
    ours_total = med([r["start_s"] + r["continuation_s"] for r in runs])
    row = f"| **total** | {fmt(ours_total, 2)} | {runs[0]['work']['newton_iterations']} (all solves) |"
    for mode in MODES:
        rs = modes[mode]["runs"]
        row += (f" {fmt(med(tot(rs, 'wall_s')), 2)} "
                f"| {sum(x['solves'] for x in rs[0])} / {sum(x['iterations'] for x in rs[0])} |")
    lines.append(row)
    for x in modes["guarded"]["runs"][0]:
        if x["solves"] > 1:
            tried = ", ".join(f"{s['alpha']:.4g}{' (rejected)' if s['guard_tripped'] else ''}"
                              for s in x["solve_log"])
            lines += ["", f"Guarded solves on the way to α = {x['alpha']:.2f}, in order: {tried}."]

    lines += ["", "Totals (every run):", ""]
    lines += [f"- ours, whole process: wall {', '.join(fmt(r['wall_s'], 1) for r in runs)} s, "
              f"CPU {', '.join(fmt(r['cpu_s'], 1) for r in runs)} s "
              f"(start homotopy {', '.join(fmt(r['start_s'], 1) for r in runs)} s, "
              f"continuation {', '.join(fmt(r['continuation_s'], 1) for r in runs)} s)"]
    if ours.get("one_thread"):
        o = ours["one_thread"]
        lines += [f"- ours, one thread (`RAYON_NUM_THREADS=1`): wall {fmt(o['wall_s'], 1)} s, "
                  f"CPU {fmt(o['cpu_s'], 1)} s"]
    for mode, label in MODES.items():
        rs = modes[mode]["runs"]
        lines += [f"- CasADi {label}, IPOPT calls: wall "
                  f"{', '.join(fmt(v, 2) for v in tot(rs, 'wall_s'))} s, CPU "
                  f"{', '.join(fmt(v, 2) for v in tot(rs, 'cpu_s'))} s"]
    for mode, setup in (("guarded", casadi["setup_s"]), ("guarded_2N", casadi["setup_2N_s"])):
        t = med(tot(modes[mode]["runs"], "wall_s"))
        lines += [f"- ours (start + continuation) / CasADi {MODES[mode]} (IPOPT calls), medians: "
                  f"{ours_total / t:.1f}×; with CasADi's NLP set-up added: "
                  f"{ours_total / (t + setup):.1f}×"]
    lines += [f"- CasADi, building the NLP and IPOPT's solvers (once per grid, not in the rows): "
              f"N {fmt(casadi['setup_s'], 2)} s, 2N {fmt(casadi['setup_2N_s'], 2)} s; "
              f"the whole CasADi process (import, both grids, every branch and repeat, checks): "
              f"wall {fmt(casadi['process_wall_s'], 1)} s, CPU {fmt(casadi['process_cpu_s'], 1)} s"]

    final = [x["final_step_regularization"] for mode in MODES for x in modes[mode]["runs"][0]]
    lines += [f"- IPOPT's last step needed no Hessian regularization (so the reduced Hessian was "
              f"positive definite: strict local minima) at {sum(r == 0 for r in final)} of "
              f"{len(final)} CasADi end points"]

    guarded, fine = modes["guarded"]["runs"][0], modes["guarded_2N"]["runs"][0]
    lines += ["", "Our branch, both sides:", "",
              "| α | J ours | J guarded N | J guarded 2N | tracking error ours | guarded N "
              "| guarded 2N | μ_s ours | μ_s guarded 2N | θ(b) ours | θ(b) guarded 2N |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for i, p in enumerate(points):
        g, f2 = guarded[i], fine[i]
        lines.append(f"| {p['alpha']:.2f} | {fmt(p['J'], 6)} | {fmt(g['J'], 6)} | {fmt(f2['J'], 6)} "
                     f"| {fmt(p['tracking_error'], 6)} | {fmt(g['tracking_error'], 6)} "
                     f"| {fmt(f2['tracking_error'], 6)} | {fmt(p['mu_s_min'])} "
                     f"| {fmt(f2['mu_s_min'])} | {th(p['theta_b'])} | {th(f2['theta_b'])} |")
    for mode in ("targets", "targets_primal", "targets_zero_dual"):
        lines += ["", f"CasADi {MODES[mode]}, one solve per target:", "",
                  "| α | status | J | J + C·T | tracking error | μ_s | θ(b) | extremal "
                  "| guard would trip | last-step Hessian regularization |",
                  "|---|---|---|---|---|---|---|---|---|---|"]
        for p, x in zip(points, modes[mode]["runs"][0]):
            lines.append(f"| {x['alpha']:.2f} | {x['status']} | {fmt(x['J'], 6)} "
                         f"| {fmt(x['J_plus_CT'], 4)} | {fmt(x['tracking_error'], 6)} "
                         f"| {fmt(x['mu_s_min'])} | {th(x['theta_b'])} "
                         f"| {'ours' if same_extremal(p, x) else 'another'} "
                         f"| {'yes' if x['guard_tripped'] else ''} "
                         f"| {x['final_step_regularization']:.1g} |")
    loc = next(p for p in points if p["kind"] == "located")
    lines += ["", f"At α = {loc['alpha']:.4g} (our located point), N and 2N:", "",
              "| solution | J | J + C·T | tracking error | μ_s | θ(b) "
              "| max state difference N vs 2N |",
              "|---|---|---|---|---|---|---|",
              f"| ours (indirect, rtol 1e-8) | {fmt(loc['J'], 7)} | {fmt(loc['J_plus_CT'], 4)} "
              f"| {fmt(loc['tracking_error'], 7)} | {fmt(loc['mu_s_min'])} | {th(loc['theta_b'])} | |"]
    for mode in ("guarded", "targets", "targets_primal", "targets_zero_dual"):
        rs = modes[mode]["runs"][0]
        x = next(r for r in rs if r["alpha"] == loc["alpha"])
        c = modes[mode]["check_2N"]
        lines.append(f"| CasADi {MODES[mode]} | {fmt(x['J'], 7)} | {fmt(x['J_plus_CT'], 4)} "
                     f"| {fmt(x['tracking_error'], 7)} | {fmt(x['mu_s_min'])} "
                     f"| {th(x['theta_b'])} | |")
        lines.append(f"| the same, re-solved on 2N = {c['intervals']} | {fmt(c['J'], 7)} "
                     f"| {fmt(c['J_plus_CT'], 4)} | {fmt(c['tracking_error'], 7)} "
                     f"| {fmt(c['mu_s_min'])} | {th(c['theta_b'])} "
                     f"| {c['max_state_difference']:.1e} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--binary", required=True, help="the rolling-disk executable")
    ap.add_argument("--source-note", default="", help="where the binary comes from, for the report")
    ap.add_argument("--python", required=True, help="a Python with casadi and numpy")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--one-thread", action="store_true",
                    help="also time one run of ours with RAYON_NUM_THREADS=1")
    ap.add_argument("--work", required=True, help="scratch directory for the runs' outputs")
    ap.add_argument("--results", required=True, help="where casadi_disk.{json,md} go")
    args = ap.parse_args()
    work, results = Path(args.work), Path(args.results)
    work.mkdir(parents=True, exist_ok=True)

    cpu_model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                      if l.startswith("model name")), "unknown")
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, cwd=HERE).stdout.strip()
    machine = {"nproc": os.cpu_count(), "cpu": cpu_model, "commit": commit,
               "binary": args.source_note or args.binary,
               "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
               "load_before": [round(v, 2) for v in os.getloadavg()]}

    runs = []
    for r in range(args.repeats):
        print(f"report.py: rolling-disk run {r + 1}/{args.repeats}", file=sys.stderr)
        runs.append(run_ours(args.binary, work / f"ours-{r}"))
    first = [(p["alpha"], p["J"]) for p in runs[0]["points"]]
    if any([(p["alpha"], p["J"]) for p in r["points"]] != first for r in runs):
        raise SystemExit("report.py: the rolling-disk runs differ")
    ours = {"runs": runs}
    if args.one_thread:
        print("report.py: rolling-disk on one thread", file=sys.stderr)
        ours["one_thread"] = run_ours(args.binary, work / "ours-1thread", threads=1)

    alphas = [p["alpha"] for p in runs[0]["points"]]
    located = next(p["alpha"] for p in runs[0]["points"] if p["kind"] == "located")
    print(f"report.py: CasADi on alpha = {alphas}", file=sys.stderr)
    out = work / "casadi.json"
    cpu, wall = children_cpu(), time.perf_counter()
    subprocess.run([args.python, str(HERE / "disk_tracking.py"), "--alphas", *map(repr, alphas),
                    "--check-alpha", repr(located), "--repeats", str(args.repeats),
                    "--out", str(out)], check=True, stdout=subprocess.DEVNULL)
    casadi = json.loads(out.read_text())
    casadi["process_wall_s"] = time.perf_counter() - wall
    casadi["process_cpu_s"] = children_cpu() - cpu
    machine["load_after"] = [round(v, 2) for v in os.getloadavg()]

    results.mkdir(parents=True, exist_ok=True)
    (results / "casadi_disk.json").write_text(json.dumps(
        {"machine": machine, "ours": ours, "casadi": casadi}, indent=1) + "\n")
    (results / "casadi_disk.md").write_text(table(machine, ours, casadi))
    print((results / "casadi_disk.md").read_text())


if __name__ == "__main__":
    main()
