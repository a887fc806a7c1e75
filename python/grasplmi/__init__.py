"""grasplmi: grasp analysis as linear matrix inequality problems.

Han, Trinkle and Li, IEEE T-RO 2000: force closure, force feasibility and force
optimization with exact friction cones, solved by grasplmi's C++ interior-point
solver. A problem is the format's JSON (a file, a dict or JSON text) or is built from
:class:`Contact` objects with :func:`make_problem`; every analysis returns a
:class:`Result` whose :meth:`Result.to_dict` is exactly the command line's JSON.

>>> import grasplmi
>>> p = grasplmi.load("examples/paper_ball.json")
>>> r = grasplmi.optimize(p)
>>> r.status, r.x.shape
"""
from __future__ import annotations

import copy
import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Optional, Sequence, Union

import numpy as np

from . import _core

__all__ = [
    "ProblemError", "Contact", "Problem", "Result", "ContactForce", "Gradient", "Trajectory", "HandModel",
    "load", "make_problem", "inspect", "closure", "feasibility", "optimize", "trajectory", "batch",
    "OBJECTIVES", "MODELS",
]

OBJECTIVES = ("min_normal", "maxdet_cones", "maxdet_all", "min_max_force", "max_margin")
MODELS = ("frictionless", "point_friction", "soft_elliptic", "soft_linear")


class ProblemError(ValueError):
    """A bad problem or argument. ``field`` is the format's path to it
    (``contacts[2].mu``); the message is the command line's."""

    def __init__(self, message: str, field: str = ""):
        super().__init__(message)
        self.field = field


def _call(fn, *args):
    try:
        return fn(*args)
    except _core._ProblemError as e:
        message, field_ = e.args[0] if len(e.args) == 1 and isinstance(e.args[0], tuple) else (e.args + ("",))[:2]
        raise ProblemError(message, field_) from None


