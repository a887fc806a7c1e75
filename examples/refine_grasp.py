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

Then the same with the Allegro hand's sixteen joint angles (``allegro``):
its four fingertips (collision spheres of 12 mm) touch a sphere of 32.8 mm
(examples/allegro_sphere_0.2kg.json's grasp); each contact is where a tip
touches it, so it moves with the joints through the tips' kinematics
(grasplmi.HandModel):

    p_i = R c_i / |c_i|,  n_i = -c_i / |c_i|,  c_i(q) the tip's centre,

and d margin / d q = sum_i g_p,i . dp_i/dq + g_n,i . dn_i/dq. The step is
taken in the tangent space of the tips' touching conditions |c_i(q)| = R +
r and carried back onto them by Gauss-Newton, within the joints' limits.

    /usr/bin/python3 examples/refine_grasp.py [--steps N] [--picture FILE.png] [--objects sphere,ellipsoid,box,allegro]
"""
import argparse
import json
import math
import os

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


class AllegroOnSphere:
    """The Allegro hand's fingertips on a sphere centred at the origin (the
    object frame of examples/allegro_sphere_0.2kg.json): the coordinates are
    the 16 joint angles."""

    name = "allegro"
    TIPS = ("link_3_tip", "link_7_tip", "link_11_tip", "link_15_tip")
    TIP_RADIUS = 0.012  # the tips' collision spheres in the URDF

    def __init__(self, problem_file=None):
        here = os.path.dirname(os.path.abspath(__file__))
        problem_file = problem_file or os.path.join(here, "allegro_sphere_0.2kg.json")
        with open(problem_file) as f:
            data = json.load(f)
        hand = data["hand"]
        self.hand = grasplmi.HandModel(os.path.join(os.path.dirname(problem_file), hand["urdf"]))
        roll, pitch, yaw = hand["base_pose"]["rpy"]
        rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
        ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0], [-math.sin(pitch), 0, math.cos(pitch)]])
        rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
        self.base_rotation = rz @ ry @ rx
        self.base_position = np.array(hand["base_pose"]["position"], dtype=float)
        self.start = np.array([hand["joint_positions"].get(j, 0.0) for j in self.hand.joint_names])
        self.mu = data["contacts"][0]["mu"]
        tips = self.tip_centres(self.start)[0]
        self.radius = float(np.mean([np.linalg.norm(c) for c in tips])) - self.TIP_RADIUS

    def tip_centres(self, q):
        """The tips' centres (object frame) and their 3 x 16 Jacobians."""
        centres, jacobians = [], []
        for tip in self.TIPS:
            position, _ = self.hand.link_pose(tip, q)
            centres.append(self.base_rotation @ position + self.base_position)
            jacobians.append(self.base_rotation @ self.hand.point_jacobian(tip, position, q)[:3])
        return centres, jacobians

    def contacts(self, q):
        out = []
        for c, J in zip(*self.tip_centres(q)):
            d = np.linalg.norm(c)
            u = c / d
            along = (np.eye(3) - np.outer(u, u)) / d  # d u / d c
            out.append((self.radius * u, -u, self.radius * along @ J, -along @ J))
        return out

    def touching(self, q):
        """The touching conditions' residuals |c_i| - (R + r) and their rows."""
        centres, jacobians = self.tip_centres(q)
        residual = np.array([np.linalg.norm(c) - self.radius - self.TIP_RADIUS for c in centres])
        rows = np.array([c @ J / np.linalg.norm(c) for c, J in zip(centres, jacobians)])
        return residual, rows

    def tangent(self, q, grad):
        _, A = self.touching(q)
        return grad - A.T @ np.linalg.solve(A @ A.T, A @ grad)

    def project_all(self, q):
        """Back onto the touching conditions (least-change Gauss-Newton) and
        into the joints' limits; None where that fails."""
        q = np.clip(q, self.hand.lower_limits, self.hand.upper_limits)
        for _ in range(20):
            residual, A = self.touching(q)
            if np.abs(residual).max() < 1e-12:
                return q
            q = np.clip(q - A.T @ np.linalg.solve(A @ A.T, residual), self.hand.lower_limits, self.hand.upper_limits)
        return None

    def outline(self, ax):
        u, v = np.meshgrid(np.linspace(-math.pi / 2, math.pi / 2, 13), np.linspace(0, 2 * math.pi, 25))
        r = self.radius
        ax.plot_wireframe(r * np.cos(u) * np.cos(v), r * np.cos(u) * np.sin(v), r * np.sin(u), color="0.8",
                          linewidth=0.4)

    def decorate(self, ax, q):
        """The fingers: each one's link frames, palm to tip, as a line."""
        for finger in range(4):
            links = [f"link_{4 * finger + j}" for j in range(4)] + [self.TIPS[finger]]
            points = np.array([self.base_rotation @ self.hand.link_pose(link, q)[0] + self.base_position
                               for link in links])
            ax.plot(*points.T, color="0.35", linewidth=1.5, marker="o", markersize=2)

    def extent(self):
        return np.full(3, 1.2 * self.radius)

    def bounds(self, q):
        """A cube around the sphere and the fingers."""
        points = [self.base_rotation @ self.hand.link_pose(f"link_{j}", q)[0] + self.base_position for j in range(16)]
        points = np.array(points + [np.full(3, -self.radius), np.full(3, self.radius)])
        centre, half = (points.max(0) + points.min(0)) / 2, (points.max(0) - points.min(0)).max() / 2
        return centre - half, centre + half


