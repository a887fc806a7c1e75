"""examples/refine_grasp.py: its chain rule from the library's gradient to
surface coordinates and to the Allegro hand's joint angles, against central
differences of the margin in them, and its ascent, which must only raise the
margin (the hand's tips touching the sphere throughout)."""
import importlib.util
import os

import numpy as np

SRC = os.environ.get("GRASPLMI_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
spec = importlib.util.spec_from_file_location("refine_grasp", os.path.join(SRC, "examples", "refine_grasp.py"))
refine_grasp = importlib.util.module_from_spec(spec)
spec.loader.exec_module(refine_grasp)

OBJECTS = [
    (refine_grasp.Sphere(), [(0.2, 0.0), (-0.3, 0.5), (0.4, 2.0), (-0.1, 2.8)]),
    (refine_grasp.Ellipsoid(), [(0.3, 0.2), (-0.2, 1.2), (0.1, 2.6), (-0.4, 3.6)]),
    (refine_grasp.Box(), [(0.6, 0.5), (-0.5, 0.6), (0.4, -0.6), (-0.6, -0.3)]),
]


def test_surface_gradient_agrees_with_central_differences():
    h = 1e-6
    for obj, start in OBJECTS:
        coords = np.array(start)
        margin, grad, r = refine_grasp.margin_and_gradient(obj, coords)
        assert r.gradient.differentiable, obj.name
        for i in range(4):
            for a in range(2):
                up, down = coords.copy(), coords.copy()
                up[i, a] += h
                down[i, a] -= h
                numeric = (refine_grasp.margin_and_gradient(obj, up)[0] -
                           refine_grasp.margin_and_gradient(obj, down)[0]) / (2 * h)
                assert abs(grad[i, a] - numeric) <= 1e-5 * abs(numeric) + 1e-7, (obj.name, i, a, grad[i, a], numeric)


def test_ascent_only_raises_the_margin():
    for obj, start in OBJECTS:
        margins, before, after = refine_grasp.refine(obj, start, steps=15, report=lambda line: None)
        assert len(margins) > 3, obj.name
        assert all(b > a for a, b in zip(margins, margins[1:])), obj.name
        assert margins[-1] > 1.1 * margins[0], obj.name
        # (the grasp at the end is the one whose margin is reported)
        assert abs(refine_grasp.margin_and_gradient(obj, after)[0] - margins[-1]) < 1e-9


def test_joint_angle_gradient_agrees_with_central_differences():
    # Along directions in the tangent space of the tips' touching
    # conditions, where the projected gradient is the whole one's.
    hand = refine_grasp.AllegroOnSphere()
    q = hand.start
    margin, grad, r = refine_grasp.margin_and_gradient(hand, q)
    assert r.gradient.differentiable and grad.shape == (16,)
    rng = np.random.default_rng(5)
    h = 1e-6
    for _ in range(6):
        t = hand.tangent(q, rng.normal(size=16))
        t /= np.linalg.norm(t)
        numeric = (refine_grasp.margin_and_gradient(hand, q + h * t)[0] -
                   refine_grasp.margin_and_gradient(hand, q - h * t)[0]) / (2 * h)
        assert abs(grad @ t - numeric) <= 1e-5 * abs(numeric) + 1e-7, (grad @ t, numeric)


def test_joint_angle_ascent_keeps_the_tips_on_the_sphere():
    hand = refine_grasp.AllegroOnSphere()
    margins, before, after = refine_grasp.refine(hand, hand.start, steps=15, report=lambda line: None)
    assert len(margins) > 3 and all(b > a for a, b in zip(margins, margins[1:]))
    assert margins[-1] > 1.2 * margins[0]
    residual, _ = hand.touching(after)
    assert np.abs(residual).max() < 1e-12
    assert np.all(after >= hand.hand.lower_limits) and np.all(after <= hand.hand.upper_limits)
    assert abs(refine_grasp.margin_and_gradient(hand, after)[0] - margins[-1]) < 1e-9
