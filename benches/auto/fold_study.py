#!/usr/bin/env python3
"""What limits the accuracy of AUTO's located fold? Bratu and catenary
(problems.py settings) with NTST in {10, 20, 40, 80} and EPSS in
{1e-4 (the benchmark's value, demo exp), 1e-5, 1e-7}; every other
constant unchanged. Uses transpile=True (same numerics as the
interpreted path: run_auto.py finds identical folds on both).
Writes results/fold_study.json and prints a Markdown table.

    /work/venv-auto/bin/python benches/auto/fold_study.py
"""
import json
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import problems as P  # noqa: E402
from bifpy import auto  # noqa: E402

rows = []
print("| problem | NTST | EPSS | fold PAR (AUTO, 11 digits) | exact | error | steps |")
print("|---|---|---|---|---|---|---|")
for make in (P.bratu_problem, P.catenary_problem):
    for ntst in (10, 20, 40, 80):
        for epss in (1e-4, 1e-5, 1e-7):
            p = make(ntst)
            p.settings["epss"] = epss
            r = auto.run(p.func, p.stpnt, p.settings, icu=list(p.icu), bcnd=p.bcnd, transpile=True)
            pts = r.branches[0].points
            lp = [q for q in pts if q.point_type == auto.PointType.FOLD]
            exact = p.reference["fold_lambda_exact"]
            lam = lp[0].parameters[0] if lp else None
            err = abs(lam - exact) if lp else None
            steps = pts[-1].point_number - pts[0].point_number
            rows.append(dict(problem=make.__name__.replace("_problem", ""), ntst=ntst, epss=epss,
                             fold_par=lam, exact=exact, error=err, steps=steps))
            print(f"| {rows[-1]['problem']} | {ntst} | {epss:g} | {lam!r} | {exact!r} | "
                  f"{err:.2e} | {steps} |", flush=True)
(HERE / "results" / "fold_study.json").write_text(json.dumps(rows, indent=1) + "\n")
