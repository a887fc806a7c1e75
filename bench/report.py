#!/usr/bin/env python3
"""Runs build/bench_solver and prints its medians as a table, with the ratio
of CSDP's time to grasplmi's on the same problem (same run, same machine) and
the time per contact of the random grasps relative to 16 contacts.

usage: /usr/bin/python3 bench/report.py [BUILD_DIR] [--min-time SECONDS]
"""
import json
import os
import platform
import subprocess
import sys


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    build = args[0] if args else "build"
    min_time = "0.3"
    if "--min-time" in sys.argv:
        min_time = sys.argv[sys.argv.index("--min-time") + 1]
    exe = os.path.join(build, "bench_solver")
    out = subprocess.run([exe, "--benchmark_format=json", "--benchmark_min_time=" + min_time,
                          "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"],
                         capture_output=True, text=True, check=True).stdout
    data = json.loads(out)
    med = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            med[b["run_name"]] = b["real_time"] * {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b["time_unit"]]
    ctx = data["context"]
    print(f"machine: {platform.node()}, {ctx.get('num_cpus')} CPUs at {ctx.get('mhz_per_cpu')} MHz, "
          f"{platform.machine()}; medians of 5 repetitions")
    print()
    print("| problem | grasplmi (us) | CSDP (us) | CSDP / grasplmi |")
    print("|---|---:|---:|---:|")
    for name, t in med.items():
        if not (name.startswith("grasplmi/paper/") or name.startswith("grasplmi/random_min_normal_z")):
            continue
        key = name[len("grasplmi/"):]
        peer = med.get("csdp/" + key)
        if peer:
            print(f"| {key} | {t:.1f} | {peer:.1f} | {peer / t:.1f}x |")
        else:
            print(f"| {key} | {t:.1f} | - | - |")
    print()
    print("| random grasp, x-space (min_normal) | grasplmi (us) | us per contact | per contact / per contact at 16 |")
    print("|---|---:|---:|---:|")
    rows = sorted((int(n.split(":")[-1]), t) for n, t in med.items() if n.startswith("grasplmi/random_min_normal/"))
    base = next((t / k for k, t in rows if k == 16), None)
    for k, t in rows:
        rel = f"{(t / k) / base:.2f}" if base else "-"
        print(f"| {k} contacts | {t:.1f} | {t / k:.2f} | {rel} |")


if __name__ == "__main__":
    main()