def _plain(value):
    """NumPy arrays and scalars to JSON-ready Python values."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, Contact):
        return value.to_dict()
    return value


@dataclass
class Contact:
    """One contact, as the format's ``contacts[i]``: a model, then either
    ``position`` + ``normal`` (+ ``tangent``) or ``sphere = (radius, u, v)``."""

    model: str = "point_friction"
    position: Optional[Sequence[float]] = None
    normal: Optional[Sequence[float]] = None
    tangent: Optional[Sequence[float]] = None
    sphere: Optional[Sequence[float]] = None
    mu: Optional[float] = None
    mu_torsion: Optional[float] = None
    link: Optional[str] = None

    def to_dict(self) -> dict:
        d: dict = {"model": self.model}
        for key in ("position", "normal", "tangent", "mu", "mu_torsion", "link"):
            value = getattr(self, key)
            if value is not None:
                d[key] = _plain(value)
        if self.sphere is not None:
            r, u, v = _plain(self.sphere)
            d["sphere"] = {"radius": r, "u": u, "v": v}
        return d


class Problem:
    """A validated grasp problem. Read-only NumPy views of the model:
    ``grasp_map`` (6 x m), ``wrench``, ``positions`` (k x 3), ``frames``
    (k rotations ``[t1 t2 n]``), ``hand_jacobian``, ``tau_min``, ``tau_max``,
    ``tau_ext`` (None without a hand), ``joint_names``; ``warnings`` lists
    the fields the format does not know."""

    def __init__(self, core: "_core.GraspProblem", warnings: Sequence[str] = ()):
        self._core = core
        self.warnings = list(warnings)

    @classmethod
    def from_json(cls, text: str, base_dir: str = "") -> "Problem":
        core, warnings = _call(_core.parse, text, base_dir)
        return cls(core, warnings)

    @classmethod
    def from_dict(cls, data: dict, base_dir: str = "") -> "Problem":
        return cls.from_json(json.dumps(_plain(data)), base_dir)

    def to_dict(self) -> dict:
        """The problem in the format's format (a URDF hand resolved into its
        Jacobian, limits and load)."""
        return json.loads(_core.to_json(self._core))

    name = property(lambda self: self._core.name)
    num_contacts = property(lambda self: self._core.num_contacts)
    m = property(lambda self: self._core.m, doc="number of contact wrench intensities")
    contact_sizes = property(lambda self: list(self._core.contact_sizes))
    contact_models = property(lambda self: list(self._core.contact_models))
    mu = property(lambda self: np.array(self._core.mu))
    positions = property(lambda self: self._core.positions)
    frames = property(lambda self: np.array(self._core.frames))
    sphere_radius = property(lambda self: self._core.sphere_radius)
    wrench = property(lambda self: self._core.wrench)
    grasp_map = property(lambda self: self._core.grasp_map)
    has_hand = property(lambda self: self._core.has_hand)
    hand_jacobian = property(lambda self: self._core.hand_jacobian)
    tau_min = property(lambda self: self._core.tau_min)
    tau_max = property(lambda self: self._core.tau_max)
    tau_ext = property(lambda self: self._core.tau_ext)
    joint_names = property(lambda self: list(self._core.joint_names))

    @property
    def linearize(self) -> int:
        """Facets of the pyramids replacing the friction cones (0: exact)."""
        return self.to_dict().get("linearize", 0)

    def linearized(self, facets: int) -> "Problem":
        """This problem with every friction cone replaced by its inscribed
        pyramid of ``facets`` facets (``--linearize N``); 0 for the exact cones."""
        return Problem(_call(_core.linearized, self._core, int(facets)), self.warnings)

    def split(self, x) -> list:
        """Per-contact pieces of a contact wrench vector ``x``."""
        x = np.asarray(x, dtype=float)
        out, at = [], 0
        for size in self.contact_sizes:
            out.append(x[at:at + size])
            at += size
        return out

    def __repr__(self) -> str:
        return f"Problem(name={self.name!r}, contacts={self.num_contacts}, m={self.m})"


ProblemLike = Union[Problem, dict, str, "os.PathLike[str]"]


def load(source: ProblemLike, base_dir: Optional[str] = None) -> Problem:
    """A problem from a file path, a dict in the format's format, JSON text, or
    a Problem (returned as is). Relative URDF paths are taken from the file's
    folder (else ``base_dir``, else the working directory). Raises
    :class:`ProblemError` (a ``ValueError``) naming the bad field."""
    if isinstance(source, Problem):
        return source
    if isinstance(source, dict):
        return Problem.from_dict(source, base_dir or "")
    if isinstance(source, (str, os.PathLike)):
        text = os.fspath(source)
        if text.lstrip().startswith("{"):
            return Problem.from_json(text, base_dir or "")
        try:
            with open(text, "rb") as f:
                data = f.read().decode("utf-8")
        except OSError as e:
            raise ProblemError(f"cannot read problem file '{text}': {e.strerror}") from None
        return Problem.from_json(data, base_dir if base_dir is not None else os.path.dirname(text))
    raise ProblemError(f"expected a path, a dict or JSON text, got {type(source).__name__}", "problem")


def make_problem(contacts: Iterable[Union[Contact, dict]], wrench=None, *, name: Optional[str] = None,
                 force_bounds: Optional[dict] = None, hand: Optional[dict] = None, admissible_basis=None,
                 internal_basis=None, objective: Optional[dict] = None, solver: Optional[dict] = None,
                 base_dir: str = "") -> Problem:
    """A problem from Python objects: contacts as :class:`Contact` or dicts,
    arrays as NumPy arrays or lists, the other fields as in the format."""
    data: dict = {"contacts": [c.to_dict() if isinstance(c, Contact) else c for c in contacts]}
    for key, value in (("name", name), ("wrench", wrench), ("force_bounds", force_bounds), ("hand", hand),
                       ("admissible_basis", admissible_basis), ("internal_basis", internal_basis),
                       ("objective", objective), ("solver", solver)):
        if value is not None:
            data[key] = value
    return Problem.from_dict(data, base_dir)


@dataclass(frozen=True)
class ContactForce:
    """One contact's share of a result (the format's ``contacts[i]``)."""

    normal: float
    tangential: float
    torsion: float
    weighted_tangential: float
    cone_margin: float
    force: np.ndarray  # x_i, the contact's wrench intensities


def _numbers(values) -> np.ndarray:
    """A JSON list of numbers as an array, its nulls NaN."""
    return np.array([np.nan if v is None else v for v in values], dtype=float)


class HandModel:
    """A robot hand read from a URDF (the C++ HandModel): ``joint_names``,
    ``lower_limits`` and ``upper_limits`` (NumPy arrays, radians or metres),
    ``link_pose(link, q)`` (the link frame's position and rotation in the
    URDF root's frame) and ``point_jacobian(link, point, q)`` (6 x n: the
    velocity and angular velocity, root frame, of ``point`` moving with
    ``link``, per unit joint velocity). ``q`` follows ``joint_names``."""

    def __init__(self, urdf_path: str):
        try:
            self._core = _core.HandModel.from_urdf_file(str(urdf_path))
        except RuntimeError as e:
            raise ValueError(str(e)) from None
        self.joint_names = list(self._core.joint_names)
        self.lower_limits = np.array(self._core.lower_limits, dtype=float)
        self.upper_limits = np.array(self._core.upper_limits, dtype=float)

    def _q(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float).ravel()
        if q.size != len(self.joint_names):
            raise ValueError(f"q: expected {len(self.joint_names)} joint positions, got {q.size}")
        return q

    def link_pose(self, link: str, q):
        try:
            position, rotation = self._core.link_pose(link, self._q(q))
        except RuntimeError as e:  # (an unknown link: the URDF's error, as the constructor's)
            raise ValueError(str(e)) from None
        return np.array(position), np.array(rotation)

    def point_jacobian(self, link: str, point, q) -> np.ndarray:
        try:
            return np.array(self._core.point_jacobian(link, np.asarray(point, dtype=float), self._q(q)))
        except RuntimeError as e:
            raise ValueError(str(e)) from None


@dataclass
class Gradient:
    """The derivatives of the answer's value (closure and feasibility: the
    margin; optimize: the optimal objective) with respect to the problem's
    data, from the solve's multipliers: ``position`` and ``normal`` (k x 3;
    each normal row lies in the tangent plane, the tangents turning with the
    normal), ``mu`` and ``mu_torsion`` (k), ``wrench`` (6; None for closure),
    ``force_lower`` and ``force_upper`` (m; None without bounds), ``tau_min``
    and ``tau_max`` (one per joint; None without a hand), ``joint_positions``
    (one per joint, with a hand from a URDF: through J_h(q) and the gravity
    torques, the contact points held in place). NaN where the datum
    does not exist (mu of a frictionless contact, an infinite bound).
    ``differentiable`` is False where the value has no derivative there:
    the numbers are then one subgradient."""

    position: np.ndarray
    normal: np.ndarray
    mu: np.ndarray
    mu_torsion: np.ndarray
    differentiable: bool
    wrench: Optional[np.ndarray] = None
    force_lower: Optional[np.ndarray] = None
    force_upper: Optional[np.ndarray] = None
    tau_min: Optional[np.ndarray] = None
    tau_max: Optional[np.ndarray] = None
    joint_positions: Optional[np.ndarray] = None

    @classmethod
    def from_dict(cls, g: dict) -> "Gradient":
        bounds = g.get("force_bounds")
        optional = lambda key: _numbers(g[key]) if key in g else None  # noqa: E731
        return cls(position=np.array(g["position"], dtype=float).reshape(-1, 3),
                   normal=np.array(g["normal"], dtype=float).reshape(-1, 3), mu=_numbers(g["mu"]),
                   mu_torsion=_numbers(g["mu_torsion"]), differentiable=bool(g["differentiable"]),
                   wrench=optional("wrench"), force_lower=_numbers(bounds["lower"]) if bounds else None,
                   force_upper=_numbers(bounds["upper"]) if bounds else None, tau_min=optional("tau_min"),
                   tau_max=optional("tau_max"), joint_positions=optional("joint_positions"))


class Result:
    """What an analysis found. Attributes follow the format's result keys
    (``status``, ``feasible``, ``force_closure``, ``rank``, ``margin``, ``x``,
    ``objective``, ``duality_gap``, ``equilibrium_residual``, ``tau``,
    ``certificate``, ``iterations``, ``solve_time_us``; None where the
    analysis has no such key or did not compute it), NumPy arrays for
    vectors; ``ray`` the direction of an unbounded margin, where given;
    ``method`` the interior-point method that answered; ``feasible`` and
    ``force_closure`` are None where a failed solve reached no verdict;
    ``contacts`` holds a :class:`ContactForce` per contact and ``forces`` the
    pieces of ``x`` (both empty when no ``x`` was found); ``gradient``, where
    ``gradient=True`` asked and the value was found, a :class:`Gradient`;
    ``force_vjp``, where a cotangent asked, the :class:`Gradient` of
    ``v @ x + w @ tau``; ``force_jacobian`` (and ``tau_jacobian`` with a
    hand), where ``force_jacobian=True`` asked, one :class:`Gradient` per
    component of ``x`` (of ``tau``), else empty lists."""

    def __init__(self, data: dict, problem: Problem):
        self._data = data
        self.analysis_keys = tuple(data.keys())
        self.status: str = data["status"]
        self.feasible: Optional[bool] = data.get("feasible")
        self.force_closure: Optional[bool] = data.get("force_closure")
        self.rank: Optional[int] = data.get("rank")
        self.margin: Optional[float] = data.get("margin")
        self.x = None if data["x"] is None else np.array(data["x"], dtype=float)
        self.ray = np.array(data["ray"], dtype=float) if data.get("ray") is not None else None
        self.objective: Optional[float] = data.get("objective")
        self.objective_type: Optional[str] = data.get("objective_type")
        self.duality_gap: Optional[float] = data.get("duality_gap")
        self.equilibrium_residual: Optional[float] = data.get("equilibrium_residual")
        self.tau = np.array(data["tau"], dtype=float) if "tau" in data else None
        self.certificate: Optional[dict] = data.get("certificate")
        self.iterations: int = data["iterations"]
        self.method: Optional[str] = data.get("method")  # the method that answered (None: none ran)
        self.equilibrated: bool = bool(data.get("equilibrated", False))  # that method ran on rescaled data
        self.solve_time_us: float = data["solve_time_us"]
        self.forces = [] if self.x is None else problem.split(self.x)
        self.contacts = [
            ContactForce(c["normal"], c["tangential"], c["torsion"], c["weighted_tangential"], c["cone_margin"], f)
            for c, f in zip(data["contacts"] or [], self.forces)
        ]
        self.gradient = Gradient.from_dict(data["gradient"]) if "gradient" in data else None
        self.force_vjp = Gradient.from_dict(data["force_vjp"]) if "force_vjp" in data else None
        self.force_jacobian = [Gradient.from_dict(g) for g in data.get("force_jacobian", [])]
        self.tau_jacobian = [Gradient.from_dict(g) for g in data.get("tau_jacobian", [])]

    @property
    def ok(self) -> bool:
        """The answer is yes: closure holds, or a feasible force was found."""
        return bool(self.force_closure if self.force_closure is not None else self.feasible)

    def to_dict(self) -> dict:
        """Exactly the command line's JSON for the same problem and analysis."""
        return copy.deepcopy(self._data)

    def __repr__(self) -> str:
        shown = {k: self._data[k] for k in ("status", "force_closure", "feasible", "margin", "objective") if k in self._data}
        return "Result(" + ", ".join(f"{k}={v!r}" for k, v in shown.items()) + ")"


