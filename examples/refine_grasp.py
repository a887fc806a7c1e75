#!/usr/bin/env python3
"""Grasp refinement by the exact closure margin's gradient.

Four point-contact fingertips start on an object given by surface
coordinates (a sphere, an ellipsoid, a box) and move by projected gradient
ascent on the closure margin of exact friction cones, until it stops
improving (a step that gains less than 1e-7). The gradient comes from one solve per step (``closure(...,
gradient=True)``: the multipliers give d margin / d position and d margin /
d normal), carried to the surface coordinates by the chain rule:

    d margin / d u = g_p . dp/du + g_n . dn/du

Each step is taken along that gradient with a backtracking step length (a
step is kept only where the margin grows) and projected back onto the
coordinates' ranges. Prints the margin of every step.

    /usr/bin/python3 examples/refine_grasp.py [--steps N] [--picture FILE.png] [--objects sphere,ellipsoid,box]
"""
import argparse
import math

import numpy as np

import grasplmi

MU = 0.5


def unit_sphere(u, v):
    """s = (cos u cos v, cos u sin v, sin u) and its derivatives in (u, v), as columns."""
    s = np.array([math.cos(u) * math.cos(v), math.cos(u) * math.sin(v), math.sin(u)])
    ds = np.array([[-math.sin(u) * math.cos(v), -math.cos(u) * math.sin(v)],
                   [-math.sin(u) * math.sin(v), math.cos(u) * math.cos(v)],
                   [math.cos(u), 0.0]])
    return s, ds


class Ellipsoid:
    """p = (a cos u cos v, b cos u sin v, c sin u); the inward normal along
    -(x / a^2, y / b^2, z / c^2)."""

    name = "ellipsoid"

    def __init__(self, axes=(0.07, 0.04, 0.03)):
        self.axes = np.array(axes, dtype=float)

    def point(self, c):
        s, ds = unit_sphere(*c)
        p, dp = self.axes * s, self.axes[:, None] * ds
        w = -s / self.axes  # (x / a^2 = s / a: the outward normal's direction, negated)
        dw = -ds / self.axes[:, None]
        n = w / np.linalg.norm(w)
        dn = (dw - np.outer(n, n @ dw)) / np.linalg.norm(w)
        return p, n, dp, dn

    def project(self, c):
        return np.array([np.clip(c[0], -1.4, 1.4), c[1]])

    def outline(self, ax):
        u, v = np.meshgrid(np.linspace(-math.pi / 2, math.pi / 2, 13), np.linspace(0, 2 * math.pi, 25))
        a, b, c = self.axes
        ax.plot_wireframe(a * np.cos(u) * np.cos(v), b * np.cos(u) * np.sin(v), c * np.sin(u), color="0.8",
                          linewidth=0.4)

    def extent(self):
        return self.axes


class Sphere(Ellipsoid):
    """The ellipsoid of three equal axes r: the inward normal -p / r."""

    name = "sphere"

    def __init__(self, r=0.05):
        super().__init__((r, r, r))


class Box:
    """A box of half-sizes h; a contact keeps its face (given with it) and
    moves on it by (s, t) in [-1, 1]^2 of the face's half-extents; the
    normal is the face's, inward."""

    name = "box"

    def __init__(self, half=(0.05, 0.035, 0.025), faces=(0, 1, 2, 3)):
        self.h = np.array(half)
        self.faces = faces  # per contact: 0..5 = +x, -x, +y, -y, +z, -z
        self.at = 0

    def face_frame(self, face):
        axis, sign = face // 2, 1.0 if face % 2 == 0 else -1.0
        others = [a for a in range(3) if a != axis]
        return axis, sign, others

    def point_on(self, face, c):
        axis, sign, (a, b) = self.face_frame(face)
        p = np.zeros(3)
        p[axis] = sign * self.h[axis]
        p[a], p[b] = c[0] * self.h[a], c[1] * self.h[b]
        n = np.zeros(3)
        n[axis] = -sign
        dp = np.zeros((3, 2))
        dp[a, 0], dp[b, 1] = self.h[a], self.h[b]
        return p, n, dp, np.zeros((3, 2))

    def project(self, c):
        return np.clip(c, -0.9, 0.9)

    def outline(self, ax):
        for corner in range(8):
            x = np.array([(1 if corner >> k & 1 else -1) * self.h[k] for k in range(3)])
            for k in range(3):
                if not corner >> k & 1:
                    y = x.copy()
                    y[k] = self.h[k]
                    ax.plot(*zip(x, y), color="0.6", linewidth=0.8)

    def extent(self):
        return self.h


