"""The robustness claims a certificate may carry (``evidence["robustness"]``), and their re-check.

What each claim proves is derived in ``docs/theory.md``, "Robustness" (R.1-R.3); the check
recomputes it from the grasp and the stored atoms or direction with closed forms and Qhull only:

- ``radius``: every ``g'`` with ``d(g, g') < radius`` keeps ``g``'s sign, from the Minkowski-sum
  polytope's atoms (stable grasps: ``min_F b_F / K(u_F)``, R.2) or from a witness direction
  ``u`` (unstable grasps: ``-max_i h_i(u) / K(u)``);
- ``box``: every grasp in the box is force closure (``holds``) with ``q >= q_worst_lower``, and
  so is every grasp in the box scaled by ``scale`` (R.3), from the union polytope's atoms (and,
  for ``q_worst_lower`` under a metric other than L1, the metric's own polytope).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .. import norm_bounds
from ..errors import InvalidArgumentError
from ..grasp import Grasp
from ..model import Atoms, Model, frames_of
from ..model.perturbation import (
    box_norm,
    contact_values,
    radius_norm,
    sum_model,
    union_model,
    weighted_frames,
)
from ..model.scale import arms
from ..tolerances import tol


def atoms_to_json(atoms: Atoms) -> dict[str, Any]:
    """An inner polytope's atoms as JSON lists."""
    return {
        "contact": [int(c) for c in atoms.contact],
        "angle": [float(a) for a in atoms.angle],
        "elevation": None if atoms.elevation is None else [float(e) for e in atoms.elevation],
        "group": None if atoms.group is None else [int(k) for k in atoms.group],
    }


def atoms_from_json(data: Any, m: int, field: str) -> Atoms:
    """Atoms read back, checked: indices of existing contacts, finite angles, equal lengths."""
    if not isinstance(data, Mapping) or not {"contact", "angle"} <= set(data):
        raise InvalidArgumentError(field, "must hold the atoms' contact and angle lists")
    try:
        contact = np.asarray(data["contact"], dtype=np.int64)
        angle = np.asarray(data["angle"], dtype=float)
        elevation = None if data.get("elevation") is None else np.asarray(data["elevation"], float)
        group = None if data.get("group") is None else np.asarray(data["group"], dtype=np.int64)
    except (TypeError, ValueError):
        raise InvalidArgumentError(field, "atoms must be lists of numbers") from None
    k = len(contact)
    if contact.ndim != 1 or angle.shape != (k,) or k == 0:
        raise InvalidArgumentError(field, "contact and angle must be lists of the same length")
    for name, arr in (("elevation", elevation), ("group", group)):
        if arr is not None and arr.shape != (k,):
            raise InvalidArgumentError(field, f"{name} must have one entry per atom")
    if np.any(contact < 0) or np.any(contact >= m) or not np.all(np.isfinite(angle)):
        raise InvalidArgumentError(field, "atoms name contacts that do not exist or angles NaN")
    if elevation is not None and not np.all(np.isfinite(elevation)):
        raise InvalidArgumentError(field, "elevations must be finite")
    if group is not None and (np.any(group < 0) or np.any(np.diff(group) < 0)):
        raise InvalidArgumentError(field, "groups must be non-negative and in order")
    return Atoms(contact, angle, elevation, group)


def radius_from_witness(g: Grasp, model: Model, u: np.ndarray) -> float:
    """``-max_i h_i(u) / K(u)`` for a unit ``u``: an unstable grasp stays so within it (R.2)."""
    batch = g.as_batch()
    arm = arms(batch, model)[0]
    twist = batch.contact_torsion[0] * model.torque_scale
    h = contact_values(g.normals, arm, batch.contact_mu[0], twist, u[None, :])
    k = float(radius_norm(batch, model, u[None, None, :])[0, 0])
    return float(-np.max(h) / k) if k > 0 else -np.inf


def radius_bound(g: Grasp, model: Model, atoms: Atoms, weights: np.ndarray) -> float:
    """``min_F b_F / K_w(u_F)`` of the polytope of ``⊕ w_i conv({0} ∪ W_i)`` named by ``atoms``
    (R.2), for positive ``weights`` ``(m,)``."""
    batch = g.as_batch()
    frames = weighted_frames(frames_of(batch, sum_model(model)), weights)
    quotient, _ = norm_bounds.recheck(
        frames, atoms, lambda u: radius_norm(batch, model, u[None], weights)[0]
    )
    return quotient


