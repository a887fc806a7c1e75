"""grasplmi.torch: the margins and the min_normal optimum as autograd
functions, checked by torch.autograd.gradcheck in double precision (central
differences of the forward pass itself) and against the library's own
gradient."""
import numpy as np
import pytest
import torch

import grasplmi
import grasplmi.torch as gt


def grasp(seed, models):
    """Contacts around the origin, normals roughly inward (unnormalized:
    the value sees directions only), random mu: a template and its tensors."""
    rng = np.random.default_rng(seed)
    contacts, positions, normals, mu = [], [], [], []
    for model in models:
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        p = (0.6 + 0.4 * rng.uniform()) * d
        n = 1.7 * (-d + 0.3 * rng.normal(size=3))
        c = {"model": model, "position": p.tolist(), "normal": n.tolist()}
        if model != "frictionless":
            c["mu"] = float(rng.uniform(0.3, 0.9))
        if model.startswith("soft"):
            c["mu_torsion"] = float(rng.uniform(0.05, 0.3))
        contacts.append(c)
        positions.append(p)
        normals.append(n)
        mu.append(c.get("mu", 0.0))
    as_tensor = lambda a: torch.tensor(np.array(a), dtype=torch.float64, requires_grad=True)  # noqa: E731
    template = {"contacts": contacts, "wrench": (0.3 * rng.normal(size=6)).tolist(),
                "force_bounds": {"lower": -3, "upper": 3}}
    return template, as_tensor(positions), as_tensor(normals), as_tensor(mu)


MODELS = [["point_friction"] * 4, ["soft_elliptic", "point_friction", "soft_elliptic", "point_friction"]]


@pytest.mark.parametrize("function", [gt.closure_margin, gt.feasibility_margin, gt.min_normal])
@pytest.mark.parametrize("models", MODELS)
def test_gradcheck_in_double_precision(function, models):
    for seed in range(10):  # (the first grasp of a few that is differentiable, closure and feasible)
        template, p, n, mu = grasp(seed, models)
        if function is not gt.closure_margin:  # (no tangential bounds: only the normal forces' are kept)
            upper = []
            for c in template["contacts"]:
                upper += [None, None, 3.0] + ([None] if c["model"].startswith("soft") else [])
            template["force_bounds"] = {"lower": None, "upper": upper}
        _, flag = function(template, p, n, mu, differentiable=True)
        if bool(flag):
            break
    assert bool(flag)
    assert torch.autograd.gradcheck(lambda a, b, c: function(template, a, b, c), (p, n, mu), eps=1e-6, atol=1e-6,
                                    rtol=1e-4)


def test_batches_agree_with_the_library_one_by_one():
    rows = [grasp(seed, MODELS[1]) for seed in (1, 2, 3)]
    template = rows[0][0]
    p = torch.stack([r[1] for r in rows]).detach().requires_grad_(True)
    n = torch.stack([r[2] for r in rows]).detach().requires_grad_(True)
    mu = torch.stack([r[3] for r in rows]).detach().requires_grad_(True)
    margins = gt.closure_margin(template, p, n, mu)
    assert margins.shape == (3,)
    margins.sum().backward()
    for b in range(3):
        one = dict(template, contacts=[dict(c, position=p[b, i].tolist(), normal=n[b, i].tolist(), mu=float(mu[b, i]))
                                       for i, c in enumerate(template["contacts"])])
        r = grasplmi.closure(one, gradient=True)
        assert margins[b].item() == pytest.approx(r.margin, abs=1e-9)
        assert np.allclose(p.grad[b].numpy(), r.gradient.position, atol=1e-9)
        # the normal's rows over the given normal's length (the value sees its direction)
        lengths = np.linalg.norm(n[b].detach().numpy(), axis=1)[:, None]
        assert np.allclose(n.grad[b].numpy(), r.gradient.normal / lengths, atol=1e-9)


def test_refusals_name_the_field():
    template, p, n, mu = grasp(0, MODELS[0])
    with pytest.raises(grasplmi.ProblemError, match="tangential"):
        gt.feasibility_margin(template, p, n, mu)  # (bounds of +-3 on every component)
    gt.closure_margin(template, p, n, mu)  # (the closure has no bounds: accepted)
    with pytest.raises(grasplmi.ProblemError, match="contacts"):
        gt.closure_margin(template, p[:3], n[:3], mu[:3])
    with pytest.raises(grasplmi.ProblemError, match="internal_basis"):
        gt.closure_margin(dict(template, internal_basis=np.eye(12)[:, :6].tolist()), p, n, mu)


def test_a_basis_in_the_contact_frames_is_refused():
    # (an admissible basis is written in the frames' components, which the
    # normal alone does not fix: an attack found wrong normal gradients)
    template, p, n, mu = grasp(0, MODELS[0])
    basis = np.eye(12)[:, 1:].tolist()
    with pytest.raises(grasplmi.ProblemError, match="admissible_basis"):
        gt.closure_margin(dict(template, admissible_basis=basis), p, n, mu)