def contacts_at(obj, coords):
    if hasattr(obj, "contacts"):
        return obj.contacts(coords)
    out = []
    for i, c in enumerate(coords):
        p, n, dp, dn = obj.point_on(obj.faces[i], c) if isinstance(obj, Box) else obj.point(c)
        out.append((p, n, dp, dn))
    return out


def margin_and_gradient(obj, coords):
    """The closure margin at these coordinates and its gradient in them
    (None where the grasp has no margin: rank < 6, or no closure answer)."""
    geometry = contacts_at(obj, coords)
    mu = getattr(obj, "mu", MU)
    problem = {"contacts": [{"model": "point_friction", "position": p.tolist(), "normal": n.tolist(), "mu": mu}
                            for p, n, _, _ in geometry]}
    r = grasplmi.closure(problem, gradient=True)
    if r.margin is None or r.gradient is None:
        return None, None, r
    g = r.gradient
    d = np.array([g.position[i] @ dp + g.normal[i] @ dn for i, (_, _, dp, dn) in enumerate(geometry)])
    if hasattr(obj, "tangent"):  # (joint angles: one gradient over all of them)
        d = obj.tangent(coords, d.sum(axis=0))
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
            moved = coords + alpha * grad / norm
            trial = obj.project_all(moved) if hasattr(obj, "project_all") else np.array([obj.project(c) for c in moved])
            if trial is None:
                alpha /= 2
                continue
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
            if hasattr(obj, "decorate"):
                obj.decorate(ax, coords)
            for p, n, _, _ in contacts_at(obj, coords):
                ax.scatter(*p, color="C3", s=30)
                ax.quiver(*p, *(0.5 * size.max() * n), color="C0", linewidth=1.2)
            lo, hi = obj.bounds(coords) if hasattr(obj, "bounds") else (-size, size)
            ax.set_xlim(lo[0], hi[0])
            ax.set_ylim(lo[1], hi[1])
            ax.set_zlim(lo[2], hi[2])
            ax.set_title(f"{obj.name}, {title}: margin {margins[0 if col == 0 else -1]:.4f}", fontsize=9)
            ax.set_box_aspect(tuple(hi - lo))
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
    parser.add_argument("--objects", default="sphere,ellipsoid,box,allegro", help="a comma-separated subset")
    args = parser.parse_args()
    # Four fingertips bunched on one side: force closure, with little margin.
    starts = {
        "sphere": (Sphere(), [(0.2, 0.0), (-0.3, 0.5), (0.4, 2.0), (-0.1, 2.8)]),
        "ellipsoid": (Ellipsoid(), [(0.3, 0.2), (-0.2, 1.2), (0.1, 2.6), (-0.4, 3.6)]),
        "box": (Box(), [(0.6, 0.5), (-0.5, 0.6), (0.4, -0.6), (-0.6, -0.3)]),
    }
    if "allegro" in args.objects.split(","):
        allegro = AllegroOnSphere()
        starts["allegro"] = (allegro, allegro.start)
    runs = []
    for name in args.objects.split(","):
        if name not in starts:
            parser.error(f"--objects: unknown object {name!r} (sphere, ellipsoid, box, allegro)")
        obj, start = starts[name]
        margins, before, after = refine(obj, start, args.steps)
        print(f"{name}: margin {margins[0]:.6f} -> {margins[-1]:.6f} in {len(margins) - 1} steps")
        runs.append((obj, margins, before, after))
    if args.picture:
        picture(runs, args.picture)
        print(f"wrote {args.picture}")


if __name__ == "__main__":
    main()
