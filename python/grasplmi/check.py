"""Checks a grasplmi result against its problem and the result contract
(docs/problem-format.md, version 1.1) from the problem and the printed x
alone: no part of grasplmi's solver or model is used (only NumPy), so a wrong
answer cannot vouch for itself.

usage: python3 -m grasplmi.check PROBLEM RESULT [--analysis A] [--weights D]
       RESULT may be - (standard input); the analysis (closure, feasibility,
       optimize) is read from the result unless given; --weights as given to
       grasplmi optimize, when it was.

Checked: keys, types and shapes; a "yes" carries an x in equilibrium, in the
admissible subspace, inside every friction cone, force bound and effort
limit; the margin, objective, residual and per-contact figures are those of
that x; a "no" carries nothing that was not computed (null objective and gap
on an infeasible optimize); a closure certificate's wrench is out of reach of
every cone force; a feasibility certificate satisfies the Farkas identity.
A URDF hand's effort limits need its kinematics: this checker leaves them to
`grasplmi check`, the C++ checker, which has them. Prints one line per
violation and exits 1 if there is any (2 for unreadable input).
"""
import json
import math
import sys

import numpy as np

STATUSES = {"optimal", "optimal_inaccurate", "infeasible", "unbounded", "max_iterations", "numerical_error"}
SIZES = {"frictionless": 1, "point_friction": 3, "soft_elliptic": 4, "soft_linear": 4}
NORMAL = {"frictionless": 0, "point_friction": 2, "soft_elliptic": 2, "soft_linear": 2}
SOLVED = {"optimal", "optimal_inaccurate"}


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def frame(c):
    """(p, t1, t2, n) of a contact, as the format defines them."""
    if "sphere" in c:
        r, u, v = c["sphere"]["radius"], c["sphere"]["u"], c["sphere"]["v"]
        p = r * np.array([math.cos(u) * math.cos(v), math.cos(u) * math.sin(v), math.sin(u)])
        t1 = unit([-math.sin(u) * math.cos(v), -math.sin(u) * math.sin(v), math.cos(u)])
        dv = np.array([-math.cos(u) * math.sin(v), math.cos(u) * math.cos(v), 0.0])
        t2 = unit(dv) if np.linalg.norm(dv) > 1e-12 else np.array([-math.sin(v), math.cos(v), 0.0])
        return p, t1, t2, np.cross(t1, t2)
    p = np.asarray(c["position"], dtype=float)
    n = unit(c["normal"])
    if "tangent" in c:
        t = np.asarray(c["tangent"], dtype=float)
        t1 = unit(t - t.dot(n) * n)
    else:
        axis = np.eye(3)[int(np.argmin(np.abs(n)))]
        t1 = unit(axis - axis.dot(n) * n)
    return p, t1, np.cross(n, t1), n


def grasp_map(contacts):
    cols = []
    for c in contacts:
        p, t1, t2, n = frame(c)
        R = np.column_stack([t1, t2, n])
        full = np.zeros((6, 6))
        full[:3, :3] = R
        full[3:, :3] = np.cross(p, R.T).T  # [p]x R
        full[3:, 3:] = R
        pick = {"frictionless": [2], "point_friction": [0, 1, 2], "soft_elliptic": [0, 1, 2, 5],
                "soft_linear": [0, 1, 2, 5]}[c["model"]]
        cols.append(full[:, pick])
    return np.hstack(cols)


def cone_margin(c, xi):
    """lambda_min(P_i(x_i)) by the arrow structure of the LMI blocks."""
    model = c["model"]
    if model == "frictionless":
        return xi[0]
    mu = c["mu"]
    t = math.hypot(xi[0], xi[1])
    if model == "point_friction":
        return mu * xi[2] - t
    mt, n, tau = c["mu_torsion"], xi[2], xi[3]
    if model == "soft_elliptic":
        return n - math.sqrt((xi[0] / mu) ** 2 + (xi[1] / mu) ** 2 + (tau / mt) ** 2)
    d, s = mu * (n + tau / mt), mu * (n - tau / mt)
    return min(n, d - t, s - t)


