"""Pictures of grasps and their forces (matplotlib).

The paper's Figs. 1-5 (per contact, the normal force and the weighted
tangential norm against the interior-point iteration), its Fig. 6 (the optimal
forces along the trajectory), and a 3-D view of a grasp. From the shell::

    python3 -m grasplmi.plot iterations PROBLEM [--trace FILE.csv] [--objective T] -o fig.png
    python3 -m grasplmi.plot trajectory PROBLEM [--steps N] -o fig6.svg
    python3 -m grasplmi.plot grasp PROBLEM [--analysis optimize|feasibility|closure] -o grasp.png

The output format follows the file name (.png or .svg).
"""
from __future__ import annotations

import argparse
import csv
import itertools
import sys
import textwrap
from typing import Optional, Sequence

import matplotlib

matplotlib.use("Agg")  # files only; no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import grasplmi  # noqa: E402

__all__ = ["IterationTrace", "read_trace", "live_trace", "plot_iterations", "plot_trajectory", "plot_grasp", "main"]


class IterationTrace:
    """Every interior-point iterate: ``iteration`` and ``phase1`` per row,
    ``normal`` and ``weighted_tangential`` (rows x contacts), ``objective``, ``gap``."""

    def __init__(self, iteration, phase1, normal, weighted_tangential, objective, gap):
        self.iteration = np.asarray(iteration, dtype=int)
        self.phase1 = np.asarray(phase1, dtype=bool)
        self.normal = np.asarray(normal, dtype=float)
        self.weighted_tangential = np.asarray(weighted_tangential, dtype=float)
        self.objective = np.asarray(objective, dtype=float)
        self.gap = np.asarray(gap, dtype=float)