def check_weights(data: Any, m: int) -> np.ndarray:
    """Stored weights: ``m`` finite positive numbers."""
    try:
        w = np.asarray(data, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgumentError("radius", "weights must be numbers") from None
    if w.shape != (m,) or not np.all(np.isfinite(w)) or not np.all(w > 0):
        raise InvalidArgumentError("radius", f"weights must be {m} finite positive numbers")
    return w


def box_sizes_valid(sizes: Mapping[str, float]) -> bool:
    """A box R.3 speaks of: finite sizes >= 0, the angle below pi, the friction loss below 1 (a
    negative size would shrink ``K_box`` and let a false claim re-check)."""
    values = np.array(list(sizes.values()), dtype=float)
    return bool(
        np.all(np.isfinite(values))
        and np.all(values >= 0)
        and sizes["normal"] < np.pi
        and sizes["friction"] < 1.0
    )


def box_chord(normal: float) -> float:
    """The chord ``|n - n'| = 2 sin(theta / 2)`` of a normal turned by at most ``theta``."""
    return 2.0 * float(np.sin(min(normal, np.pi) / 2.0))


def box_margins(
    g: Grasp, model: Model, atoms: Atoms, box: Mapping[str, float], scale: float, union: bool
) -> float:
    """``min_F b_F - c K_box(u_F)`` of the polytope named by ``atoms`` for the box scaled by
    ``scale``: the union polytope (``c = 1``, force closure) or the metric's own
    (``c = drop_count``, its worst value) (R.3)."""
    batch = g.as_batch()
    use = union_model(model) if union else model
    frames = frames_of(batch, use)
    count = 1 if union else use.rule.drop_count(g.m)
    chord = box_chord(scale * box["normal"])
    shift = scale * (box["position"] + box["com"])
    friction = min(scale * box["friction"], 1.0)

    def norm(u: np.ndarray) -> np.ndarray:
        return np.asarray(count * box_norm(batch, model, u[None], chord, shift, friction)[0])

    _, difference = norm_bounds.recheck(frames, atoms, norm)
    return difference


def check_robustness(g: Grasp, model: Model, claim: Any) -> dict[str, bool]:
    """Each robustness claim re-checked (``True`` when it holds); a malformed claim fails."""
    out: dict[str, bool] = {}
    if not isinstance(claim, Mapping):
        return {"robustness evidence": False}
    try:
        radius = claim.get("radius")
        if radius is not None:
            value = float(radius["lower"])
            if radius.get("witness") is not None:
                u = np.asarray(radius["witness"], dtype=float)
                ok = u.shape == (6,) and abs(float(np.linalg.norm(u)) - 1.0) <= tol.unit
                out["radius (witness)"] = ok and norm_bounds.agrees(
                    value, radius_from_witness(g, model, u / np.linalg.norm(u))
                )
            else:
                atoms = atoms_from_json(radius["atoms"], g.m, "radius")
                weights = check_weights(radius["weights"], g.m)
                out["radius (polytope)"] = norm_bounds.agrees(
                    value, radius_bound(g, model, atoms, weights)
                )
        box = claim.get("box")
        if box is not None:
            sizes = {k: float(box[k]) for k in ("position", "normal", "friction", "com")}
            if not box_sizes_valid(sizes) or box.get("holds") not in (True, False, None):
                return {"robustness evidence": False}
            atoms = atoms_from_json(box["atoms"], g.m, "box")
            if box.get("holds") is True:
                out["box holds"] = box_margins(g, model, atoms, sizes, 1.0, True) > 0
            if box.get("scale") is not None and not float(box["scale"]) >= 0:
                return {"robustness evidence": False}  # 0 claims nothing; below 0 or NaN is void
            if box.get("scale") is not None and float(box["scale"]) > 0:
                out["box scale"] = (
                    box_margins(g, model, atoms, sizes, float(box["scale"]), True) > 0
                )
            if box.get("q_worst_lower") is not None:
                own = box.get("metric_atoms")
                model.rule.drop_count(g.m)  # a metric without R.3's bound states no worst q
                if own is None:
                    recomputed = box_margins(g, model, atoms, sizes, 1.0, True)
                else:
                    own_atoms = atoms_from_json(own, g.m, "box")
                    recomputed = box_margins(g, model, own_atoms, sizes, 1.0, False)
                out["box q_worst_lower"] = recomputed > 0 and norm_bounds.agrees(
                    float(box["q_worst_lower"]), recomputed
                )
    except (KeyError, TypeError, ValueError, InvalidArgumentError, NotImplementedError):
        return {"robustness evidence": False}
    return out