def log_det_cone(c, xi):
    model = c["model"]
    if model == "frictionless":
        return math.log(xi[0])
    mu = c["mu"]
    t2 = xi[0] ** 2 + xi[1] ** 2
    if model == "point_friction":
        a = mu * xi[2]
        return math.log(a) + math.log(a * a - t2)
    mt, n, tau = c["mu_torsion"], xi[2], xi[3]
    if model == "soft_elliptic":
        return 2 * math.log(n) + math.log(n * n - t2 / mu ** 2 - (tau / mt) ** 2)
    d, s = mu * (n + tau / mt), mu * (n - tau / mt)
    return math.log(n) + math.log(d) + math.log(d * d - t2) + math.log(s) + math.log(s * s - t2)


def linearized_cone(c, facets):
    """The rows L of the contact's inscribed pyramid of `facets` facets (L x_i >= 0), scaled like
    the LMI block's eigenvalues, as the format describes them (docs/problem-format.md)."""
    model = c["model"]
    if model == "frictionless":
        return np.ones((1, 1))
    soft, linear = model in ("soft_elliptic", "soft_linear"), model == "soft_linear"
    mu, apothem = c["mu"], math.cos(math.pi / facets)
    t_scale = 1 / (mu * apothem) if model == "soft_elliptic" else 1 / apothem
    n_coef = 1.0 if model == "soft_elliptic" else mu
    rows = []
    for k in range(facets):
        phi = 2 * math.pi * (k + 0.5) / facets  # the facet's outward normal in (t1, t2)
        base = [-math.cos(phi) * t_scale, -math.sin(phi) * t_scale, n_coef]
        if not soft:
            rows.append(base)
            continue
        tau = mu / c["mu_torsion"] if linear else 1 / c["mu_torsion"]
        rows += [base + [-tau], base + [tau]]
    if linear:
        rows.append([0, 0, 1, 0])
    return np.array(rows, dtype=float)


def pyramid_edges(c, facets):
    """The edges of the contact's inscribed pyramid: the vertices (mu cos 2 pi k / N, mu sin 2 pi k / N,
    1) on the friction circle, and for soft contacts the pure torsions +-mu_torsion at n = 1 (both
    soft pyramids are n >= |t|_poly / mu + |tau| / mu_torsion); frictionless: the normal."""
    if c["model"] == "frictionless":
        return [np.ones(1)]
    soft = c["model"] in ("soft_elliptic", "soft_linear")
    edges = []
    for k in range(facets):
        phi = 2 * math.pi * k / facets
        edges.append(np.array([c["mu"] * math.cos(phi), c["mu"] * math.sin(phi), 1.0] + ([0.0] if soft else [])))
    if soft:
        edges += [np.array([0, 0, 1.0, s * c["mu_torsion"]]) for s in (-1, 1)]
    return edges


def slack_rows(problem, x):
    """Every row of T(x), in the format's order (effort lower limits, effort upper limits, force
    lower bounds, force upper bounds), as (value, size): the size of its terms, 1 + the largest
    |offset| or |coefficient x entry| it sums, the scale of its rounding."""
    out = []
    m = len(x)
    hand = problem.get("hand")
    if hand and "jacobian" in hand:
        J = np.asarray(hand["jacobian"], dtype=float)
        ext = np.asarray(hand.get("tau_ext") or np.zeros(J.shape[1]), dtype=float)
        tau = J.T @ x + ext
        for side, sign in (("tau_min", 1.0), ("tau_max", -1.0)):
            limits = hand.get(side)
            if limits is None:
                continue
            limits = [limits] * J.shape[1] if np.isscalar(limits) else limits
            for j, v in enumerate(limits):
                if v is not None:
                    terms = float(np.abs(J[:, j] * x).max()) if m else 0.0
                    out.append((sign * (tau[j] - v), 1 + max(abs(ext[j] - v), terms)))
    fb = problem.get("force_bounds")
    if fb:
        for side, sign in (("lower", 1.0), ("upper", -1.0)):
            v = fb.get(side)
            if v is None:
                continue
            v = np.full(m, float(v)) if np.isscalar(v) else np.asarray([np.inf * -sign if e is None else e for e in v],
                                                                       dtype=float)
            out += [(sign * (x[j] - v[j]), 1 + max(abs(v[j]), abs(x[j]))) for j in range(m) if np.isfinite(v[j])]
    return out


