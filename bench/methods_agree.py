"""Cross-check of the two interior-point methods: random grasps of 2-7 contacts of every model,
solved by `grasplmi batch` with `solver.method` primal_dual and barrier, every analysis and linear
objective. Prints the pairs of statuses and every disagreement in verdict or value (1e-6 relative).

    /usr/bin/python3 bench/methods_agree.py [--problems 300] [--seed 5]
"""
import argparse
import json
import os
import subprocess

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
MODELS = ["frictionless", "point_friction", "soft_elliptic", "soft_linear"]


def problem(rng):
    contacts = []
    for _ in range(int(rng.integers(2, 8))):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        model = str(rng.choice(MODELS, p=[0.1, 0.5, 0.2, 0.2]))
        c = {"model": model, "position": (-n + 0.05 * rng.normal(size=3)).tolist(), "normal": n.tolist()}
        if model != "frictionless":
            c["mu"] = float(rng.uniform(0.2, 1.0))
        if model.startswith("soft"):
            c["mu_torsion"] = float(rng.uniform(0.05, 0.5))
        contacts.append(c)
    p = {"contacts": contacts, "wrench": (0.5 * rng.normal(size=6)).tolist()}
    if rng.uniform() < 0.7:
        p["force_bounds"] = {"lower": -10, "upper": 10}
    return p


def run(exe, problems, analysis, method, objective=None):
    lines = []
    for p in problems:
        q = dict(p, solver={"method": method})
        if objective:
            q["objective"] = {"type": objective, "weights": 1}
        lines.append(json.dumps(q))
    out = subprocess.run([exe, "batch", "-", "--analysis", analysis], input="\n".join(lines), capture_output=True,
                         text=True, check=True).stdout
    return [json.loads(line) for line in out.splitlines()]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--problems", type=int, default=300)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--exe", default=os.path.join(ROOT, "build", "grasplmi"))
    opts = ap.parse_args()
    rng = np.random.default_rng(opts.seed)
    problems = [problem(rng) for _ in range(opts.problems)]
    disagreements = 0
    for analysis, objective in [("closure", None), ("feasibility", None), ("optimize", "min_normal"),
                                ("optimize", "min_max_force"), ("optimize", "max_margin")]:
        pd = run(opts.exe, problems, analysis, "primal_dual", objective)
        barrier = run(opts.exe, problems, analysis, "barrier", objective)
        pairs = {}
        for i, (a, b) in enumerate(zip(pd, barrier)):
            pairs[(a["status"], b["status"])] = pairs.get((a["status"], b["status"]), 0) + 1
            verdict = "force_closure" if analysis == "closure" else "feasible"
            value = "objective" if analysis == "optimize" else "margin"
            stalled = "numerical_error" in (a["status"], b["status"])
            solved = {"optimal", "optimal_inaccurate"}
            bounded_vs_not = {a["status"], b["status"]} & solved and "unbounded" in (a["status"], b["status"])
            if a[verdict] != b[verdict] and not stalled:
                disagreements += 1
                print(f"  problem {i}: {verdict} {a[verdict]} (primal-dual) vs {b[verdict]} (barrier)")
            elif bounded_vs_not:
                disagreements += 1
                print(f"  problem {i}: {a['status']} (primal-dual) vs {b['status']} (barrier)")
            elif (a["status"] == b["status"] == "optimal" and a[value] is not None and b[value] is not None
                  and abs(a[value] - b[value]) > 1e-6 * (1 + abs(b[value]))):
                disagreements += 1
                print(f"  problem {i}: {value} {a[value]} (primal-dual) vs {b[value]} (barrier)")
        label = analysis + (f" {objective}" if objective else "")
        print(f"{label}: (primal-dual, barrier) statuses {dict(sorted(pairs.items(), key=lambda kv: -kv[1]))}")
    print(f"disagreements: {disagreements} in {opts.problems} problems x 5 analyses")


if __name__ == "__main__":
    main()