TraceFn = Callable[[int, bool, np.ndarray, float, float], Any]


def inspect(problem: ProblemLike) -> dict:
    """``grasplmi inspect``: G, rank, singular values, null space, frames."""
    return json.loads(_core.inspect(load(problem)._core))


def _load(problem: ProblemLike, linearize: Optional[int], method: Optional[str] = None) -> Problem:
    p = load(problem)
    if linearize is not None:
        p = p.linearized(linearize)
    if method is not None:
        p = Problem(_call(_core.with_method, p._core, str(method)), p.warnings)
    return p


def _vector(v) -> Optional[np.ndarray]:
    return None if v is None else np.asarray(v, dtype=float).ravel()


def closure(problem: ProblemLike, trace: Optional[TraceFn] = None, linearize: Optional[int] = None,
            method: Optional[str] = None, gradient: bool = False, force_jacobian: bool = False,
            force_cotangent=None) -> Result:
    """Problem 1, force closure. ``trace(iteration, phase1, x, objective,
    gap)`` sees every interior-point iterate; ``linearize=N`` solves the
    N-facet pyramid LP instead (the command line's ``--linearize N``);
    ``method``: ``"automatic"`` (default), ``"primal_dual"`` or ``"barrier"``
    (the command line's ``--method``); ``gradient=True`` adds the margin's
    :class:`Gradient` (exact cones, no internal basis; the command line's
    ``--gradient``); ``force_jacobian=True`` and ``force_cotangent=v`` add
    the sensitivity of the force found (``Result.force_jacobian``,
    ``Result.force_vjp``; ``--force-jacobian``, ``--force-cotangent``)."""
    p = _load(problem, linearize, method)
    return Result(json.loads(_call(_core.closure, p._core, trace, bool(gradient), bool(force_jacobian),
                                   _vector(force_cotangent), None)), p)


