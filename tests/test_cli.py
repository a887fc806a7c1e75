#!/usr/bin/env python3
"""Command-line tests: every class of bad input the spec lists is refused with
exit status 2, one message naming the field on stderr and nothing on stdout;
`inspect` prints the grasp model with the documented keys and shapes."""
import json
import math
import os
import subprocess
import sys
import unittest

EXE = None
SRC = os.environ.get("GRASPLMI_SOURCE_DIR", os.path.join(os.path.dirname(__file__), ".."))


def run(args, stdin=None):
    p = subprocess.run([EXE] + args, input=stdin, capture_output=True, text=True, timeout=60)
    return p.returncode, p.stdout, p.stderr


def contact(**kw):
    c = {"model": "point_friction", "position": [1, 0, 0], "normal": [-1, 0, 0], "mu": 0.5}
    c.update(kw)
    return c


def problem(**kw):
    p = {"contacts": [contact(), contact(position=[-1, 0, 0], normal=[1, 0, 0])]}
    p.update(kw)
    return p


class BadInput(unittest.TestCase):
    def refused(self, text, field, command="inspect"):
        rc, out, err = run([command, "-"], stdin=text)
        self.assertEqual(rc, 2, err)
        self.assertEqual(out, "")
        lines = [l for l in err.splitlines() if l.startswith("error:")]
        self.assertEqual(len(lines), 1, err)
        self.assertIn(field, lines[0])
        return lines[0]

    def test_malformed_json(self):
        self.refused('{"contacts": [', "malformed JSON")
        self.refused("", "malformed JSON")

    def test_unknown_model(self):
        msg = self.refused(json.dumps(problem(contacts=[contact(model="sticky")])), "contacts[0].model")
        self.assertIn("sticky", msg)

    def test_unknown_objective(self):
        self.refused(json.dumps(problem(objective={"type": "max_grip"})), "objective.type")

    def test_wrong_lengths(self):
        self.refused(json.dumps(problem(wrench=[1, 2, 3])), "wrench")
        self.refused(json.dumps(problem(contacts=[contact(position=[1, 0])])), "contacts[0].position")
        self.refused(json.dumps(problem(force_bounds={"lower": [0] * 5})), "force_bounds.lower")
        self.refused(json.dumps(problem(hand={"jacobian": [[1]] * 5})), "hand.jacobian")
        self.refused(json.dumps(problem(hand={"jacobian": [[1, 0]] * 6, "tau_ext": [0]})), "hand.tau_ext")
        self.refused(json.dumps(problem(admissible_basis=[[1]] * 4)), "admissible_basis")
        self.refused(json.dumps(problem(internal_basis=[[1]] * 7)), "internal_basis")
        self.refused(json.dumps(problem(objective={"type": "min_normal", "weights": [1, 2, 3]})), "objective.weights")

    def test_non_finite_numbers(self):
        # Python writes NaN and Infinity literals, which are not JSON.
        self.refused(json.dumps(problem(wrench=[math.nan, 0, 0, 0, 0, 0])), "malformed JSON")
        self.refused(json.dumps(problem(contacts=[contact(mu=math.inf)])), "malformed JSON")
        self.refused(json.dumps(problem(wrench=[1e999, 0, 0, 0, 0, 0])), "malformed JSON")

    def test_wrong_types(self):
        self.refused(json.dumps(problem(wrench=[1, 2, 3, 4, 5, "6"])), "wrench[5]")
        self.refused(json.dumps(problem(contacts=[contact(mu=None)])), "contacts[0].mu")
        self.refused(json.dumps([1, 2]), "problem")

    def test_zero_normal(self):
        self.refused(json.dumps(problem(contacts=[contact(normal=[0, 0, 0])])), "contacts[0].normal")

    def test_tangent_parallel_to_normal(self):
        self.refused(json.dumps(problem(contacts=[contact(tangent=[2, 0, 0])])), "contacts[0].tangent")

    def test_mu_not_positive(self):
        msg = self.refused(json.dumps(problem(contacts=[contact(), contact(), contact(mu=-0.1)])), "contacts[2].mu")
        self.assertIn("must be > 0 for point_friction, got -0.1", msg)
        self.refused(json.dumps(problem(contacts=[contact(mu=0)])), "contacts[0].mu")
        self.refused(json.dumps(problem(contacts=[contact(model="soft_elliptic", mu_torsion=-1)])), "contacts[0].mu_torsion")
        self.refused(json.dumps(problem(contacts=[contact(model="soft_linear")])), "contacts[0].mu_torsion")

    def test_missing_file_and_usage(self):
        rc, out, err = run(["inspect", "/nonexistent/problem.json"])
        self.assertEqual((rc, out), (2, ""))
        self.assertIn("/nonexistent/problem.json", err)
        rc, out, err = run(["inspect"])
        self.assertEqual((rc, out), (2, ""))
        rc, out, err = run([])
        self.assertEqual((rc, out), (2, ""))

    def test_bad_urdf_hands(self):
        hands = os.path.join(SRC, "data", "hands", "allegro_hand_right.urdf")
        tip = contact(link="link_3_tip")
        self.refused(json.dumps(problem(hand={"urdf": "/no/such/hand.urdf"})), "hand.urdf: no such file")
        bad = os.path.join(os.environ.get("TMPDIR", "/tmp"), "grasplmi_bad_hand.urdf")
        with open(bad, "w") as f:
            f.write("<robot name='x'><link name='a'></robot")
        self.refused(json.dumps(problem(hand={"urdf": bad})), "hand.urdf")
        self.refused(json.dumps(problem(contacts=[tip, contact(link="no_link")], hand={"urdf": hands})),
                     "contacts[1].link")
        self.refused(json.dumps(problem(contacts=[tip], hand={"urdf": hands, "joint_positions": {"joint_x": 0}})),
                     "hand.joint_positions.joint_x")

    def test_unknown_fields_warn_but_work(self):
        rc, out, err = run(["inspect", "-"], stdin=json.dumps(problem(colour="red")))
        self.assertEqual(rc, 0, err)
        self.assertIn("warning: colour: unknown field", err)
        json.loads(out)


