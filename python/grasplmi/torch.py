"""Differentiable grasp analysis for PyTorch.

The closure margin, the feasibility margin and the min_normal optimum of
exact-cone grasps as functions of batched contact positions, normals and
friction coefficients, with exact gradients from the solves' multipliers
(``gradient=True``; docs/design.md, "Gradients")::

    import torch, grasplmi.torch as gt
    p = torch.tensor(..., dtype=torch.float64, requires_grad=True)   # (B, k, 3)
    margin = gt.closure_margin(template, p, normals, mu)              # (B,)
    margin.sum().backward()                                           # p.grad

``template`` is a problem (a path, dict or :class:`grasplmi.Problem`) that
gives everything but the varied data: the contact models, ``mu_torsion``,
the wrench and the force bounds. Each contact's frame is built from the
given normal alone (the format's rule), so the value must not depend on the
tangents: templates with a finite bound on a tangential component (for the
feasibility margin and min_normal; the closure has no bounds), a hand (whose
Jacobian moves with the contacts), an internal basis or linearized cones are
refused. Normals need not be unit vectors: the value depends on
their direction, and so does the gradient (orthogonal to each normal).

Where a problem has no value (no closure margin at rank < 6, a failed
solve) its entry and its gradient are NaN. Where the value is not
differentiable (the result's ``differentiable`` flag) the gradient is one
subgradient; ``differentiable=True`` returns the flags as a second,
boolean tensor.
"""
import copy
from typing import Optional

import numpy as np
import torch

from . import ProblemError, closure, feasibility, load, optimize

__all__ = ["closure_margin", "feasibility_margin", "min_normal"]

_TANGENTIAL = {"point_friction": (0, 1), "soft_elliptic": (0, 1), "soft_linear": (0, 1), "frictionless": ()}
_SIZES = {"frictionless": 1, "point_friction": 3, "soft_elliptic": 4, "soft_linear": 4}


def _template(problem, kind: str) -> dict:
    data = load(problem).to_dict()
    for key, why in (("internal_basis", "it is data apart from the contacts"),
                     ("admissible_basis", "it is written in the contact frames' components, which the normal alone "
                                          "does not fix"),
                     ("hand", "its Jacobian moves with the contacts"),
                     ("linearize", "a pyramid's value depends on the tangent frames")):
        if data.get(key):
            raise ProblemError(f"grasplmi.torch takes no {key}: {why}", key)
    # (the closure has no bounds; to_dict writes both sides out, an entry a component, null: none)
    bounds = data.get("force_bounds") if kind != "closure" else None
    if bounds:
        at = 0
        for c in data["contacts"]:
            for t in _TANGENTIAL[c["model"]]:
                if any(bounds[side][at + t] is not None and np.isfinite(bounds[side][at + t])
                       for side in ("lower", "upper")):
                    raise ProblemError("grasplmi.torch takes no finite bound on a tangential component: the value "
                                       "would depend on the tangents, which the normal alone does not fix",
                                       "force_bounds")
            at += _SIZES[c["model"]]
    return data


def _as_batch(positions, normals, mu):
    if positions.dim() == 2:
        return positions.unsqueeze(0), normals.unsqueeze(0), mu.unsqueeze(0), True
    return positions, normals, mu, False