def contacts_at(obj, coords):
    out = []
    for i, c in enumerate(coords):
        p, n, dp, dn = obj.point_on(obj.faces[i], c) if isinstance(obj, Box) else obj.point(c)
        out.append((p, n, dp, dn))
    return out


def margin_and_gradient(obj, coords):
    """The closure margin at these coordinates and its gradient in them
    (None where the grasp has no margin: rank < 6, or no closure answer)."""
    geometry = contacts_at(obj, coords)
    problem = {"contacts": [{"model": "point_friction", "position": p.tolist(), "normal": n.tolist(), "mu": MU}
                            for p, n, _, _ in geometry]}
    r = grasplmi.closure(problem, gradient=True)
    if r.margin is None or r.gradient is None:
        return None, None, r
    g = r.gradient
    d = np.array([g.position[i] @ dp + g.normal[i] @ dn for i, (_, _, dp, dn) in enumerate(geometry)])
    return r.margin, d, r


def refine(obj, start, steps=100, report=print):
    """Projected gradient ascent with backtracking; the margins of the
    accepted steps, the coordinates before and after."""
    coords = np.array(start, dtype=float)
    margin, grad, _ = margin_and_gradient(obj, coords)
    if margin is None:
        raise SystemExit(f"{obj.name}: the start grasp has no closure margin")
    margins = [margin]
    report(f"{obj.name} step 0: margin {margin:.6f}")
    alpha = 0.5
    for step in range(1, steps + 1):
        norm = np.linalg.norm(grad)
        if norm < 1e-10:
            break
        improved = False
        while alpha > 1e-6:
            trial = np.array([obj.project(c) for c in coords + alpha * grad / norm])
            m, g, _ = margin_and_gradient(obj, trial)
            if m is not None and m > margin + 1e-9:
                coords, margin, grad, improved = trial, m, g, True
                alpha = min(2 * alpha, 1.0)
                break
            alpha /= 2
        if not improved:
            break
        margins.append(margin)
        report(f"{obj.name} step {step}: margin {margin:.6f}")
        if margins[-1] - margins[-2] < 1e-7:  # (no longer improving)
            break
    return margins, np.array(start, dtype=float), coords


def picture(runs, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 3.6 * len(runs)))
    for row, (obj, margins, before, after) in enumerate(runs):
        for col, (coords, title) in enumerate(((before, "start"), (after, "refined"))):
            ax = fig.add_subplot(len(runs), 3, 3 * row + col + 1, projection="3d")
            obj.outline(ax)
            size = obj.extent()
            for p, n, _, _ in contacts_at(obj, coords):
                ax.scatter(*p, color="C3", s=30)
                ax.quiver(*p, *(0.5 * size.max() * n), color="C0", linewidth=1.2)
            ax.set_xlim(-size[0], size[0])
            ax.set_ylim(-size[1], size[1])
            ax.set_zlim(-size[2], size[2])
            ax.set_title(f"{obj.name}, {title}: margin {margins[0 if col == 0 else -1]:.4f}", fontsize=9)
            ax.set_box_aspect(tuple(size))
            ax.set_axis_off()
        ax = fig.add_subplot(len(runs), 3, 3 * row + 3)
        ax.plot(range(len(margins)), margins, marker=".", color="C2")
        ax.set_xlabel("step")
        ax.set_ylabel("exact closure margin")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=100, help="at most this many accepted steps per object")
    parser.add_argument("--picture", help="draw the grasps before and after and the margins (PNG or SVG)")
    parser.add_argument("--objects", default="sphere,ellipsoid,box", help="a comma-separated subset")
    args = parser.parse_args()
    # Four fingertips bunched on one side: force closure, with little margin.
    starts = {
        "sphere": (Sphere(), [(0.2, 0.0), (-0.3, 0.5), (0.4, 2.0), (-0.1, 2.8)]),
        "ellipsoid": (Ellipsoid(), [(0.3, 0.2), (-0.2, 1.2), (0.1, 2.6), (-0.4, 3.6)]),
        "box": (Box(), [(0.6, 0.5), (-0.5, 0.6), (0.4, -0.6), (-0.6, -0.3)]),
    }
    runs = []
    for name in args.objects.split(","):
        if name not in starts:
            parser.error(f"--objects: unknown object {name!r} (sphere, ellipsoid, box)")
        obj, start = starts[name]
        margins, before, after = refine(obj, start, args.steps)
        print(f"{name}: margin {margins[0]:.6f} -> {margins[-1]:.6f} in {len(margins) - 1} steps")
        runs.append((obj, margins, before, after))
    if args.picture:
        picture(runs, args.picture)
        print(f"wrote {args.picture}")


if __name__ == "__main__":
    main()
