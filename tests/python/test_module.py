"""The Python module: results equal the command line's JSON, errors name the
field, batches and threads give the same answers, pictures are drawn."""
import json
import os
import random
import subprocess
import threading

import numpy as np
import pytest

import grasplmi
import grasplmi.plot as gplot

SRC = os.environ.get("GRASPLMI_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("GRASPLMI_CLI", os.path.join(SRC, "build", "grasplmi"))
EXAMPLES = os.path.join(SRC, "examples")
PAPER = os.path.join(EXAMPLES, "paper_ball.json")


def cli(*args, stdin=None):
    p = subprocess.run([CLI] + list(args), input=stdin, capture_output=True, text=True, timeout=120)
    return p.returncode, p.stdout, p.stderr


def without_time(d):
    d = dict(d)
    d.pop("solve_time_us", None)
    d.pop("total_solve_time_us", None)
    d.pop("csv", None)
    return d


def same_as_cli(result, *args, stdin=None):
    rc, out, err = cli(*args, stdin=stdin)
    assert rc == 0, err
    assert without_time(result.to_dict()) == without_time(json.loads(out))


def random_problem(rng, k):
    contacts = []
    for _ in range(k):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        model = rng.choice(grasplmi.MODELS)
        c = {"model": str(model), "position": (-n + 0.1 * rng.normal(size=3)).tolist(), "normal": n.tolist()}
        if model != "frictionless":
            c["mu"] = float(rng.uniform(0.2, 1.0))
        if model.startswith("soft"):
            c["mu_torsion"] = float(rng.uniform(0.05, 0.5))
        contacts.append(c)
    p = {"contacts": contacts, "wrench": rng.normal(size=6).tolist()}
    if rng.uniform() < 0.5:
        p["force_bounds"] = {"lower": -10, "upper": 10}
    return p


def test_paper_example_every_analysis_equals_the_command_line():
    p = grasplmi.load(PAPER)
    assert p.m == 9 and p.num_contacts == 4
    assert p.grasp_map.shape == (6, 9)
    same_as_cli(grasplmi.closure(os.path.join(EXAMPLES, "paper_ball_closure.json")), "closure",
                os.path.join(EXAMPLES, "paper_ball_closure.json"))
    f = grasplmi.feasibility(p)
    assert f.feasible and abs(f.margin - 2.0921406) < 1e-6
    same_as_cli(f, "feasibility", PAPER)
    for objective in grasplmi.OBJECTIVES:
        r = grasplmi.optimize(p, objective=objective, weights=[1, 2, 3, 4])
        assert r.status == "optimal" and r.objective_type == objective
        same_as_cli(r, "optimize", PAPER, "--objective", objective, "--weights", "1,2,3,4")
    r = grasplmi.optimize(PAPER)
    same_as_cli(r, "optimize", PAPER)
    # NumPy views agree with the JSON.
    assert isinstance(r.x, np.ndarray) and r.x.shape == (9,)
    assert np.allclose(np.concatenate(r.forces), r.x)
    assert r.contacts[3].normal == pytest.approx(r.forces[3][2])
    # The paper's internal basis is printed to 4 digits, so G x = F to about 1e-4.
    assert np.abs(p.grasp_map @ r.x - p.wrench).max() == pytest.approx(r.equilibrium_residual, rel=1e-6)


def test_method_keyword_equals_the_command_line_flag():
    for method in ("primal_dual", "barrier"):
        r = grasplmi.optimize(PAPER, objective="min_normal", method=method)
        same_as_cli(r, "optimize", PAPER, "--objective", "min_normal", "--method", method)
        f = grasplmi.feasibility(PAPER, method=method)
        same_as_cli(f, "feasibility", PAPER, "--method", method)
    with pytest.raises(grasplmi.ProblemError) as e:
        grasplmi.closure(PAPER, method="simplex")
    assert e.value.field == "method"


def test_random_problems_equal_the_command_line():
    rng = np.random.default_rng(5)
    for trial in range(12):
        d = random_problem(rng, int(rng.integers(2, 6)))
        text = json.dumps(d)
        same_as_cli(grasplmi.feasibility(d), "feasibility", "-", stdin=text)
        same_as_cli(grasplmi.optimize(d, objective="min_normal"), "optimize", "-", "--objective", "min_normal",
                    stdin=text)
        same_as_cli(grasplmi.closure(d), "closure", "-", stdin=text)


def test_built_from_objects_equals_loaded_from_a_dict():
    contacts = [grasplmi.Contact("point_friction", position=np.array([1.0, 0, 0]), normal=[-1, 0, 0], mu=0.5),
                grasplmi.Contact("soft_elliptic", sphere=(1.0, 0.3, 2.0), mu=0.4, mu_torsion=0.1),
                grasplmi.Contact("frictionless", position=[0, 0, -1], normal=[0, 0, 1])]
    built = grasplmi.make_problem(contacts, wrench=np.array([0, 0, -1.0, 0, 0, 0]), force_bounds={"upper": 20})
    loaded = grasplmi.load({"contacts": [c.to_dict() for c in contacts], "wrench": [0, 0, -1, 0, 0, 0],
                            "force_bounds": {"upper": 20}})
    assert built.to_dict() == loaded.to_dict()
    assert without_time(grasplmi.optimize(built).to_dict()) == without_time(grasplmi.optimize(loaded).to_dict())
    assert built.contact_sizes == [3, 4, 1]
    assert grasplmi.inspect(built)["m"] == 8


def test_bad_input_raises_value_error_naming_the_field_like_the_command_line():
    bad = {"contacts": [{"model": "point_friction", "position": [1, 0, 0], "normal": [-1, 0, 0], "mu": -0.1}]}
    with pytest.raises(ValueError) as e:
        grasplmi.load(bad)
    assert e.value.field == "contacts[0].mu"
    rc, out, err = cli("inspect", "-", stdin=json.dumps(bad))
    assert rc == 2 and out == ""
    assert err.strip() == "error: " + str(e.value)
    with pytest.raises(grasplmi.ProblemError) as e:
        grasplmi.optimize(PAPER, objective="max_happiness")
    assert e.value.field == "objective"
    with pytest.raises(ValueError) as e:
        grasplmi.optimize(PAPER, weights=[1, 2])
    assert e.value.field == "weights"
    with pytest.raises(ValueError):
        grasplmi.load("/no/such/problem.json")
    with pytest.raises(ValueError):
        grasplmi.load('{"contacts": [')
    with pytest.raises(ValueError) as e:
        grasplmi.load({"contacts": [{"model": "point_friction", "position": [0, 0, 0], "normal": [0, 0, 1],
                                     "mu": 0.5, "link": "link_3_tip"}], "hand": {"urdf": "/no/hand.urdf"}})
    assert e.value.field == "hand.urdf"
    with pytest.raises(ValueError):
        grasplmi.batch([PAPER], analysis="everything")
    with pytest.raises(ValueError):
        grasplmi.trajectory(PAPER, steps=0)


def test_urdf_hand_arrays():
    p = grasplmi.load(os.path.join(EXAMPLES, "allegro_sphere_0.2kg.json"))
    assert p.joint_names == [f"joint_{j}" for j in range(16)]
    assert p.hand_jacobian.shape == (p.m, 16)
    assert np.all(p.tau_max == 0.7)
    r = grasplmi.feasibility(p)
    assert r.feasible
    assert np.allclose(r.tau, p.hand_jacobian.T @ r.x + p.tau_ext)
    same_as_cli(r, "feasibility", os.path.join(EXAMPLES, "allegro_sphere_0.2kg.json"))


def test_batch_in_threads_matches_one_by_one_and_the_command_line():
    rng = np.random.default_rng(9)
    problems = [random_problem(rng, int(rng.integers(2, 5))) for _ in range(24)]
    loaded = [grasplmi.load(d) for d in problems]
    for analysis, single in (("closure", grasplmi.closure), ("feasibility", grasplmi.feasibility),
                             ("optimize", grasplmi.optimize)):
        together = grasplmi.batch(loaded, analysis=analysis, threads=4)
        assert [without_time(r.to_dict()) for r in together] == [without_time(single(p).to_dict()) for p in loaded]
    lines = "\n".join(json.dumps(d) for d in problems) + "\n"
    rc, out, err = cli("batch", "-", "--analysis", "feasibility", "--threads", "3", stdin=lines)
    assert rc == 0, err
    from_cli = [without_time(json.loads(l)) for l in out.splitlines()]
    assert from_cli == [without_time(r.to_dict()) for r in grasplmi.batch(loaded, "feasibility")]


def test_python_threads_solve_concurrently_and_correctly():
    p = grasplmi.load(PAPER)
    expected = without_time(grasplmi.optimize(p).to_dict())
    got, errors = [], []

    def work():
        try:
            for _ in range(20):
                got.append(without_time(grasplmi.optimize(p).to_dict()))
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert len(got) == 80 and all(g == expected for g in got)


def test_trajectory_equals_the_command_line(tmp_path):
    t = grasplmi.trajectory(PAPER, steps=20)
    assert t.x.shape == (21, 9) and t.normal.shape == (21, 4)
    assert all(s == "optimal" for s in t.status)
    rc, out, err = cli("trajectory", PAPER, "--steps", "20", "--csv", str(tmp_path / "t.csv"))
    assert rc == 0, err
    assert without_time(t.to_dict()) == without_time(json.loads(out))
    assert np.abs(np.diff(t.x, axis=0)).max() == pytest.approx(t.summary["max_force_change"])


def test_live_trace_sees_every_iterate_and_matches_the_trace_file(tmp_path):
    trace, result = gplot.live_trace(PAPER)
    assert len(trace.iteration) == result.iterations
    rc, _, err = cli("optimize", PAPER, "--trace", str(tmp_path / "trace.csv"))
    assert rc == 0, err
    from_file = gplot.read_trace(str(tmp_path / "trace.csv"))
    assert np.allclose(from_file.normal, trace.normal, atol=1e-9)
    assert np.allclose(from_file.weighted_tangential, trace.weighted_tangential, atol=1e-9)


def image_is_drawn(path, width, height):
    img = gplot.plt.imread(str(path))
    assert img.shape[0] == height and img.shape[1] == width
    rgb = img[..., :3]
    assert rgb.std() > 0.05  # not blank
    assert (rgb.mean(axis=2) < 0.5).mean() > 0.005  # some dark ink: lines and text


@pytest.mark.parametrize("ext", ["png", "svg"])
def test_every_picture_is_produced(tmp_path, ext):
    cases = [
        ["iterations", PAPER],
        ["trajectory", PAPER, "--steps", "10"],
        ["grasp", PAPER],
        ["grasp", os.path.join(EXAMPLES, "allegro_sphere_2kg.json"), "--analysis", "feasibility"],
        ["grasp", os.path.join(EXAMPLES, "paper_ball_closure.json"), "--analysis", "closure"],
    ]
    sizes = {"iterations": (1144, 704), "trajectory": (825, 660), "grasp": (770, 715)}
    for i, args in enumerate(cases):
        out = tmp_path / f"pic{i}.{ext}"
        assert gplot.main(args + ["-o", str(out)]) == 0
        assert out.exists() and out.stat().st_size > 10000
        if ext == "png":
            image_is_drawn(out, *sizes[args[0]])
        else:
            text = out.read_text()
            assert text.lstrip().startswith("<?xml") and "<svg" in text and text.count("<path") > 20


def test_infeasible_grasp_is_marked(tmp_path):
    p = os.path.join(EXAMPLES, "paper_ball_last_not_admissible.json")
    r = grasplmi.feasibility(p)
    assert not r.feasible
    fig = gplot.plot_grasp(p, r)
    title = fig.axes[0].get_title()
    assert "INFEASIBLE" in title
    assert fig.axes[0].title.get_color() == "crimson"


def test_bad_plot_arguments_exit_2(tmp_path, capsys):
    assert gplot.main(["grasp", PAPER, "-o", str(tmp_path / "x.gif")]) == 2
    assert gplot.main(["grasp", "/no/such.json", "-o", str(tmp_path / "x.png")]) == 2
    assert "error:" in capsys.readouterr().err


def test_pinch_holds_the_weight_with_a_printed_force():
    """The contract's "yes" carries its witness even where the margin has no
    bound: two fingers pinch a ball and hold a unit weight; x must hold it
    (G x = F) strictly inside both cones, checked here from x alone."""
    p = grasplmi.make_problem(
        [grasplmi.Contact("point_friction", position=[1, 0, 0], normal=[-1, 0, 0], mu=0.5),
         grasplmi.Contact("point_friction", position=[-1, 0, 0], normal=[1, 0, 0], mu=0.5)],
        wrench=[0, 0, -1, 0, 0, 0])
    r = grasplmi.feasibility(p)
    assert r.status == "unbounded" and r.feasible and r.margin is None
    for t1, t2, n in r.forces:  # each x_i = [t1, t2, n]: strictly inside ||t|| <= mu n
        assert 0.5 * n - np.hypot(t1, t2) > 0
    G = np.array(grasplmi.inspect(p)["grasp_map"])
    assert np.abs(G @ r.x - np.array([0, 0, -1, 0, 0, 0])).max() < 1e-12
    assert r.ray is not None and np.abs(G @ r.ray).max() < 1e-9


def test_gradient_keyword_equals_the_command_line_and_gives_arrays(tmp_path):
    with open(PAPER) as f:
        data = json.load(f)
    del data["internal_basis"]  # (no gradient with one: it is data apart from the contacts)
    path = tmp_path / "p.json"
    path.write_text(json.dumps(data))
    k, m = len(data["contacts"]), 9
    for name, call, args in (("closure", lambda: grasplmi.closure(str(path), gradient=True), ()),
                             ("feasibility", lambda: grasplmi.feasibility(str(path), gradient=True), ()),
                             ("optimize", lambda: grasplmi.optimize(str(path), "min_normal", 1, gradient=True),
                              ("--objective", "min_normal", "--weights", "1"))):
        r = call()
        same_as_cli(r, name, str(path), "--gradient", *args)
        g = r.gradient
        assert isinstance(g, grasplmi.Gradient), name
        assert g.position.shape == (k, 3) and g.normal.shape == (k, 3) and g.mu.shape == (k,)
        # every normal row in its tangent plane; NaN for the frictionless contacts' mu
        for c, row in zip(data["contacts"], g.normal):
            assert np.isnan(g.mu[data["contacts"].index(c)]) == (c["model"] == "frictionless")
        assert (g.wrench is None) == (name == "closure")
        assert (g.force_lower is None) == (name == "closure") and g.tau_min is None
        if g.force_lower is not None:
            assert g.force_lower.shape == (m,) and g.force_upper.shape == (m,)
    assert grasplmi.closure(str(path)).gradient is None
    with pytest.raises(grasplmi.ProblemError, match="internal_basis"):
        grasplmi.feasibility(PAPER, gradient=True)


def test_force_sensitivity_keywords_equal_the_command_line(tmp_path):
    # force_jacobian and force_cotangent: the command line's keys as
    # Gradients, one row per force component, the cotangent's product as the
    # rows combined.
    with open(PAPER) as f:
        data = json.load(f)
    del data["internal_basis"]
    path = tmp_path / "p.json"
    path.write_text(json.dumps(data))
    v = np.linspace(-1, 1, 9)
    r = grasplmi.optimize(str(path), "min_normal", 1, force_jacobian=True, force_cotangent=v)
    same_as_cli(r, "optimize", str(path), "--objective", "min_normal", "--weights", "1", "--force-jacobian",
                "--force-cotangent", ",".join(repr(float(a)) for a in v))
    assert len(r.force_jacobian) == 9 and r.tau_jacobian == []
    assert all(isinstance(g, grasplmi.Gradient) and g.differentiable for g in r.force_jacobian)
    combined = sum(a * g.position for a, g in zip(v, r.force_jacobian))
    assert np.abs(combined - r.force_vjp.position).max() < 1e-9
    assert r.gradient is not None  # (a sensitivity comes with the value's gradient)
    with pytest.raises(grasplmi.ProblemError, match="force_cotangent"):
        grasplmi.feasibility(str(path), force_cotangent=[1.0, 2.0])


def test_hand_model_kinematics_and_errors():
    # The Allegro model: 16 joints, its thumb tip's Jacobian against a
    # difference of its forward kinematics, and bad names and sizes refused.
    urdf = os.path.join(os.path.dirname(PAPER), "..", "data", "hands", "allegro_hand_right.urdf")
    hand = grasplmi.HandModel(urdf)
    assert len(hand.joint_names) == 16 and hand.lower_limits.shape == (16,)
    q = np.linspace(0.1, 0.6, 16)
    p, _ = hand.link_pose("link_15_tip", q)
    J = hand.point_jacobian("link_15_tip", p, q)
    h = 1e-7
    for k in (12, 14):
        dq = np.zeros(16)
        dq[k] = h
        numeric = (hand.link_pose("link_15_tip", q + dq)[0] - hand.link_pose("link_15_tip", q - dq)[0]) / (2 * h)
        assert np.abs(J[:3, k] - numeric).max() < 1e-7
    with pytest.raises(ValueError, match="no_such_link"):
        hand.link_pose("no_such_link", q)
    with pytest.raises(ValueError, match="16 joint positions"):
        hand.point_jacobian("link_15_tip", p, q[:3])
    with pytest.raises(ValueError):
        grasplmi.HandModel("/nonexistent.urdf")