def slacks(problem, x):
    """Every row of T(x), in the format's order."""
    return [value for value, _ in slack_rows(problem, x)]


def cone_pieces(c):
    """The LMI block's pieces as maps of x_i: (kind, M) with w = M x_i, an
    arrow (w0 >= ||w[1:]||) or a scalar (w >= 0), in the block's order."""
    model = c["model"]
    if model == "frictionless":
        return [("scalar", np.array([[1.0]]))]
    mu = c["mu"]
    if model == "point_friction":
        return [("arrow", np.array([[0, 0, mu], [1, 0, 0], [0, 1, 0]], dtype=float))]
    mt = c["mu_torsion"]
    if model == "soft_elliptic":
        return [("arrow", np.array([[0, 0, 1, 0], [1 / mu, 0, 0, 0], [0, 1 / mu, 0, 0], [0, 0, 0, 1 / mt]]))]
    out = [("scalar", np.array([[0, 0, 1.0, 0]]))]
    for sign in (1.0, -1.0):
        out.append(("arrow", np.array([[0, 0, mu, sign * mu / mt], [1, 0, 0, 0], [0, 1, 0, 0]])))
    return out


class Checker:
    def __init__(self, command, problem, result, weights=None, linearize=None):
        self.command, self.p, self.r = command, problem, result
        self.facets = linearize if linearize else int(problem.get("linearize") or 0)
        self.weights = weights
        self.faults = []
        self.contacts = problem["contacts"]
        self.m = sum(SIZES[c["model"]] for c in self.contacts)
        self.G = grasp_map(self.contacts)
        self.F = np.zeros(6) if command == "closure" else np.asarray(problem.get("wrench", [0] * 6), dtype=float)

    def fault(self, text):
        self.faults.append(text)

    def pieces(self, x):
        at = 0
        for c in self.contacts:
            yield c, x[at:at + SIZES[c["model"]]]
            at += SIZES[c["model"]]

    def piece_margin(self, c, xi):
        """The contact's cone margin as the problem solves it (under linearize, the pyramid's)."""
        return float(np.min(linearized_cone(c, self.facets) @ xi)) if self.facets else cone_margin(c, xi)

    def piece_log_det(self, c, xi):
        if not self.facets:
            return log_det_cone(c, xi)
        return sum(math.log(v) for v in linearized_cone(c, self.facets) @ xi)

    def margin_at(self, x, with_limits):
        cones = min(self.piece_margin(c, xi) for c, xi in self.pieces(x))
        rows = slacks(self.p, x) if with_limits else []
        return min([cones] + rows)

    def tolerance(self, x):
        scale = 1 + np.abs(self.F).max() + np.abs(self.G).max() * np.abs(x).max()
        return 1e-7 * scale

    def check_subspace(self, x, tol):
        if "internal_basis" in self.p and self.command != "closure":
            V = np.asarray(self.p["internal_basis"], dtype=float).reshape(self.m, -1)
            x0 = np.linalg.pinv(self.G, rcond=1e-9) @ self.F  # (the format's rank rule)
            rest = x - x0
        elif "admissible_basis" in self.p:
            V = np.asarray(self.p["admissible_basis"], dtype=float).reshape(self.m, -1)
            rest = x
        else:
            return
        if V.shape[1] == 0:
            off = np.abs(rest).max()
        else:
            z = np.linalg.lstsq(V, rest, rcond=None)[0]
            off = np.abs(V @ z - rest).max()
        if off > tol:
            self.fault(f"x leaves the admissible subspace by {off:.3g}")

    def check_witness(self, x, strict):
        """x is a feasible force (strictly, for an unbounded margin)."""
        tol = self.tolerance(x)
        res = np.abs(self.G @ x - self.F).max()
        basis = "internal_basis" in self.p
        if not basis and res > tol:
            self.fault(f"||G x - F|| = {res:.3g} for a 'yes'")
        margin = self.margin_at(x, self.command != "closure")
        if margin < (0 if strict else -tol) or not math.isfinite(margin):
            self.fault(f"x is outside a cone, bound or limit by {-margin:.3g} for a 'yes'")
        if not strict:
            # each cone, bound and limit to its own terms too: x's size times G's largest entry is a
            # lever arm, which would pass a cone broken by 0.5 N on contacts 1e6 m out
            own = 1e-7 * (1 + np.abs(self.F).max())
            for i, (c, xi) in enumerate(self.pieces(x)):
                maps = [linearized_cone(c, self.facets)] if self.facets else [M for _, M in cone_pieces(c)]
                largest = max([1.0] + [float(np.abs(M).max()) for M in maps])
                m = self.piece_margin(c, xi)
                if m < -own * (1 + largest * np.abs(xi).max()):
                    self.fault(f"contact {i}'s x is outside its cone by {-m:.3g} for a 'yes'")
            if self.command != "closure":
                for r, (v, size) in enumerate(slack_rows(self.p, x)):
                    if v < -own * size:
                        self.fault(f"row {r} of T(x) is broken by {-v:.3g} for a 'yes'")
        self.check_subspace(x, tol)
        if self.command == "closure":
            total = sum(xi[NORMAL[c["model"]]] for c, xi in self.pieces(x))
            if abs(total - 1) > tol:
                self.fault(f"a closure x should have normal forces summing to 1, not {total:.9g}")

    def check_figures(self, x):
        r = self.r
        tol = self.tolerance(x)
        res = np.abs(self.G @ x - self.F).max()
        if r.get("equilibrium_residual") is None or abs(r["equilibrium_residual"] - res) > tol:
            self.fault(f"equilibrium_residual {r.get('equilibrium_residual')} is not ||G x - F|| = {res:.3g}")
        contacts = r.get("contacts")
        if not isinstance(contacts, list) or len(contacts) != len(self.contacts):
            return self.fault("contacts should have one entry per contact where x is given")
        for i, ((c, xi), out) in enumerate(zip(self.pieces(x), contacts)):
            want = cone_margin(c, xi)
            if not isinstance(out.get("cone_margin"), (int, float)) or abs(out["cone_margin"] - want) > tol:
                self.fault(f"contacts[{i}].cone_margin {out.get('cone_margin')} is not lambda_min(P_i) = {want:.9g}")
            if abs(out.get("normal", math.nan) - xi[NORMAL[c["model"]]]) > tol:
                self.fault(f"contacts[{i}].normal is not x's")

    def objective_at(self, x):
        obj = self.p.get("objective") or {}
        kind = self.r.get("objective_type") or obj.get("type", "maxdet_all")
        w = self.weights if self.weights is not None else obj.get("weights", 1.0)
        w = [float(w)] * len(self.contacts) if np.isscalar(w) else [float(v) for v in w]
        if len(w) != len(self.contacts):
            return None
        lin = sum(d * xi[NORMAL[c["model"]]] for d, (c, xi) in zip(w, self.pieces(x)))
        hand = self.p.get("hand")
        if hand and "jacobian" not in hand and kind in ("maxdet_all", "max_margin"):
            return None  # a URDF hand's limits need its kinematics: not checked here
        if kind == "min_normal":
            return lin
        if kind == "min_max_force":
            return max(float(np.linalg.norm(xi)) for _, xi in self.pieces(x))
        if kind == "max_margin":
            return -self.margin_at(x, True)
        try:
            ld = sum(self.piece_log_det(c, xi) for c, xi in self.pieces(x))
            if kind == "maxdet_all":
                ld += sum(math.log(v) for v in slacks(self.p, x))
        except ValueError:
            return math.nan
        return lin - ld

    def check_closure_certificate(self):
        cert = self.r.get("certificate")
        if not isinstance(cert, dict) or "wrench" not in cert:
            return self.fault("a closure 'no' should carry certificate.wrench")
        u = np.asarray(cert["wrench"], dtype=float)
        if u.shape != (6,) or abs(np.linalg.norm(u) - 1) > 1e-6:
            return self.fault("certificate.wrench should be a unit 6-vector")
        if "admissible_basis" in self.p or "internal_basis" in self.p:
            return  # out of reach of the admissible forces only: not a cone-wise condition
        rank = np.linalg.matrix_rank(self.G, tol=1e-9 * np.linalg.svd(self.G, compute_uv=False)[0])
        if rank < 6:
            if np.abs(self.G.T @ u).max() > 1e-6 * np.abs(self.G).max():
                self.fault("certificate.wrench should be orthogonal to the range of G when rank < 6")
            return
        # u' G x <= 0 for every cone force x: -G_i' u in each dual cone.
        g = -(self.G.T @ u)
        slack = 1e-6 * (1 + np.abs(self.G).max())
        for c, gi in self.pieces(g):
            model = c["model"]
            if self.facets:  # a pyramid: g_i' r >= 0 on each of its edges r
                if any(gi @ r < -slack * (1 + np.abs(r).max()) for r in pyramid_edges(c, self.facets)):
                    return self.fault("certificate.wrench is reachable by a pyramid force")
                continue
            if model == "frictionless":
                ok = gi[0] >= -slack
            elif model == "point_friction":
                ok = gi[2] >= c["mu"] * math.hypot(gi[0], gi[1]) - slack
            elif model == "soft_elliptic":
                ok = gi[2] >= math.hypot(c["mu"] * math.hypot(gi[0], gi[1]), c["mu_torsion"] * gi[3]) - slack
            else:
                ok = gi[2] >= max(c["mu"] * math.hypot(gi[0], gi[1]), c["mu_torsion"] * abs(gi[3])) - slack
            if not ok:
                return self.fault("certificate.wrench is reachable by a cone force")

    def check_farkas_certificate(self):
        """The Farkas identity (docs/problem-format.md): with each cone piece and limit row written
        w = M x + g, the multipliers satisfy sum M' s + G' y = 0 on the
        admissible forces, s in the dual cones, and value = y'F - sum g's > 0."""
        cert = self.r.get("certificate")
        if not isinstance(cert, dict) or "y" not in cert:
            return self.fault("a feasibility 'no' should carry certificate.y, cone_duals, limit_duals, value")
        if "internal_basis" in self.p or self.facets or "urdf" in (self.p.get("hand") or {}):
            return  # (checked here only for the plain and admissible-basis forms)
        y = np.asarray(cert["y"], dtype=float)
        lam = np.asarray(cert.get("limit_duals", []), dtype=float)
        duals = cert.get("cone_duals", [])
        if y.shape != (6,) or len(duals) != len(self.contacts):
            return self.fault("certificate: y should have 6 entries and cone_duals one list per contact")
        total = self.G.T @ y
        scale = np.abs(self.G).max() * (1 + np.abs(y).max())
        at = 0
        for c, s_i in zip(self.contacts, duals):
            s_i = np.asarray(s_i, dtype=float)
            k = 0
            for kind, M in cone_pieces(c):
                piece = s_i[k:k + M.shape[0]]
                k += M.shape[0]
                if len(piece) != M.shape[0]:
                    return self.fault("certificate: cone_duals do not match the contacts' LMI pieces")
                bad = piece[0] < -1e-9 * (1 + abs(piece[0])) if kind == "scalar" else \
                    piece[0] < np.linalg.norm(piece[1:]) - 1e-9 * (1 + abs(piece[0]))
                if bad:
                    return self.fault("certificate: a cone dual is outside the dual cone")
                total[at:at + M.shape[1]] += M.T @ piece
                scale = max(scale, np.abs(M).max() * np.abs(piece).max())
            at += SIZES[c["model"]]
        base = np.asarray(slacks(self.p, np.zeros(self.m)), dtype=float)
        if len(lam) != len(base):
            return self.fault(f"certificate: limit_duals should have {len(base)} entries (rows of T(x))")
        if len(lam):
            if lam.min() < -1e-9 * (1 + np.abs(lam).max()):
                return self.fault("certificate: a limit dual is negative")
            rows = np.array([slacks(self.p, e) for e in np.eye(self.m)]) - base  # m x rows
            total += rows @ lam
            scale = max(scale, np.abs(rows).max() * np.abs(lam).max())
        if "admissible_basis" in self.p:
            V = np.asarray(self.p["admissible_basis"], dtype=float).reshape(self.m, -1)
            total = V.T @ total
        if np.abs(total).max() > 1e-6 * scale:
            return self.fault(f"certificate: sum M's + G'y misses 0 by {np.abs(total).max():.3g}")
        value = float(y @ self.F - base @ lam) if len(lam) else float(y @ self.F)
        if not value > 0:
            return self.fault(f"certificate: y'F - sum g's = {value:.3g} is not positive")
        if abs(value - cert.get("value", np.nan)) > 1e-6 * (1 + abs(value)):
            self.fault(f"certificate.value {cert.get('value')} is not y'F - sum g's = {value:.9g}")

    def run(self):
        r, command = self.r, self.command
        required = ["status", "x", "equilibrium_residual", "contacts", "iterations", "solve_time_us"]
        required += {"closure": ["force_closure", "rank", "margin"], "feasibility": ["feasible", "margin", "duality_gap"],
                     "optimize": ["feasible", "objective", "duality_gap"]}[command]
        for key in required:
            if key not in r:
                self.fault(f"missing key '{key}'")
        if self.faults:
            return self.faults
        status = r["status"]
        if status not in STATUSES:
            self.fault(f"status {status!r} is not one of {sorted(STATUSES)}")
        for key in ("margin", "objective", "duality_gap", "equilibrium_residual"):
            v = r.get(key)
            if v is not None and not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)):
                self.fault(f"{key} should be a finite number or null")
        gap = r.get("duality_gap")
        # (a gap of exactly 0 only where it is exact: the zero force, whose
        # min_normal or min_max_force is 0, the cones' bound on them)
        exact_zero = (command == "optimize" and r.get("objective_type") in ("min_normal", "min_max_force")
                      and r.get("objective") == 0 and r.get("x") is not None and not any(r["x"]))
        if gap is not None and (gap < 0 or (gap == 0 and not exact_zero)):
            self.fault(f"duality_gap {gap} is not a bound that allows for rounding")
        x = r["x"]
        if x is not None:
            if not (isinstance(x, list) and len(x) == self.m and all(isinstance(v, (int, float)) for v in x)):
                return self.faults + [f"x should be null or a list of {self.m} numbers"]
            x = np.asarray(x, dtype=float)
            self.check_figures(x)
        elif r.get("contacts") is not None or r.get("equilibrium_residual") is not None:
            self.fault("contacts and equilibrium_residual should be null without x")
        yes = r.get("force_closure") if command == "closure" else r.get("feasible")
        failed = status in ("max_iterations", "numerical_error")
        if yes is None and not failed:
            return self.faults + ["only a failed solve may leave the verdict null"]
        if yes is not None and not isinstance(yes, bool):
            return self.faults + ["the verdict should be true, false or null"]
        if yes is None:
            for key in ("margin", "objective", "duality_gap", "x"):
                if r.get(key) is not None:
                    self.fault(f"{key} printed without a verdict")
            return self.faults
        if yes:
            if x is None:
                return self.faults + ["a 'yes' should carry its witness x"]
            self.check_witness(x, strict=status == "unbounded")
        margin = r.get("margin")
        if command == "closure":
            if yes:
                sv = np.linalg.svd(self.G, compute_uv=False)
                rank = int((sv > 1e-9 * sv[0]).sum()) if len(sv) else 0
                if rank < 6:
                    self.fault(f"force_closure with rank G = {rank} < 6")
            if margin is not None and x is None:
                self.fault("a closure margin should come with the x that attains it")
            if yes and margin is not None and margin <= 0:
                self.fault("force_closure with a margin that is not positive")
            if not yes and status not in ("max_iterations", "numerical_error"):
                self.check_closure_certificate()  # (a failed solve is no verdict: nothing to certify)
        if command == "feasibility":
            if status == "unbounded" and (margin is not None or not yes):
                self.fault("an unbounded margin is null with feasible true")
            if status in SOLVED and margin is None:
                self.fault("a solved feasibility should print its margin")
            if not yes and status not in ("max_iterations", "numerical_error"):
                if status != "infeasible":
                    self.fault(f"a feasibility 'no' should have status infeasible, not {status}")
                if "certificate" not in r:
                    self.fault("a feasibility 'no' should carry its certificate")
                else:
                    self.check_farkas_certificate()
                if margin is not None and margin >= 0:
                    self.fault("a feasibility 'no' with a margin that is not negative")
        if margin is not None and x is not None and status in SOLVED | {"infeasible"}:
            at_x = self.margin_at(x, command != "closure")
            if abs(at_x - margin) > self.tolerance(x) * 10 + 1e-6 * abs(margin):
                self.fault(f"margin {margin} is not that of its x ({at_x:.9g})")
        if command == "optimize":
            objective = r.get("objective")
            if not yes and (objective is not None or gap is not None):
                self.fault("an infeasible optimize should have null objective and duality_gap")
            if objective is not None:
                if x is None:
                    self.fault("an objective without the x it is the value at")
                else:
                    want = self.objective_at(x)
                    if want is not None and not (abs(want - objective) <= 1e-6 * (1 + abs(want))):
                        self.fault(f"objective {objective} is not its value at x ({want:.12g})")
            if status in SOLVED and yes and (objective is None or gap is None):
                self.fault("a solved optimize should print its objective and duality_gap")
        return self.faults