def read_trace(path: str) -> IterationTrace:
    """A ``--trace`` CSV of the command line."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise grasplmi.ProblemError(f"{path}: no iterates in the trace", "--trace")
    k = sum(1 for key in rows[0] if key.startswith("normal_"))
    num = lambda v: float(v) if v not in ("", None) else np.nan  # noqa: E731
    return IterationTrace([int(r["iteration"]) for r in rows], [r["phase"] == "feasibility" for r in rows],
                          [[num(r[f"normal_{i + 1}"]) for i in range(k)] for r in rows],
                          [[num(r[f"weighted_tangential_{i + 1}"]) for i in range(k)] for r in rows],
                          [num(r["objective"]) for r in rows], [num(r["gap"]) for r in rows])


def _contact_rows(problem: "grasplmi.Problem", x: np.ndarray):
    normal, _, _, weighted, _ = grasplmi._core.contact_forces(problem._core, np.asarray(x, dtype=float))
    return normal, weighted


def live_trace(problem, analysis: str = "optimize", objective: Optional[str] = None, weights=None):
    """Solves and records every iterate; returns (trace, result)."""
    p = grasplmi.load(problem)
    rows = []

    def record(iteration, phase1, x, obj, gap):
        n, w = _contact_rows(p, np.array(x))
        rows.append((iteration, phase1, n, w, obj, gap))

    if analysis == "optimize":
        result = grasplmi.optimize(p, objective, weights, trace=record)
    elif analysis == "feasibility":
        result = grasplmi.feasibility(p, trace=record)
    elif analysis == "closure":
        result = grasplmi.closure(p, trace=record)
    else:
        raise grasplmi.ProblemError(f"expected optimize, feasibility or closure, got {analysis!r}", "analysis")
    cols = list(zip(*rows)) if rows else [[]] * 6
    return IterationTrace(*cols), result


def _normal_bounds(problem: "grasplmi.Problem"):
    """Per contact, the force bounds on its normal component (or None)."""
    d = problem.to_dict().get("force_bounds")
    if not d:
        return [None] * problem.num_contacts
    out, at = [], 0
    for model, size in zip(problem.contact_models, problem.contact_sizes):
        j = at + (0 if model == "frictionless" else 2)
        out.append((d["lower"][j], d["upper"][j]))
        at += size
    return out


def plot_iterations(trace: IterationTrace, problem=None, title: str = "", path: Optional[str] = None):
    """The paper's Figs. 1-5: per contact, ``n_i`` and ``||x_it||_w`` against
    the iteration; the cone is ``||x_it||_w <= n_i``; force bounds on the
    normal force are drawn as dotted lines; Phase I is shaded."""
    k = trace.normal.shape[1] if trace.normal.ndim == 2 else 0
    cols = min(k, 2) or 1
    rows = max(1, (k + cols - 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 3.2 * rows), squeeze=False, sharex=True)
    bounds = _normal_bounds(grasplmi.load(problem)) if problem is not None else [None] * k
    phase1_end = trace.iteration[trace.phase1].max() if trace.phase1.any() else None
    for i in range(rows * cols):
        ax = axes[i // cols][i % cols]
        if i >= k:
            ax.axis("off")
            continue
        ax.plot(trace.iteration, trace.normal[:, i], "-", color="tab:blue", label="normal force $n_i$")
        ax.plot(trace.iteration, trace.weighted_tangential[:, i], "--", color="tab:orange",
                label=r"weighted tangential $\|x_{it}\|_w$")
        if bounds[i] is not None:
            for b in bounds[i]:
                if b is not None:
                    ax.axhline(b, color="gray", linestyle=":", linewidth=1)
        if phase1_end is not None:
            ax.axvspan(trace.iteration.min(), phase1_end, color="0.92", zorder=0)
        ax.set_title(f"contact {i + 1}")
        ax.set_xlabel("iteration")
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(fontsize=8, loc="best")
    fig.suptitle(title or "forces along the interior-point iterations (Phase I shaded)")
    fig.tight_layout()
    return _finish(fig, path)


def plot_trajectory(traj: "grasplmi.Trajectory", path: Optional[str] = None, title: str = ""):
    """The paper's Fig. 6: the optimal normal and tangential forces of every
    contact along the rotation."""
    k = traj.normal.shape[1]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.5, 6.0), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i in range(k):
        a1.plot(traj.angle_deg, traj.normal[:, i], color=colors[i % len(colors)], label=f"contact {i + 1}")
        a2.plot(traj.angle_deg, traj.tangential[:, i], color=colors[i % len(colors)], label=f"contact {i + 1}")
    a1.set_ylabel("normal force")
    a2.set_ylabel("tangential force")
    a2.set_xlabel("rotation of the object (degrees)")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
    a1.legend(fontsize=8, ncol=min(k, 4))
    s = traj.summary
    change = s["max_force_change"]  # (None where no two consecutive steps have an x)
    largest = f", largest step {change:.3f}" if change is not None else ""
    fig.suptitle(title or f"optimal forces along the motion: {s['steps']} steps, "
                          f"{s['total_solve_time_us'] / 1000:.2f} ms in all{largest}")
    fig.tight_layout()
    return _finish(fig, path)


def _hull_faces(points: np.ndarray):
    """Faces of the convex hull of a few points (every triple whose plane has
    all points on one side); tiny grasps need nothing faster."""
    faces = []
    for a, b, c in itertools.combinations(range(len(points)), 3):
        nrm = np.cross(points[b] - points[a], points[c] - points[a])
        if np.linalg.norm(nrm) < 1e-12:
            continue
        side = (points - points[a]) @ nrm
        if np.all(side <= 1e-9) or np.all(side >= -1e-9):
            faces.append([points[a], points[b], points[c]])
    return faces


def plot_grasp(problem, result: Optional["grasplmi.Result"] = None, path: Optional[str] = None, title: str = ""):
    """A 3-D view: the object (its sphere, or the hull of the contact
    points), each contact's frame, its friction cone to scale (apex at the
    contact, opening away from the object), and the contact force found as
    an arrow ending at the contact. A "no" is marked in red."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    p = grasplmi.load(problem)
    pos, frames = p.positions, p.frames
    span = max(np.ptp(pos, axis=0).max(), p.sphere_radius or 0.0, 1e-3)
    fig = plt.figure(figsize=(7, 6.5))
    ax = fig.add_subplot(111, projection="3d")
    if p.sphere_radius:
        u, v = np.mgrid[0:2 * np.pi:40j, 0:np.pi:20j]
        r = p.sphere_radius
        ax.plot_surface(r * np.cos(u) * np.sin(v), r * np.sin(u) * np.sin(v), r * np.cos(v), color="lightsteelblue",
                        alpha=0.25, linewidth=0)
    elif len(pos) >= 3:
        faces = _hull_faces(pos)
        if faces:
            ax.add_collection3d(Poly3DCollection(faces, facecolor="lightsteelblue", alpha=0.25, edgecolor="gray"))
    height = 0.35 * span
    forces = result.forces if result is not None else [None] * p.num_contacts
    fmax = max([np.linalg.norm(_force_vector(m, f, R)) for m, f, R in zip(p.contact_models, forces, frames)
                if f is not None and np.all(np.isfinite(f))] + [1e-12])
    for i, (model, mu, R, c) in enumerate(zip(p.contact_models, p.mu, frames, pos)):
        t1, t2, n = R[:, 0], R[:, 1], R[:, 2]
        for axis, col in ((t1, "r"), (t2, "g"), (n, "b")):
            ax.quiver(*c, *(0.15 * span * axis), color=col, linewidth=1)
        if model != "frictionless":
            # The cone of admissible force directions, drawn on the finger's side.
            th = np.linspace(0, 2 * np.pi, 32)
            hs = np.linspace(0, height, 2)
            T, H = np.meshgrid(th, hs)
            rim = mu * H
            X = c[0] - H * n[0] + rim * (np.cos(T) * t1[0] + np.sin(T) * t2[0])
            Y = c[1] - H * n[1] + rim * (np.cos(T) * t1[1] + np.sin(T) * t2[1])
            Z = c[2] - H * n[2] + rim * (np.cos(T) * t1[2] + np.sin(T) * t2[2])
            ax.plot_surface(X, Y, Z, color="gold", alpha=0.3, linewidth=0)
        f = forces[i]
        if f is not None and np.all(np.isfinite(f)):
            fv = _force_vector(model, f, R) / fmax * 1.2 * height
            ax.quiver(*(c - fv), *fv, color="crimson", linewidth=2, arrow_length_ratio=0.2)
        ax.text(*(c - 0.25 * span * n), f"{i + 1}", fontsize=10)
    verdict, bad = "", False
    if result is not None:
        if result.force_closure is not None:
            bad = not result.force_closure
            verdict = "force closure" if result.force_closure else "NOT force closure"
        else:
            bad = not result.feasible
            verdict = ("feasible" if result.feasible else "INFEASIBLE") + f" ({result.status})"
    ax.set_title(title or ("\n".join(textwrap.wrap(p.name, 70)[:2]) + ("\n" if verdict else "") + verdict), color="crimson" if bad else "black",
                 fontsize=10)
    lim = np.abs(np.vstack([pos, [[0, 0, 0]]])).max() + height
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_zlim(-lim, lim)
    ax.set_box_aspect((1, 1, 1))
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    return _finish(fig, path)