class Inspect(unittest.TestCase):
    def test_paper_example(self):
        rc, out, err = run(["inspect", os.path.join(SRC, "examples", "paper_ball.json")])
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        self.assertEqual(r["m"], 9)
        self.assertEqual(r["rank"], 6)
        self.assertEqual(len(r["singular_values"]), 6)
        self.assertEqual([len(row) for row in r["grasp_map"]], [9] * 6)
        self.assertEqual([len(row) for row in r["null_space"]], [3] * 9)
        self.assertEqual([c["size"] for c in r["contacts"]], [1, 1, 4, 3])
        self.assertEqual([c["model"] for c in r["contacts"]],
                         ["frictionless", "frictionless", "soft_elliptic", "point_friction"])
        # G times the null space is zero, and frames are right-handed.
        G, N = r["grasp_map"], r["null_space"]
        for i in range(6):
            for j in range(3):
                self.assertLess(abs(sum(G[i][l] * N[l][j] for l in range(9))), 1e-12)
        for c in r["contacts"]:
            t1, t2, n = c["t1"], c["t2"], c["n"]
            cross = [t1[1] * t2[2] - t1[2] * t2[1], t1[2] * t2[0] - t1[0] * t2[2], t1[0] * t2[1] - t1[1] * t2[0]]
            self.assertLess(max(abs(a - b) for a, b in zip(cross, n)), 1e-12)

    def test_urdf_hand_inspect(self):
        rc, out, err = run(["inspect", os.path.join(EXAMPLES, "allegro_sphere_0.2kg.json")])
        self.assertEqual(rc, 0, err)
        d = json.loads(out)
        self.assertEqual(d["joint_names"], ["joint_%d" % j for j in range(16)])
        self.assertEqual(len(d["hand_jacobian"]), d["m"])
        self.assertTrue(all(len(row) == 16 for row in d["hand_jacobian"]))
        self.assertEqual(d["tau_max"], [0.7] * 16)
        self.assertEqual(d["tau_min"], [-0.7] * 16)
        self.assertGreater(max(abs(t) for t in d["tau_ext"]), 1e-3)  # gravity on the hand's links

    def test_antipodal_rank(self):
        rc, out, err = run(["inspect", "-"], stdin=json.dumps(problem()))
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        self.assertEqual(r["rank"], 5)
        self.assertEqual([len(row) for row in r["null_space"]], [1] * 6)

    def test_help(self):
        for args in (["--help"], ["inspect", "--help"]):
            rc, out, err = run(args)
            self.assertEqual(rc, 0)
            self.assertIn("inspect", out)


CHECK_PY = os.path.join(SRC, "python", "grasplmi", "check.py")  # the product's checkers of the contract: Python ...


def checked(path, result_text, *extra):
    """(exit status, printed faults) of both checkers, which must agree on
    whether the result holds."""
    py = subprocess.run([sys.executable, CHECK_PY, path, "-"] + list(extra), input=result_text,
                        capture_output=True, text=True)
    cpp = subprocess.run([EXE, "check", path, "-"] + list(extra), input=result_text,  # ... and C++
                         capture_output=True, text=True)
    assert (py.returncode == 0) == (cpp.returncode == 0), (py.stdout + py.stderr, cpp.stdout + cpp.stderr)
    return py.returncode, py.stdout + cpp.stdout
EXAMPLES = os.path.join(SRC, "examples")