def feasibility(problem: ProblemLike, trace: Optional[TraceFn] = None, linearize: Optional[int] = None,
                method: Optional[str] = None, gradient: bool = False, force_jacobian: bool = False,
                force_cotangent=None, tau_cotangent=None) -> Result:
    """Problem 2, force feasibility (cones, effort limits, force bounds);
    ``gradient=True`` adds the margin's :class:`Gradient`; the sensitivity
    of the force as :func:`closure`'s, ``tau_cotangent=w`` adding
    ``w @ tau``'s with a hand."""
    p = _load(problem, linearize, method)
    return Result(json.loads(_call(_core.feasibility, p._core, trace, bool(gradient), bool(force_jacobian),
                                   _vector(force_cotangent), _vector(tau_cotangent))), p)


def _weights(weights) -> list:
    if weights is None:
        return []
    if np.isscalar(weights):
        return [float(weights)]
    return [float(w) for w in np.asarray(weights, dtype=float).ravel()]


def optimize(problem: ProblemLike, objective: Optional[str] = None, weights=None,
             trace: Optional[TraceFn] = None, linearize: Optional[int] = None, method: Optional[str] = None,
             gradient: bool = False, force_jacobian: bool = False, force_cotangent=None,
             tau_cotangent=None) -> Result:
    """Problem 3, force optimization. ``objective``: one of
    :data:`OBJECTIVES` (default: the problem's, else ``maxdet_all``);
    ``weights``: the d_i, one number or one per contact; ``gradient=True``
    adds the optimal objective's :class:`Gradient`; the sensitivity of the
    force as :func:`feasibility`'s."""
    p = _load(problem, linearize, method)
    return Result(json.loads(_call(_core.optimize, p._core, objective or "", _weights(weights), trace,
                                   bool(gradient), bool(force_jacobian), _vector(force_cotangent),
                                   _vector(tau_cotangent))), p)