def analysis_of(result):
    """The analysis a result comes from, by its keys."""
    if "force_closure" in result:
        return "closure"
    return "optimize" if "objective_type" in result else "feasibility"


def main(argv=None):
    import argparse

    parser = argparse.ArgumentParser(prog="python3 -m grasplmi.check",
                                     description="Check a grasplmi result against its problem, without the solver.")
    parser.add_argument("problem", help="the problem file (JSON)")
    parser.add_argument("result", help="the result (JSON), or - for standard input")
    parser.add_argument("--analysis", choices=("closure", "feasibility", "optimize"),
                        help="default: read from the result")
    parser.add_argument("--weights", help="weights d_i as given to grasplmi optimize: one number or comma-separated")
    parser.add_argument("--linearize", type=int, help="the pyramids' facets the result was computed with (grasplmi's "
                        "--linearize N), where not in the problem file")
    args = parser.parse_args(argv)
    if args.linearize is not None and args.linearize < 3:
        print("error: --linearize: must be 3 or more facets", file=sys.stderr)
        return 2
    try:
        with open(args.problem) as f:
            problem = json.load(f)
        result = json.load(sys.stdin) if args.result == "-" else json.load(open(args.result))
        weights = None
        if args.weights:
            parts = [float(v) for v in args.weights.split(",")]
            weights = parts[0] if len(parts) == 1 else parts
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    faults = Checker(args.analysis or analysis_of(result), problem, result, weights, args.linearize).run()
    for f in faults:
        print(f)
    return 1 if faults else 0


if __name__ == "__main__":
    sys.exit(main())