class Analyses(unittest.TestCase):
    def analyse(self, command, name, *extra):
        path = os.path.join(EXAMPLES, name)
        rc, out, err = run([command, path] + list(extra))
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        weights = list(extra[extra.index("--weights"):][:2]) if "--weights" in extra else []
        rc, faults = checked(path, out, *weights)
        self.assertEqual(rc, 0, faults)
        return r

    def test_paper_feasibility_verdicts(self):
        r = self.analyse("feasibility", "paper_ball.json")
        self.assertTrue(r["feasible"])
        self.assertAlmostEqual(r["margin"], 2.0921406, places=5)
        r = self.analyse("feasibility", "paper_ball_last_not_admissible.json")
        self.assertFalse(r["feasible"])
        self.assertEqual(r["status"], "infeasible")
        self.assertAlmostEqual(r["margin"], -2.2038664, places=5)
        self.assertGreater(r["certificate"]["value"], 0)

    def test_allegro_limits(self):
        light = self.analyse("feasibility", "allegro_sphere_0.2kg.json")
        self.assertTrue(light["feasible"])
        self.assertLessEqual(max(abs(t) for t in light["tau"]), 0.7 + 1e-9)
        heavy = self.analyse("feasibility", "allegro_sphere_2kg.json")
        self.assertFalse(heavy["feasible"])
        self.assertIn("certificate", heavy)
        opt = self.analyse("optimize", "allegro_sphere_0.2kg.json")
        self.assertEqual(opt["status"], "optimal")

    def test_paper_closure(self):
        r = self.analyse("closure", "paper_ball_closure.json")
        self.assertTrue(r["force_closure"])
        self.assertEqual(r["rank"], 6)
        self.assertAlmostEqual(r["margin"], 0.100420, places=5)

    def test_no_closure_certificate(self):
        rc, out, err = run(["closure", "-"], stdin=json.dumps(problem()))
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        self.assertFalse(r["force_closure"])
        self.assertEqual(r["rank"], 5)
        self.assertEqual(len(r["certificate"]["wrench"]), 6)

    def test_optimize_every_objective(self):
        for objective in ["min_normal", "maxdet_cones", "maxdet_all", "min_max_force", "max_margin"]:
            r = self.analyse("optimize", "paper_ball.json", "--objective", objective, "--weights", "0.6")
            self.assertEqual(r["status"], "optimal", objective)
            self.assertTrue(r["feasible"])
            self.assertLess(r["duality_gap"], 1e-8 * (1 + abs(r["objective"])))
            self.assertLess(r["equilibrium_residual"], 1e-3)
        r = self.analyse("optimize", "paper_ball.json", "--objective", "maxdet_cones", "--weights", "10,10,10,10")
        self.assertEqual(r["objective_type"], "maxdet_cones")

    def test_bad_options(self):
        path = os.path.join(EXAMPLES, "paper_ball.json")
        for args in (["--objective", "fastest"], ["--weights", "1,2"], ["--weights", "-1"]):
            rc, out, err = run(["optimize", path] + args)
            self.assertEqual((rc, out), (2, ""), err)
            self.assertIn(args[0], err)

    def test_linearize(self):
        exact = self.analyse("feasibility", "paper_ball.json")
        margins = [self.analyse("feasibility", "paper_ball.json", "--linearize", str(n))["margin"] for n in (4, 8, 32)]
        # Inscribed pyramids: never a larger margin than the exact cones, tighter with more facets.
        self.assertLess(margins[0], margins[1])
        self.assertLess(margins[1], margins[2])
        self.assertLess(margins[2], exact["margin"])
        lp = self.analyse("optimize", "paper_ball.json", "--objective", "min_normal", "--linearize", "8")
        socp = self.analyse("optimize", "paper_ball.json", "--objective", "min_normal")
        self.assertGreaterEqual(lp["objective"], socp["objective"] - 1e-9)
        for bad in ("2", "many"):
            rc, out, err = run(["feasibility", os.path.join(EXAMPLES, "paper_ball.json"), "--linearize", bad])
            self.assertEqual((rc, out), (2, ""), err)
            self.assertIn("--linearize", err)
        # More pyramid rows than 2^18 in all (130 soft_linear contacts at 1,024
        # facets: 266,370) is refused at once, naming linearize, not run for minutes.
        many = {"contacts": [contact(model="soft_linear", mu_torsion=0.2, position=[math.cos(a), math.sin(a), 0],
                                     normal=[-math.cos(a), -math.sin(a), 0]) for a in
                             (2 * math.pi * i / 130 for i in range(130))], "linearize": 1024}
        rc, out, err = run(["feasibility", "-"], stdin=json.dumps(many))
        self.assertEqual((rc, out), (2, ""), err)
        self.assertIn("linearize", err)
        many["linearize"] = 1000  # (260,130 rows: within the limit, and refused by nothing)
        rc, out, err = run(["inspect", "-"], stdin=json.dumps(many))
        self.assertEqual(rc, 0, err)

    def test_methods_agree(self):
        # The primal-dual and barrier methods: the same answers on every
        # analysis and linear objective, the primal-dual one in fewer iterations.
        for args in (["closure", "paper_ball_closure.json"], ["feasibility", "paper_ball.json"],
                     ["optimize", "paper_ball.json", "--objective", "min_normal"],
                     ["optimize", "paper_ball.json", "--objective", "min_max_force"],
                     ["optimize", "paper_ball.json", "--objective", "max_margin"]):
            pd = self.analyse(*args, "--method", "primal_dual")
            bar = self.analyse(*args, "--method", "barrier")
            key = "objective" if args[0] == "optimize" else "margin"
            self.assertEqual(pd["status"], "optimal", args)
            self.assertAlmostEqual(pd[key], bar[key], delta=1e-7 * (1 + abs(bar[key])), msg=args)
            self.assertLess(pd["iterations"], bar["iterations"], args)
        rc, out, err = run(["optimize", os.path.join(EXAMPLES, "paper_ball.json"), "--method", "simplex"])
        self.assertEqual((rc, out), (2, ""), err)
        self.assertIn("--method", err)

    def test_batch_order_errors_and_agreement(self):
        with open(os.path.join(EXAMPLES, "paper_ball.json")) as f:
            paper = json.load(f)
        lines = [json.dumps(paper), "{not json", json.dumps(problem()), "",
                 json.dumps(problem(contacts=[contact(mu=-1)])), json.dumps(paper)]
        rc, out, err = run(["batch", "-", "--analysis", "feasibility", "--threads", "3"], stdin="\n".join(lines) + "\n")
        self.assertEqual(rc, 0, err)
        results = [json.loads(l) for l in out.splitlines()]
        self.assertEqual(len(results), len(lines))
        rc, single, _ = run(["feasibility", "-"], stdin=lines[0])
        strip = lambda d: {k: v for k, v in d.items() if k != "solve_time_us"}
        self.assertEqual(strip(results[0]), strip(json.loads(single)))
        self.assertEqual(strip(results[5]), strip(json.loads(single)))
        self.assertEqual(results[1]["line"], 2)
        self.assertIn("malformed JSON", results[1]["error"])
        self.assertIn("feasible", results[2])
        self.assertEqual(results[3]["line"], 4)
        self.assertEqual(results[4]["line"], 5)
        self.assertIn("contacts[0].mu", results[4]["error"])
        self.assertIn("3 of 6 lines refused", err)
        # Each problem's own objective by default.
        rc, out, _ = run(["batch", "-"], stdin=lines[0] + "\n")
        self.assertEqual(json.loads(out)["objective_type"], "maxdet_all")

    def test_batch_refuses_a_line_of_bad_utf8_and_goes_on(self):
        # nlohmann's message quotes the bytes it last read; the error line
        # must still be JSON, and the lines after it answered.
        good = json.dumps(problem()).encode()
        data = good + b'\n{"name": "\xe9"}\n{"contacts": [\xff]}\n' + good + b"\n"
        p = subprocess.run([EXE, "batch", "-", "--analysis", "closure", "--threads", "2"], input=data,
                           capture_output=True, timeout=60)
        self.assertEqual(p.returncode, 0, p.stderr)
        results = [json.loads(l) for l in p.stdout.decode("utf-8").splitlines()]
        self.assertEqual(len(results), 4)
        self.assertIn("force_closure", results[0])
        self.assertEqual([results[1]["line"], results[2]["line"]], [2, 3])
        self.assertIn("malformed JSON", results[1]["error"])
        self.assertEqual(results[3], results[0] | {"solve_time_us": results[3]["solve_time_us"]})

    def test_long_batch_output_is_whole(self):
        # Reading std::cin flushes a tied std::cout: from the reader thread,
        # that once shredded the output. Every line must be one whole result.
        text = "".join(json.dumps(problem(wrench=[0, 0, 0.01 * (i % 7), 0, 0, 0])) + "\n" for i in range(3000))
        rc, out, err = run(["batch", "-", "--analysis", "feasibility", "--threads", "2"], stdin=text)
        self.assertEqual(rc, 0, err)
        lines = out.split("\n")
        self.assertEqual(lines[-1], "")
        self.assertEqual(len(lines) - 1, 3000)
        for i, l in enumerate(lines[:-1]):
            self.assertIn("feasible", json.loads(l), i)

    def test_closure_gradient(self):
        # The margin's gradient by name and shape, the answer otherwise as
        # without it (and checked), a null for a coefficient the model lacks,
        # and a refusal naming the field where it cannot be given.
        r = self.analyse("closure", "paper_ball_closure.json", "--gradient")
        plain = self.analyse("closure", "paper_ball_closure.json")
        self.assertNotIn("gradient", plain)
        self.assertAlmostEqual(r["margin"], plain["margin"], delta=1e-8)
        g = r["gradient"]
        self.assertEqual(sorted(g), ["differentiable", "mu", "mu_torsion", "normal", "position"])
        k = len(r["contacts"])
        self.assertEqual([len(g["position"]), len(g["normal"]), len(g["mu"]), len(g["mu_torsion"])], [k] * 4)
        with open(os.path.join(EXAMPLES, "paper_ball_closure.json")) as f:
            models = [c["model"] for c in json.load(f)["contacts"]]
        for model, mu, mu_t in zip(models, g["mu"], g["mu_torsion"]):
            self.assertEqual(mu is None, model == "frictionless", model)
            self.assertEqual(mu_t is None, model not in ("soft_elliptic", "soft_linear"), model)
        rc, out, err = run(["closure", os.path.join(EXAMPLES, "paper_ball_closure.json"), "--gradient", "--linearize", "8"])
        self.assertEqual(rc, 2)
        self.assertEqual(out, "")
        self.assertIn("linearize", err)

    def test_feasibility_and_optimize_gradient(self):
        # The value's gradient in the data of the problem file: named keys,
        # the answer as without it, and one entry against a central
        # difference through the command line itself.
        import tempfile
        with open(os.path.join(EXAMPLES, "paper_ball.json")) as f:
            base = json.load(f)
        del base["internal_basis"]
        with tempfile.TemporaryDirectory() as tmp:
            def value(command, key, wrench, *extra):
                data = dict(base, wrench=wrench)
                path = os.path.join(tmp, "p.json")
                with open(path, "w") as f:
                    json.dump(data, f)
                rc, out, err = run([command, path] + list(extra))
                self.assertEqual(rc, 0, err)
                weights = list(extra[extra.index("--weights"):][:2]) if "--weights" in extra else []
                rc, faults = checked(path, out, *weights)
                self.assertEqual(rc, 0, faults)
                r = json.loads(out)
                return r[key], r
            for command, key, extra in (("feasibility", "margin", ()),
                                        ("optimize", "objective", ("--objective", "min_normal", "--weights", "1"))):
                v, r = value(command, key, base["wrench"], "--gradient", *extra)
                plain, _ = value(command, key, base["wrench"], *extra)
                self.assertAlmostEqual(v, plain, delta=1e-7)
                g = r["gradient"]
                self.assertEqual(sorted(g), ["differentiable", "force_bounds", "mu", "mu_torsion", "normal", "position",
                                             "wrench"], command)
                self.assertEqual(len(g["wrench"]), 6)
                self.assertEqual([len(g["force_bounds"]["lower"]), len(g["force_bounds"]["upper"])], [9, 9])
                h = 1e-5
                up, down = list(base["wrench"]), list(base["wrench"])
                up[2] += h
                down[2] -= h
                numeric = (value(command, key, up, *extra)[0] - value(command, key, down, *extra)[0]) / (2 * h)
                self.assertTrue(g["differentiable"], command)
                self.assertAlmostEqual(g["wrench"][2], numeric, delta=1e-5 * abs(numeric) + 1e-6)

    def test_force_jacobian_and_cotangent(self):
        # The force's sensitivity: m rows of the value's keys, a cotangent's
        # product as those rows combined, the answer still checking out, one
        # column against a central difference of x through the command line
        # itself, and a cotangent of the wrong size refused by name.
        import tempfile
        with open(os.path.join(EXAMPLES, "paper_ball.json")) as f:
            base = json.load(f)
        del base["internal_basis"]
        with tempfile.TemporaryDirectory() as tmp:
            def answer(wrench, *extra):
                path = os.path.join(tmp, "p.json")
                with open(path, "w") as f:
                    json.dump(dict(base, wrench=wrench), f)
                rc, out, err = run(["optimize", path, "--objective", "min_normal", "--weights", "1"] + list(extra))
                self.assertEqual(rc, 0, err)
                rc, faults = checked(path, out, "--weights", "1")
                self.assertEqual(rc, 0, faults)
                return json.loads(out)
            v = [0.5, -1, 0, 2, 0, 0, 1, 0, -0.5]
            r = answer(base["wrench"], "--force-jacobian", "--force-cotangent", ",".join(map(str, v)))
            rows = r["force_jacobian"]
            self.assertEqual(len(rows), 9)
            self.assertEqual(sorted(rows[0]), sorted(r["gradient"]))
            self.assertTrue(r["force_vjp"]["differentiable"])
            for a in range(6):
                combined = sum(vi * row["wrench"][a] for vi, row in zip(v, rows))
                self.assertAlmostEqual(r["force_vjp"]["wrench"][a], combined, delta=1e-9)
            # (a solve to 1e-13 still leaves x* 1e-9 loose where only the cones'
            # curvature pins it: steps of 1e-2, whose truncation is 1e-6 here)
            h = 1e-2
            up, down = list(base["wrench"]), list(base["wrench"])
            up[2] += h
            down[2] -= h
            x_up, x_down = answer(up, "--gradient")["x"], answer(down, "--gradient")["x"]
            for i in range(9):
                numeric = (x_up[i] - x_down[i]) / (2 * h)
                self.assertAlmostEqual(rows[i]["wrench"][2], numeric, delta=1e-4 * abs(numeric) + 1e-5)
            rc, out, err = run(["optimize", os.path.join(tmp, "p.json"), "--force-cotangent", "1,2"])
            self.assertEqual(rc, 2)
            self.assertIn("force_cotangent", err)
            rc, out, err = run(["optimize", os.path.join(tmp, "p.json"), "--force-cotangent", ""])
            self.assertEqual(rc, 2)  # (given empty: not silently left out)
            self.assertIn("--force-cotangent", err)

    def test_checkers_take_the_pyramids_of_a_linearized_answer(self):
        # An answer of --linearize N holds for the pyramids: both checkers
        # take them with --linearize N (or the file's "linearize"), where the
        # exact cones' log dets and margins would refute it, and still refute
        # a figure that is not x's.
        import tempfile
        with open(os.path.join(EXAMPLES, "paper_ball.json")) as f:
            base = json.load(f)
        del base["internal_basis"]
        base["contacts"][3].update(model="soft_linear", mu_torsion=0.5)  # (every model)
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "p.json")
            with open(path, "w") as f:
                json.dump(base, f)
            for extra in (("feasibility",), ("optimize", "--objective", "maxdet_all"),
                          ("optimize", "--objective", "max_margin"), ("closure",)):
                rc, out, err = run(list(extra[:1]) + [path, "--linearize", "6"] + list(extra[1:]))
                self.assertEqual(rc, 0, err)
                rc, faults = checked(path, out, "--linearize", "6")
                self.assertEqual(rc, 0, (extra, faults))
                r = json.loads(out)
                key = "objective" if extra[0] == "optimize" else "margin"
                r[key] += 1e-3
                rc, faults = checked(path, json.dumps(r), "--linearize", "6")
                self.assertEqual(rc, 1, extra)
            # A closure "no" of the pyramids (the exact cones hold this grasp):
            # its wrench is out of reach of every pyramid edge, not of the cones.
            tri = {"contacts": [{"model": "point_friction", "position": [math.cos(a), math.sin(a), 0],
                                 "normal": [-math.cos(a), -math.sin(a), 0.3], "mu": 0.5}
                                for a in (0, 2 * math.pi / 3, 4 * math.pi / 3)]}
            tri_path = os.path.join(tmp, "tri.json")
            with open(tri_path, "w") as f:
                json.dump(tri, f)
            rc, out, err = run(["closure", tri_path, "--linearize", "3"])
            self.assertEqual(rc, 0, err)
            r = json.loads(out)
            self.assertFalse(r["force_closure"])
            rc, faults = checked(tri_path, out, "--linearize", "3")
            self.assertEqual(rc, 0, faults)
            r["certificate"]["wrench"] = [-v for v in r["certificate"]["wrench"]]
            rc, faults = checked(tri_path, json.dumps(r), "--linearize", "3")
            self.assertEqual(rc, 1)
            self.assertTrue(json.loads(run(["closure", tri_path])[1])["force_closure"])
            rc, out, _ = run(["optimize", path, "--linearize", "6", "--objective", "maxdet_all"])
            rc, faults = checked(path, out)  # (the exact cones' log det is another objective)
            self.assertEqual(rc, 1)
            self.assertIn("objective", faults)
            with open(path, "w") as f:
                json.dump(dict(base, linearize=6), f)
            rc, faults = checked(path, out)  # (the file's own "linearize")
            self.assertEqual(rc, 0, faults)

    def test_attack_cases_answer_truly(self):
        # Problems where an attack found answers that were not true: a "yes"
        # whose x left its cones or bounds (forces solved in units far from
        # their size; a solve cut short) and a "no" whose certificate proved
        # nothing (a loose abstol; a solve stopped early). Each answer must
        # now hold for both checkers; where it is a "yes", its x holds every
        # cone and bound to 1e-6 of its own size (not the lever arm's).
        cases = (("attack_scaled_units_witness.json", ["optimize", "--objective", "min_normal", "--method", "primal_dual"]),
                 ("attack_cut_short_breaks_bound.json", ["optimize", "--objective", "min_normal", "--method", "primal_dual"]),
                 ("attack_loose_abstol_no.json", ["feasibility"]),
                 ("attack_inaccurate_no.json", ["feasibility"]),
                 ("attack_inaccurate_no.json", ["optimize", "--objective", "min_max_force"]),
                 ("attack_far_lever_arm.json", ["optimize", "--objective", "maxdet_all"]))
        sys.path.insert(0, os.path.join(SRC, "python", "grasplmi"))
        import check as product_check
        for name, command in cases:
            path = os.path.join(SRC, "tests", "checker", name)
            rc, out, err = run(command[:1] + [path] + command[1:])
            self.assertEqual(rc, 0, err)
            rc, faults = checked(path, out)
            self.assertEqual(rc, 0, (name, command, faults))
            r = json.loads(out)
            if r["feasible"] is True:
                with open(path) as f:
                    problem = json.load(f)
                at = 0
                for c in problem["contacts"]:
                    size = product_check.SIZES[c["model"]]
                    xi = r["x"][at:at + size]
                    self.assertGreaterEqual(product_check.cone_margin(c, xi), -1e-6 * (1 + max(map(abs, xi))), name)
                    at += size
            if r["feasible"] is False:
                self.assertIn("certificate", r, name)
        # The wrong answer the far lever arm once got (x outside three cones by
        # up to 0.55 N, within 1e-7 of x's size times the 1e6 m arm): both
        # checkers now refute it, holding each cone to its own terms.
        path = os.path.join(SRC, "tests", "checker", "attack_far_lever_arm.json")
        with open(os.path.join(SRC, "tests", "checker", "attack_far_lever_arm_wrong_result.json")) as f:
            wrong = f.read()
        rc, faults = checked(path, wrong)
        self.assertEqual(rc, 1)
        self.assertIn("outside its cone", faults)

    def test_trajectory_prints_only_what_it_computed(self):
        # (an attack's finds) Unbounded steps have no objective; a summary
        # figure that no pair of steps gave is null; bad options are refused
        # naming them; the CSV keeps every digit of x.
        import tempfile
        with open(os.path.join(EXAMPLES, "paper_ball_closure.json")) as f:
            base = json.load(f)
        base.pop("force_bounds", None)
        base["wrench"] = [2.1, -0.2, -4.3, 0.4, -1.5, 0.6]
        with tempfile.TemporaryDirectory() as tmp:
            path, csv = os.path.join(tmp, "p.json"), os.path.join(tmp, "t.csv")
            with open(path, "w") as f:
                json.dump(dict(base, objective={"type": "max_margin"}), f)
            rc, out, err = run(["trajectory", path, "--steps", "2", "--csv", csv])
            self.assertEqual(rc, 0, err)
            with open(csv) as f:
                rows = [line.rstrip("\n").split(",") for line in f][1:]
            self.assertEqual([r[2] for r in rows], ["unbounded"] * 3)
            self.assertEqual([r[-3] for r in rows], [""] * 3)  # (the objective column: -inf, not a number)
            with open(path, "w") as f:
                json.dump(dict(base, force_bounds={"lower": -3, "upper": 3}), f)
            rc, out, err = run(["trajectory", path, "--steps", "2", "--objective", "min_normal", "--csv", csv])
            self.assertEqual(rc, 0, err)
            summary = json.loads(out)
            self.assertEqual(summary["failed_steps"], 3)
            self.assertIsNone(summary["max_force_change"])
            self.assertEqual(summary["friction_turn_deg"], [None] * 4)
            refused = os.path.join(tmp, "refused.csv")
            for bad, field in ((["--step-deg", "nan"], "--step-deg"), (["--steps", "2147483647"], "--steps"),
                               (["--increments", "nan,0,0,0,0,0,0,0"], "--increments"),
                               (["--increments", ""], "--increments"),
                               (["--weights", "1,2"], "weights")):
                rc, out, err = run(["trajectory", os.path.join(EXAMPLES, "paper_ball.json"), "--csv", refused] + bad)
                self.assertEqual(rc, 2, (bad, err))
                self.assertIn(field, err)
                self.assertFalse(os.path.exists(refused), bad)  # (a refused run writes no CSV)
            rc, out, err = run(["trajectory", os.path.join(EXAMPLES, "paper_ball.json"), "--steps", "1", "--csv", csv])
            self.assertEqual(rc, 0, err)
            summary = json.loads(out)
            self.assertIsNone(summary["friction_turn_deg"][0])  # (frictionless: no friction to turn)
            with open(csv) as f:
                first = f.readlines()[1].split(",")
            digits = [len(v.replace("-", "").replace(".", "").lstrip("0").split("e")[0]) for v in first[3:12]]
            self.assertGreater(max(digits), 12)  # (x with every digit, not 6 decimals)

    def test_batch_answers_each_line_as_it_comes(self):
        # A planner that writes one problem and waits must get its answer
        # before it closes the input, on one worker (which reads, solves and
        # writes in turn) and on several; also where it has already written
        # part of the next line, so that the reader waits mid-line.
        with open(os.path.join(EXAMPLES, "paper_ball.json")) as f:
            line = json.dumps(json.load(f)) + "\n"
        half = len(line) // 2
        for threads in ("1", "2"):
            p = subprocess.Popen([EXE, "batch", "-", "--analysis", "closure", "--threads", threads],
                                 stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            try:
                for _ in range(3):
                    p.stdin.write(line)
                    p.stdin.flush()
                    self.assertIn("force_closure", json.loads(p.stdout.readline()), threads)
                p.stdin.write(line + line[:half])
                p.stdin.flush()
                self.assertIn("force_closure", json.loads(p.stdout.readline()), threads)
                p.stdin.write(line[half:])
                p.stdin.flush()
                self.assertIn("force_closure", json.loads(p.stdout.readline()), threads)
            finally:
                p.stdin.close()
                p.wait(timeout=30)
            self.assertEqual(p.returncode, 0)
            self.assertEqual(p.stdout.read(), "", threads)

    def test_trace_has_every_iterate(self):
        trace = os.path.join(os.environ.get("TMPDIR", "/tmp"), "grasplmi_trace_%d.csv" % os.getpid())
        r = self.analyse("optimize", "paper_ball.json", "--objective", "maxdet_cones", "--trace", trace)
        with open(trace) as f:
            lines = f.read().splitlines()
        os.unlink(trace)
        self.assertEqual(len(lines) - 1, r["iterations"])
        header = lines[0].split(",")
        self.assertIn("normal_4", header)
        self.assertIn("weighted_tangential_3", header)
        self.assertTrue(any(",feasibility," in l for l in lines[1:]))
        self.assertTrue(any(",optimization," in l for l in lines[1:]))

    def test_trajectory(self):
        csv = os.path.join(os.environ.get("TMPDIR", "/tmp"), "grasplmi_traj_%d.csv" % os.getpid())
        rc, out, err = run(["trajectory", os.path.join(EXAMPLES, "paper_ball.json"), "--csv", csv])
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        with open(csv) as f:
            rows = f.read().splitlines()
        os.unlink(csv)
        self.assertEqual(len(rows), 1 + 101)
        self.assertEqual(r["failed_steps"], 0)
        # Smooth: no force component jumps by more than 0.1 between steps.
        self.assertLess(r["max_force_change"], 0.1)
        # The set-up the README documents turns contact 4 a long way, as the paper's does.
        self.assertGreater(r["friction_turn_deg"][3], 250)


PINCH = {"contacts": [{"model": "point_friction", "position": [1, 0, 0], "normal": [-1, 0, 0], "mu": 0.5},
                      {"model": "soft_linear", "position": [-1, 0, 0], "normal": [1, 0, 0], "mu": 0.5,
                       "mu_torsion": 0.2}],
         "wrench": [0, 0, -1, 0, 0, 0]}


class Verbose(unittest.TestCase):
    """--verbose prints the iteration table on stderr and changes nothing
    on stdout: one row per iteration, as many as the result counts."""

    def test_table(self):
        path = os.path.join(EXAMPLES, "paper_ball.json")
        for objective, header in (("min_normal", "pcost"), ("maxdet_all", "objective")):
            p = subprocess.run([EXE, "optimize", path, "--objective", objective, "--verbose"], capture_output=True,
                               text=True)
            q = subprocess.run([EXE, "optimize", path, "--objective", objective], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            a, b = json.loads(p.stdout), json.loads(q.stdout)
            a.pop("solve_time_us"), b.pop("solve_time_us")
            self.assertEqual(a, b)
            self.assertEqual(q.stderr, "")
            rows = [line for line in p.stderr.splitlines() if line.split() and line.split()[0].isdigit()]
            self.assertIn(header, p.stderr)
            if objective == "min_normal":  # (the primal-dual table has a row for iteration 0 too)
                self.assertEqual(len(rows), a["iterations"] + 1)
            else:
                self.assertEqual(len(rows), a["iterations"])


class Checker(unittest.TestCase):
    """The contract checker catches what it is there to catch: each answer
    below is grasplmi's, passed first as printed, then with one defect."""

    def check(self, command, path, result):
        return checked(path, json.dumps(result), "--analysis", command)

    def test_a_near_singular_grasp_maps_least_norm_force_follows_the_rank_rule(self):
        # G's smallest singular values below 1e-9 of the largest: rank 5 by
        # the format's rule, so x0 = G# F is the rank-5 pseudo-inverse's, and
        # both checkers must take that x0 (the full inverse's is another),
        # then still refute an x moved off x0 + span(V).
        path = os.path.join(SRC, "tests", "checker", "near_rank_deficient.json")
        for command in ("feasibility", "optimize"):
            rc, out, err = run([command, path])
            self.assertEqual(rc, 0, err)
            r = json.loads(out)
            self.assertIsNotNone(r["x"], command)
            self.assertEqual(self.check(command, path, r)[0], 0, command)
            r["x"][1] += 0.5
            self.assertNotEqual(self.check(command, path, r)[0], 0, command)

    def answer(self, command, path, *extra):
        rc, out, err = run([command, path] + list(extra))
        self.assertEqual(rc, 0, err)
        r = json.loads(out)
        self.assertEqual(self.check(command, path, r)[0], 0)
        return r

    def test_defects_are_found(self):
        no = os.path.join(SRC, "tests", "instances", "infeasible_wrench", "bounded_0.json")
        r = self.answer("feasibility", no)
        r["certificate"]["y"][0] += 0.5  # the Farkas identity no longer holds
        self.assertIn("certificate", self.check("feasibility", no, r)[1])
        yes = os.path.join(EXAMPLES, "paper_ball.json")
        r = self.answer("optimize", yes, "--objective", "min_normal")
        r["x"][2] += 0.5  # out of equilibrium
        self.assertIn("G x - F", self.check("optimize", yes, r)[1])
        r = self.answer("optimize", no, "--objective", "min_normal")
        r["objective"] = 0.0  # a placeholder on an infeasible problem
        self.assertIn("null objective", self.check("optimize", no, r)[1])
        r = self.answer("feasibility", yes)
        r["duality_gap"] = 0.0  # not a bound that allows for rounding
        self.assertIn("duality_gap", self.check("feasibility", yes, r)[1])
        pinch = os.path.join(os.environ.get("TMPDIR", "/tmp"), "grasplmi_pinch.json")
        with open(pinch, "w") as f:
            json.dump(problem(), f)  # (two opposed point contacts)
        r = self.answer("closure", pinch)  # two point contacts: rank 5, no closure
        r["force_closure"], r["certificate"] = True, None  # a "yes" the rank forbids
        self.assertIn("rank", self.check("closure", pinch, r)[1])


class HostileInput(unittest.TestCase):
    """Every input exits 0 with a result or 2 with one line naming the field
    and nothing on stdout: never a signal, an abort or a hang."""

    def refused(self, problem, field, commands=("closure", "feasibility", "optimize")):
        text = json.dumps(problem)
        for command in commands:
            p = subprocess.run([EXE, command, "-"], input=text, capture_output=True, text=True, timeout=30)
            self.assertEqual((p.returncode, p.stdout), (2, ""), f"{command}: {p.stderr}")
            self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
            self.assertIn(field, p.stderr)

    def test_bases_without_columns(self):
        for key in ("admissible_basis", "internal_basis"):
            self.refused(dict(PINCH, **{key: [[] for _ in range(7)]}), key)

    def test_numbers_beyond_the_accepted_range(self):
        far = json.loads(json.dumps(PINCH))
        far["contacts"][0]["position"] = [1e300, 0, 0]
        self.refused(far, "contacts[0].position[0]")
        self.refused(dict(PINCH, wrench=[0, 0, -1e300, 0, 0, 0]), "wrench[2]")
        self.refused(dict(PINCH, force_bounds={"lower": -1e308, "upper": 1}), "force_bounds.lower")
        for key, value in (("mu", 1e10), ("mu_torsion", 5e-324), ("mu", 1e-10)):
            bad = json.loads(json.dumps(PINCH))
            bad["contacts"][1][key] = value
            self.refused(bad, f"contacts[1].{key}")

    def test_limits_on_work(self):
        self.refused(dict(PINCH, linearize=100000), "linearize")
        self.refused(dict(PINCH, solver={"max_iterations": 10 ** 9}), "solver.max_iterations")

    def test_files_that_are_not_regular(self):
        for path in (SRC, "/dev/zero"):
            for command in ("closure", "batch"):
                p = subprocess.run([EXE, command, path], capture_output=True, text=True, timeout=30)
                self.assertEqual((p.returncode, p.stdout), (2, ""), p.stderr)
                self.assertIn("not a regular file", p.stderr)

    def test_a_bad_batch_line_leaves_the_others(self):
        good = json.dumps(PINCH)
        lines = [good, json.dumps(dict(PINCH, internal_basis=[[] for _ in range(7)])), "{", good, "\0" * 1000, good]
        p = subprocess.run([EXE, "batch", "-", "--analysis", "feasibility"], input="\n".join(lines) + "\n",
                           capture_output=True, text=True, timeout=60)
        self.assertEqual(p.returncode, 0, p.stderr)
        out = [json.loads(line) for line in p.stdout.splitlines()]
        self.assertEqual(len(out), len(lines))
        for i in (0, 3, 5):
            self.assertEqual(out[i]["status"], "unbounded")
        for i in (1, 2, 4):
            self.assertEqual(out[i]["line"], i + 1)
        self.assertIn("internal_basis", out[1]["error"])


if __name__ == "__main__":
    EXE = os.path.abspath(sys.argv.pop(1))
    unittest.main(verbosity=2)