@dataclass
class Trajectory:
    """The section V.C motion: ``summary`` is the command line's JSON
    report; per step (the start first) ``angle_deg``, ``status``, ``x``
    (steps x m), ``normal``, ``tangential``, ``torsion`` (steps x k),
    ``objective`` and ``iterations``."""

    summary: dict
    angle_deg: np.ndarray
    status: list
    x: np.ndarray
    normal: np.ndarray
    tangential: np.ndarray
    torsion: np.ndarray
    objective: np.ndarray
    iterations: np.ndarray
    problem: Problem = field(repr=False)

    def to_dict(self) -> dict:
        return copy.deepcopy(self.summary)


def trajectory(problem: ProblemLike, steps: int = 100, step_deg: float = 1.8, increments=None,
               wrench_frame: str = "world", objective: Optional[str] = None, weights=None,
               linearize: Optional[int] = None) -> Trajectory:
    """``grasplmi trajectory``: the object turns about z, the contacts slide
    by ``increments`` of their sphere coordinates per step (default: the
    paper's), and the force optimization is re-solved warm-started."""
    if wrench_frame not in ("world", "object"):
        raise ProblemError(f"expected world or object, got {wrench_frame!r}", "wrench_frame")
    p = _load(problem, linearize)
    inc = None if increments is None else [float(v) for v in np.asarray(increments, dtype=float).ravel()]
    summary, s = _call(_core.trajectory, p._core, objective or "", _weights(weights), int(steps), float(step_deg), inc,
                       wrench_frame == "world")
    return Trajectory(json.loads(summary), s["angle_deg"], list(s["status"]), s["x"], s["normal"], s["tangential"],
                      s["torsion"], s["objective"], s["iterations"].astype(int), p)


def batch(problems: Iterable[ProblemLike], analysis: str = "optimize", threads: int = 0,
          linearize: Optional[int] = None) -> list:
    """Solves many problems on ``threads`` workers (0: every core), the GIL
    released; results in input order. ``optimize`` uses each problem's own
    objective."""
    loaded = [_load(p, linearize) for p in problems]
    texts = _call(_core.batch, [p._core for p in loaded], analysis, int(threads))
    return [Result(json.loads(t), p) for t, p in zip(texts, loaded)]
