#!/usr/bin/python3
"""Runs the benchmarks and prints their tables (Markdown): build/bench_solver
(Google Benchmark: grasplmi against CSDP and DSDP on the SDP form and GLPK on
the 8-facet LP, same run, same machine), force-closure checks per second
through `grasplmi batch` on one core and on all, and the batch's memory on a
short and a long input. With --write-readme the tables replace docs/benchmarks.md's
benchmark section (between its bench markers), with the machine they came from.

usage: /usr/bin/python3 bench/report.py [BUILD_DIR] [--min-time SECONDS] [--write-readme]
"""
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"


def bench_medians(build, min_time):
    exe = os.path.join(build, "bench_solver")
    out = subprocess.run([exe, "--benchmark_format=json", "--benchmark_min_time=" + min_time,
                          "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"],
                         capture_output=True, text=True, check=True).stdout
    data = json.loads(out)
    med, errors, iters = {}, {}, {}
    for b in data["benchmarks"]:
        if b.get("error_occurred"):
            errors[b["run_name"]] = b.get("error_message", "failed")
        elif b.get("aggregate_name") == "median":
            med[b["run_name"]] = b["real_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
            if "solver_iterations" in b:
                iters[b["run_name"]] = int(round(b["solver_iterations"]))
    return med, errors, iters, data["context"]


def cell(med, errors, name, fmt="{:.1f}"):
    if name in med:
        return fmt.format(med[name])
    return "failed: " + errors[name] if name in errors else "-"


def ratio(med, a, b):
    return f"{med[a] / med[b]:.1f}x" if a in med and b in med else "-"


def random_closure_lines(count, seed=3):
    """Random 4-contact grasps (point contacts with friction on a sphere)."""
    rng = np.random.default_rng(seed)
    lines = []
    for _ in range(count):
        contacts = []
        for _ in range(4):
            p = rng.normal(size=3)
            p /= np.linalg.norm(p)
            contacts.append({"model": "point_friction", "position": p.tolist(), "normal": (-p).tolist(), "mu": 0.5})
        lines.append(json.dumps({"contacts": contacts}))
    return "\n".join(lines) + "\n"


def run_batch(exe, text, threads):
    """Wall time, peak memory (kB) and result count of one batch, fed from a
    file, output to a file. The peak is the child's own VmHWM, polled from
    /proc while it runs: getrusage would also count the copy of this Python
    process that the fork made before exec."""
    import tempfile
    with tempfile.NamedTemporaryFile("w", suffix=".jsonl") as f, tempfile.TemporaryFile("w+") as out:
        f.write(text)
        f.flush()
        t0 = time.perf_counter()
        p = subprocess.Popen([exe, "batch", f.name, "--analysis", "closure", "--threads", str(threads)], stdout=out,
                             stderr=subprocess.DEVNULL)
        peak = 0
        while p.poll() is None:
            try:
                with open(f"/proc/{p.pid}/status") as st:
                    for line in st:
                        if line.startswith("VmHWM:"):
                            peak = max(peak, int(line.split()[1]))
            except OSError:
                pass
            time.sleep(0.002)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            sys.exit(f"grasplmi batch failed ({p.returncode})")
        out.seek(0)
        return wall, peak, sum(1 for _ in out)


def python_threads(count=40):
    """Seconds for `count` optimizations of a 32-contact grasp from one
    Python thread, then split over one Python thread per core: the GIL is
    released during solves."""
    import threading
    sys.path.insert(0, os.path.join(ROOT, "build", "python"))
    import grasplmi
    rng = np.random.default_rng(4)
    contacts = []
    for _ in range(32):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        contacts.append(grasplmi.Contact("point_friction", position=d, normal=-d, mu=0.5))
    p = grasplmi.make_problem(contacts, wrench=[0, 0, 0.8, 0, 0, 0], force_bounds={"lower": -10, "upper": 10})
    grasplmi.optimize(p, objective="min_normal")
    t0 = time.perf_counter()
    for _ in range(count):
        grasplmi.optimize(p, objective="min_normal")
    one = time.perf_counter() - t0
    cores = os.cpu_count() or 1

    def work():
        for _ in range(count // cores):
            grasplmi.optimize(p, objective="min_normal")

    threads = [threading.Thread(target=work) for _ in range(cores)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return one, time.perf_counter() - t0, cores


def main():
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build", nargs="?", default=os.path.join(ROOT, "build"), help="build folder (default: build)")
    ap.add_argument("--min-time", default="0.3", help="Google Benchmark's minimum seconds per benchmark")
    ap.add_argument("--write-readme", action="store_true", help="put the tables into docs/benchmarks.md")
    opts = ap.parse_args()
    build = opts.build
    med, errors, iters, ctx = bench_medians(build, opts.min_time)
    out = []
    w = out.append
    cpu = ""
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    w(f"Measured on {platform.node()}: {cpu or platform.processor()}, {ctx.get('num_cpus')} CPUs, "
      f"{time.strftime('%Y-%m-%d')}; medians of 5 repetitions; the spans as each table says; "
      f"`/usr/bin/python3 bench/report.py --write-readme` regenerates this section.")
    w("")
    w("The whole library call (`force_optimization` or `force_feasibility` on the grasp: formulation, rank "
      "analysis, setup, solve and the answer's checks; no JSON) against its solve alone on a Solver set up "
      "once, min_normal on the paper's example and on random grasps of k point contacts with friction (force "
      "bounds). Repeated calls on one thread go through its workspace (grasps of up to 64 contacts), as a "
      "GraspSolver's do; a cold call is the first of its shape (a new GraspSolver: formulation, setup and "
      "solve from nothing). Per contact is compared with 16 contacts over the same span (repeated with "
      "repeated, cold with cold):")
    w("")
    w("| problem | whole call (us) | cold whole call (us) | solve alone (us) | whole / solve | cold / solve | "
      "whole call per contact (us) | per contact / at 16 | cold per contact / at 16 |")
    w("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in ("min_normal", "feasibility_margin"):
        wc, cc, g = (f"{s}/paper/{name}" for s in ("grasplmi_whole", "grasplmi_cold", "grasplmi"))
        w(f"| paper, {name} | {cell(med, errors, wc)} | {cell(med, errors, cc)} | {cell(med, errors, g)} | "
          f"{ratio(med, wc, g)} | {ratio(med, cc, g)} | - | - | - |")
    base = med.get("grasplmi_whole/random_min_normal/contacts:16")
    cold_base = med.get("grasplmi_cold/random_min_normal/contacts:16")
    for k in (4, 16, 64, 256, 1000, 4000):
        wc, cc, g = (f"{s}/random_min_normal/contacts:{k}" for s in ("grasplmi_whole", "grasplmi_cold", "grasplmi"))
        per = f"{med[wc] / k:.1f}" if wc in med else "-"
        rel = f"{(med[wc] / k) / (base / 16):.2f}" if wc in med and base else "-"
        cold_rel = f"{(med[cc] / k) / (cold_base / 16):.2f}" if cc in med and cold_base else "-"
        w(f"| k = {k} | {cell(med, errors, wc)} | {cell(med, errors, cc)} | {cell(med, errors, g)} | "
          f"{ratio(med, wc, g)} | {ratio(med, cc, g)} | {per} | {rel} | {cold_rel} |")
    w("")
    w("The paper's example (internal basis, 2 variables), every objective; CSDP and DSDP take the same SDP "
      "form (arrow blocks as dense LMI blocks; they have no log-det objective); the 8-facet LP in x-space. "
      "CSDP and DSDP are timed over their setup and solve (their data built outside the timed loop; CSDP's "
      "easy_sdp reads its parameter file on each call, the only way its library takes parameters), and "
      "compared with grasplmi's setup and solve on the same conic problem; grasplmi's solve alone is beside:")
    w("")
    w("| problem | method | iterations | grasplmi solve (us) | grasplmi setup + solve (us) | CSDP (us) | DSDP (us) "
      "| CSDP / grasplmi setup + solve | DSDP / grasplmi setup + solve | barrier method (us, iterations) "
      "| barrier / grasplmi |")
    w("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name in ["feasibility_margin", "min_normal", "maxdet_cones", "maxdet_all", "min_max_force", "max_margin"]:
        g, c, d = "grasplmi/paper/" + name, "csdp/paper/" + name, "dsdp/paper/" + name
        gs = "grasplmi_setup_solve/paper/" + name
        b = "grasplmi_barrier/paper/" + name
        method = "barrier" if "maxdet" in name else "primal-dual"
        bcell = f"{cell(med, errors, b)} ({iters.get(b, '-')})" if b in med else "-"
        w(f"| {name} | {method} | {iters.get(g, '-')} | {cell(med, errors, g)} | {cell(med, errors, gs)} | "
          f"{cell(med, errors, c)} | {cell(med, errors, d)} | {ratio(med, c, gs)} | {ratio(med, d, gs)} | {bcell} | "
          f"{ratio(med, b, g)} |")
    eq = []
    for name in ["min_normal", "min_max_force"]:
        g8, c = "grasplmi_tol8/paper/" + name, "csdp/paper/" + name
        if g8 in med:
            eq.append(f"{name} {cell(med, errors, g8)} us solve alone ({iters.get(g8, '-')} iterations)")
    if eq:
        w(f"| at CSDP's tolerances (1e-8 on the gap and the residuals; grasplmi's default is 1e-9): "
          f"{'; '.join(eq)} | | | | | | | | | | |")
    w(f"| min_normal, 8-facet LP: GLPK simplex {cell(med, errors, 'glpk/paper_lp8/min_normal')} us, "
      f"grasplmi on that LP {cell(med, errors, 'grasplmi/paper_lp8/min_normal')} us | | | | | "
      f"GLPK LP / grasplmi exact: {ratio(med, 'glpk/paper_lp8/min_normal', 'grasplmi/paper/min_normal')} | |")
    traj = med.get("grasplmi/trajectory/100_steps")
    if traj:
        w("")
        w(f"The trajectory (section V.C), 100 warm-started maxdet2 solves with each step's set-up: "
          f"{traj / 1000:.2f} ms in all; the paper's `maxdet` took 945.3 ms in 1999 ({945300 / traj:.0f}x).")
    w("")
    w("Random grasps of k point contacts with friction (force bounds, min_normal), x-space form "
      "(G x = F as equality rows), primal-dual method with the grouped elimination (a group per contact); "
      "its peers: the same method with the general block elimination, the barrier method, and GLPK's simplex "
      "on the 8-facet LP of the same grasp, from its standard basis:")
    w("")
    w("| contacts | iterations | grasplmi exact (us) | us per contact | per contact / at 16 | "
      "block elimination (us) | barrier method (us) | GLPK 8-facet LP (us) | grasplmi 8-facet LP (us) | "
      "GLPK LP / grasplmi exact |")
    w("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    base = med.get("grasplmi/random_min_normal/contacts:16")
    for k in (4, 16, 64, 256, 1000):
        g = f"grasplmi/random_min_normal/contacts:{k}"
        rel = f"{(med[g] / k) / (base / 16):.2f}" if g in med and base else "-"
        per = f"{med[g] / k:.1f}" if g in med else "-"
        b = f"grasplmi_barrier/random_min_normal/contacts:{k}"
        bcell = f"{cell(med, errors, b)} ({ratio(med, b, g)})" if b in med else "-"
        e = f"grasplmi_elimination/random_min_normal/contacts:{k}"
        ecell = f"{cell(med, errors, e)} ({ratio(med, e, g)})" if e in med else "-"
        w(f"| {k} | {iters.get(g, '-')} | {cell(med, errors, g)} | {per} | {rel} | {ecell} | {bcell} | "
          f"{cell(med, errors, f'glpk/random_lp8/contacts:{k}')} | "
          f"{cell(med, errors, f'grasplmi/random_lp8/contacts:{k}')} | {ratio(med, f'glpk/random_lp8/contacts:{k}', g)} |")
    w("")
    w("The same grasps in the paper's form x = G# F + V z (dense in z, no equality rows), which CSDP and DSDP take "
      "(setup and solve against setup and solve, as above):")
    w("")
    w("| contacts | grasplmi solve (us) | grasplmi setup + solve (us) | CSDP (us) | DSDP (us) | "
      "CSDP / grasplmi setup + solve | DSDP / grasplmi setup + solve |")
    w("|---:|---:|---:|---:|---:|---:|---:|")
    for k in (4, 16):
        g, gs, c, d = (f"{s}/random_min_normal_z/contacts:{k}" for s in ("grasplmi", "grasplmi_setup_solve", "csdp", "dsdp"))
        w(f"| {k} | {cell(med, errors, g)} | {cell(med, errors, gs)} | {cell(med, errors, c)} | {cell(med, errors, d)} | "
          f"{ratio(med, c, gs)} | {ratio(med, d, gs)} |")

    exe = os.path.join(build, "grasplmi")
    lines = random_closure_lines(20000)
    one, _, n = run_batch(exe, lines, 1)
    cores = os.cpu_count() or 1
    every, _, _ = run_batch(exe, lines, 0)
    _, rss_short, _ = run_batch(exe, random_closure_lines(2000), 0)
    _, rss_long_all, _ = run_batch(exe, lines, 0)
    w("")
    w(f"Force-closure checks through `grasplmi batch FILE --analysis closure` on {n} random 4-contact grasps "
      f"(parsing, solving and printing included): {n / one:,.0f} per second on one core (`--threads 1`), "
      f"{n / every:,.0f} per second on all {cores} cores ({one / every:.2f}x). Peak memory (max RSS): "
      f"{rss_short / 1024:.1f} MB for 2,000 lines, {rss_long_all / 1024:.1f} MB for 20,000.")
    one, many, cores = python_threads()
    w("")
    w(f"Python threads (the GIL is released during solves): 40 min_normal solves of a random 32-contact grasp "
      f"from one thread take {one * 1000:.0f} ms, split over {cores} threads {many * 1000:.0f} ms ({one / many:.2f}x).")
    text = "\n".join(out)
    print(text)
    if opts.write_readme:
        path = os.path.join(ROOT, "docs", "benchmarks.md")
        with open(path) as f:
            readme = f.read()
        if BEGIN not in readme or END not in readme:
            sys.exit(f"docs/benchmarks.md has no {BEGIN} ... {END} section")
        a, b = readme.index(BEGIN) + len(BEGIN), readme.index(END)
        with open(path, "w") as f:
            f.write(readme[:a] + "\n" + text + "\n" + readme[b:])
        print(f"\nwrote the tables into {path}", file=sys.stderr)


if __name__ == "__main__":
    main()