def _force_vector(model: str, f: np.ndarray, R: np.ndarray) -> np.ndarray:
    """The contact force in the object frame (torsion left out)."""
    if model == "frictionless":
        return R[:, 2] * f[0]
    return R @ f[:3]


def _finish(fig, path: Optional[str]):
    if path:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m grasplmi.plot", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    it = sub.add_parser("iterations", help="Figs. 1-5: forces against the interior-point iteration")
    it.add_argument("problem")
    it.add_argument("--trace", help="a --trace CSV of the command line (default: solve now)")
    it.add_argument("--analysis", default="optimize", choices=["optimize", "feasibility", "closure"])
    it.add_argument("--objective", choices=grasplmi.OBJECTIVES)
    it.add_argument("--weights", help="one number, or one per contact separated by commas")
    tr = sub.add_parser("trajectory", help="Fig. 6: optimal forces along the rotation")
    tr.add_argument("problem")
    tr.add_argument("--steps", type=int, default=100)
    tr.add_argument("--step-deg", type=float, default=1.8)
    tr.add_argument("--objective", choices=grasplmi.OBJECTIVES)
    gr = sub.add_parser("grasp", help="3-D view of the grasp, its cones and its forces")
    gr.add_argument("problem")
    gr.add_argument("--analysis", default="optimize", choices=["optimize", "feasibility", "closure"])
    gr.add_argument("--objective", choices=grasplmi.OBJECTIVES)
    for p in (it, tr, gr):
        p.add_argument("-o", "--output", required=True, help="picture to write (.png or .svg)")
        p.add_argument("--title", default="")
    args = ap.parse_args(argv)
    if not args.output.lower().endswith((".png", ".svg")):
        print(f"error: --output: expected a .png or .svg file name, got '{args.output}'", file=sys.stderr)
        return 2
    try:
        problem = grasplmi.load(args.problem)
        weights = None
        if getattr(args, "weights", None):
            try:
                weights = [float(w) for w in args.weights.split(",")]
            except ValueError:
                raise grasplmi.ProblemError(f"expected numbers separated by commas, got '{args.weights}'", "--weights")
        if args.what == "iterations":
            if args.trace:
                trace = read_trace(args.trace)
            else:
                trace, _ = live_trace(problem, args.analysis, args.objective, weights)
            plot_iterations(trace, problem, args.title, args.output)
        elif args.what == "trajectory":
            traj = grasplmi.trajectory(problem, steps=args.steps, step_deg=args.step_deg, objective=args.objective)
            plot_trajectory(traj, args.output, args.title)
        else:
            if args.analysis == "optimize":
                result = grasplmi.optimize(problem, args.objective)
            elif args.analysis == "feasibility":
                result = grasplmi.feasibility(problem)
            else:
                result = grasplmi.closure(problem)
            plot_grasp(problem, result, args.output, args.title)
    except (grasplmi.ProblemError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
