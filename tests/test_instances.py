#!/usr/bin/env python3
"""Runs every analysis, under every method and linear solver, on the corpus of hard instances
(tests/instances/, see its generate.py) and checks each answer twice: against
the contract, from x alone (by both of the product's checkers, python/grasplmi/check.py
and `grasplmi check`), and against the
instance's expected answer, found without grasplmi (CVXOPT on a second
formulation, and closed forms).

A verdict (closure, feasible) must agree with the expected one wherever that
one is certain; under `automatic` every answer must be a verdict, under the
other methods a failed solve is allowed (the barrier method cannot reach an
optimum on the boundary) but must then print nothing it did not compute.
Margins and min_normal optima must match to 1e-6 relative. Answers listed
as known shortfalls (`known` in expected.json, with the reason) are counted
apart; one that starts to pass fails the run until it is taken off the list.

usage: test_instances.py GRASPLMI [--table] [--corpus DIR] [--share N]
  --table: the README's counts
  --corpus: another corpus in the same layout (random_problems.py writes one)
  --share N: one answer in N only (every N-th of the instance x analysis x
    method runs, which still visits every instance, analysis and method): the
    sanitizers' build, whose memory checks do not need the whole corpus that
    the Release build's run checks the answers of
"""
import json
import os
import subprocess
import sys
from collections import defaultdict

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "python", "grasplmi"))
from check import Checker  # noqa: E402  (the product's Python checker: NumPy only, no build needed)

INSTANCES = os.path.join(HERE, "instances")
# (method, the primal-dual method's linear solver)
METHODS = (("automatic", None), ("primal_dual", "dense"), ("primal_dual", "grouped"),
           ("primal_dual", "block_elimination"), ("barrier", None))
ANALYSES = [("closure", None), ("feasibility", None), ("optimize", "min_normal"), ("optimize", "max_margin"),
            ("optimize", "min_max_force"), ("optimize", "maxdet_all")]
VERDICTS = {"optimal", "optimal_inaccurate", "infeasible", "unbounded"}


def close(a, b, rel=1e-6):
    return abs(a - b) <= rel * (1 + abs(b))


def disagreements(command, objective, method, expected, r):
    """What the answer r gets wrong against the expected answer."""
    out = []
    status = r["status"]
    if method == "automatic" and status not in VERDICTS:
        out.append(f"no verdict: {status}")
    if status not in VERDICTS:
        return out
    if command == "closure":
        e = expected["closure"]
        if r["rank"] != e["rank"]:
            out.append(f"rank {r['rank']}, expected {e['rank']}")
        if "force_closure" in e and r["force_closure"] != e["force_closure"]:
            out.append(f"force_closure {r['force_closure']}, expected {e['force_closure']}")
        if e.get("margin") is not None and r["margin"] is not None and not close(r["margin"], e["margin"]):
            out.append(f"margin {r['margin']}, expected {e['margin']}")
        return out
    e = expected.get("feasibility")
    if e is None:
        return out
    if "feasible" in e and r["feasible"] != e["feasible"] and objective != "maxdet_all":
        out.append(f"feasible {r['feasible']}, expected {e['feasible']}")
    if command == "feasibility" or objective == "max_margin":
        if e["status"] == "unbounded" and status != "unbounded":
            out.append(f"status {status}, expected an unbounded margin")
        if e["status"] == "optimal" and r.get("margin") is not None and not close(r["margin"], e["margin"]):
            out.append(f"margin {r['margin']}, expected {e['margin']}")
    if objective == "min_normal" and expected.get("min_normal") is not None and r["objective"] is not None:
        if not close(r["objective"], expected["min_normal"], 1e-6):
            out.append(f"min_normal {r['objective']}, expected {expected['min_normal']}")
    return out


def main(argv):
    grasplmi = argv[1]
    corpus = argv[argv.index("--corpus") + 1] if "--corpus" in argv else INSTANCES
    with open(os.path.join(corpus, "expected.json")) as f:
        expected = json.load(f)
    counts = defaultdict(lambda: [0, 0, 0, 0, 0])  # instances, answers, contract faults, disagreements, known
    failures, known_open = [], []
    share = int(argv[argv.index("--share") + 1]) if "--share" in argv else 1
    combination = -1  # (counted over the corpus, shifted by one an instance: every pair comes round)
    for rel, e in sorted(expected.items()):
        combination += 1
        path = os.path.join(corpus, rel)
        with open(path) as f:
            problem = json.load(f)
        fam = counts[e["family"]]
        fam[0] += 1
        for command, objective in ANALYSES:
            for method, linear_solver in METHODS:
                combination += 1
                if combination % share:
                    continue
                args = [grasplmi, command, "-", "--method", method]
                if objective:
                    args += ["--objective", objective]
                posed = dict(problem)
                if linear_solver:
                    posed["solver"] = dict(problem.get("solver", {}), linear_solver=linear_solver)
                p = subprocess.run(args, input=json.dumps(posed), capture_output=True, text=True, timeout=120)
                where = (f"{rel} {command}{' ' + objective if objective else ''} --method {method}"
                         + (f" linear_solver {linear_solver}" if linear_solver else ""))
                if p.returncode != 0:
                    failures.append(f"{where}: exit {p.returncode}: {p.stderr.strip()[:200]}")
                    fam[2] += 1
                    continue
                r = json.loads(p.stdout)
                fam[1] += 1
                faults = Checker(command, problem, r).run()
                checked = subprocess.run([grasplmi, "check", path, "-"], input=p.stdout, capture_output=True, text=True,
                                         timeout=60)
                if checked.returncode != 0:
                    faults.append("grasplmi check: " + (checked.stdout.strip() or checked.stderr.strip()).replace("\n", "; "))
                if faults:
                    fam[2] += 1
                    failures.append(f"{where}: contract: {'; '.join(faults)}")
                wrong = disagreements(command, objective, method, e, r)
                known = e.get("known", {}).get(f"{command}{' ' + objective if objective else ''}")
                if wrong and known and method == "automatic":
                    fam[4] += 1
                    known_open.append(f"{where}: {'; '.join(wrong)} (known: {known})")
                elif wrong:
                    fam[3] += 1
                    failures.append(f"{where}: {'; '.join(wrong)}")
                elif known and method == "automatic":
                    failures.append(f"{where}: now passes; remove it from KNOWN in generate.py")
    if "--table" in argv:
        print("| family | instances | answers checked | contract faults | disagreements | known, open |")
        print("|---|---:|---:|---:|---:|---:|")
        for name in sorted(counts):
            print("| {} | {} | {} | {} | {} | {} |".format(name, *counts[name]))
        total = [sum(c[i] for c in counts.values()) for i in range(5)]
        print("| all | {} | {} | {} | {} | {} |".format(*total))
    for f in known_open:
        print("known:", f)
    for f in failures:
        print(f)
    total = sum(c[1] for c in counts.values())
    print(f"{len(expected)} instances, {total} answers, {len(failures)} failures", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