def _solve_all(kind: str, data: dict, positions: np.ndarray, normals: np.ndarray, mu: np.ndarray,
               weights: Optional[list]):
    """Values, gradients (position, normal, mu) and flags of each grasp of the batch."""
    batch, k = positions.shape[:2]
    if len(data["contacts"]) != k:
        raise ProblemError(f"the template has {len(data['contacts'])} contacts, the tensors {k}", "positions")
    value = np.full(batch, np.nan)
    d_position = np.full((batch, k, 3), np.nan)
    d_normal = np.full((batch, k, 3), np.nan)
    d_mu = np.full((batch, k), np.nan)
    flags = np.zeros(batch, dtype=bool)
    for b in range(batch):
        problem = copy.deepcopy(data)
        for i, c in enumerate(problem["contacts"]):
            for key in ("tangent", "sphere", "frame", "t1", "t2"):
                c.pop(key, None)
            c["position"] = positions[b, i].tolist()
            c["normal"] = normals[b, i].tolist()
            if c["model"] != "frictionless":
                c["mu"] = float(mu[b, i])
        if kind == "closure":
            r = closure(problem, gradient=True)
        elif kind == "feasibility":
            r = feasibility(problem, gradient=True)
        else:
            r = optimize(problem, "min_normal", weights, gradient=True)
        v = r.objective if kind == "min_normal" else r.margin
        if v is None or r.gradient is None:
            continue
        g = r.gradient
        value[b] = v
        d_position[b] = g.position
        # (the value sees the normal's direction only: its rows, orthogonal
        # to the unit normal, over the given vector's length)
        d_normal[b] = g.normal / np.linalg.norm(normals[b], axis=1)[:, None]
        d_mu[b] = np.nan_to_num(g.mu, nan=0.0)  # (a frictionless contact ignores its mu)
        flags[b] = g.differentiable
    return value, d_position, d_normal, d_mu, flags


class _Value(torch.autograd.Function):
    @staticmethod
    def forward(ctx, positions, normals, mu, kind, data, weights):
        as_numpy = [t.detach().cpu().to(torch.float64).numpy() for t in (positions, normals, mu)]
        value, dp, dn, dmu, flags = _solve_all(kind, data, *as_numpy, weights)
        like = dict(dtype=positions.dtype, device=positions.device)
        ctx.save_for_backward(torch.as_tensor(dp, **like), torch.as_tensor(dn, **like), torch.as_tensor(dmu, **like))
        out_flags = torch.as_tensor(flags, device=positions.device)
        ctx.mark_non_differentiable(out_flags)
        return torch.as_tensor(value, **like), out_flags

    @staticmethod
    def backward(ctx, grad_value, _grad_flags):
        dp, dn, dmu = ctx.saved_tensors
        g = grad_value[:, None]
        return g[:, :, None] * dp, g[:, :, None] * dn, g * dmu, None, None, None


def _apply(kind, template, positions, normals, mu, weights, differentiable):
    data = _template(template, kind)
    p, n, m, single = _as_batch(positions, normals, mu)
    if p.shape != n.shape or p.shape[-1] != 3 or m.shape != p.shape[:-1]:
        raise ProblemError(f"expected positions and normals (B, k, 3) and mu (B, k), got {tuple(positions.shape)}, "
                           f"{tuple(normals.shape)} and {tuple(mu.shape)}", "positions")
    value, flags = _Value.apply(p, n, m, kind, data, weights)
    if single:
        value, flags = value[0], flags[0]
    return (value, flags) if differentiable else value


def closure_margin(template, positions: torch.Tensor, normals: torch.Tensor, mu: torch.Tensor,
                   differentiable: bool = False):
    """The closure margin (``grasplmi.closure``'s ``margin``) of each grasp:
    ``positions`` and ``normals`` (B, k, 3) or (k, 3), ``mu`` (B, k) or (k,)."""
    return _apply("closure", template, positions, normals, mu, None, differentiable)


def feasibility_margin(template, positions: torch.Tensor, normals: torch.Tensor, mu: torch.Tensor,
                       differentiable: bool = False):
    """The feasibility margin (``grasplmi.feasibility``'s ``margin``) of each
    grasp holding the template's wrench within its bounds."""
    return _apply("feasibility", template, positions, normals, mu, None, differentiable)


def min_normal(template, positions: torch.Tensor, normals: torch.Tensor, mu: torch.Tensor, weights=1.0,
               differentiable: bool = False):
    """The min_normal optimum (``grasplmi.optimize(..., "min_normal",
    weights)``'s ``objective``) of each grasp."""
    w = [float(weights)] if np.isscalar(weights) else [float(x) for x in np.asarray(weights, dtype=float).ravel()]
    return _apply("min_normal", template, positions, normals, mu, w, differentiable)
