"""Hypothesis strategies for grasps where implementations of ``Q`` break, built by construction.

Each strategy draws a ``Grasp`` (inward normals, hard contacts, one ``mu``) whose truth is
known or easy to certify, from a few parameters that Hypothesis can shrink:

* ``generic``: the paper's ``D(2)`` (contacts in ``B(2)``, normals uniform), ``m = 3 .. 5``;
* ``inward``: normals roughly at the centre, often force closure;
* ``near_critical``: friction just below or above the value where force closure starts.  Contacts
  on ``k >= 3`` rays of a plane that positively span it, at one height, normals tilted out of the
  plane by ``alpha``: force closure holds exactly when ``mu > tan(alpha)`` (inward horizontal forces
  balance; below it every force pushes up), and ``mu = tan(alpha)(1 +- 10^-e)``; half of them have
  their rays at multiples of ``pi / 4`` and no rotation, where the paper's 8-gon has a vertex in the
  critical direction (an 8-edge implementation is then near-critical too);
* ``pinch``: two contacts squeezing along their joining line (``q = 0`` with nothing else; exact
  in floating point when the axis is a coordinate axis) plus up to two more contacts;
* ``tangent``: some normals nearly tangent to the surface (within ``10^-e`` of grazing);
* ``symmetric``: regular polygons and polyhedra (tetrahedron, octahedron, cube) with exactly
  inward normals, where facets come in symmetric families;
* ``far_com``: the centre of mass ``10 .. 10^6`` away from the contacts;
* ``units``: a grasp in other units, scaled by ``10^-4 .. 10^5``;
* ``two_contacts``: ``m = 2`` (``Q = 0`` always for hard contacts).

``STRATEGIES`` maps the names to the strategies; the transforms (``translated``, ``rotated``,
``relabelled``, ``with_friction``) are the invariances every correct ``Q`` has.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
from hypothesis import strategies as st

from ..grasp import Grasp

_FRICTION = st.floats(0.1, 2.0, allow_nan=False)


@st.composite
def unit_vectors(draw: Any, min_z: float = -1.0) -> np.ndarray:
    """A unit vector of R^3: ``z`` uniform in ``[min_z, 1]`` and an azimuth (area-uniform for
    ``min_z = -1``).  The one definition, which the test suite's strategies use too."""
    z = draw(st.floats(min_z, 1.0, allow_nan=False))
    phi = draw(st.floats(0.0, 2.0 * math.pi, allow_nan=False))
    s = math.sqrt(max(0.0, 1.0 - z * z))
    v = np.array([s * math.cos(phi), s * math.sin(phi), z])
    return v / np.linalg.norm(v)


@st.composite
def points_in_ball(draw: Any, r: float = 2.0) -> np.ndarray:
    """A point of the closed ball ``B(r)``: a direction times a radius in ``[0, r]``."""
    return draw(unit_vectors()) * draw(st.floats(0.0, r, allow_nan=False))


@st.composite
def rotations(draw: Any) -> np.ndarray:
    """A rotation matrix from a drawn quaternion (the identity for a tiny draw)."""
    q = np.array([draw(st.floats(-1.0, 1.0, allow_nan=False)) for _ in range(4)])
    norm = float(np.linalg.norm(q))
    if norm < 1e-3:
        return np.eye(3)
    w, x, y, z = q / norm
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _grasp(contacts: Any, normals: Any, mu: float, com: Any = (0.0, 0.0, 0.0)) -> Grasp:
    n = np.asarray(normals, dtype=float)
    return Grasp(np.asarray(contacts, dtype=float), n / np.linalg.norm(n, axis=1)[:, None], mu, com)


@st.composite
def generic(draw: Any, m: int | None = None) -> Grasp:
    """``D(2)``: contacts uniform-ish in ``B(2)``, normals uniform, ``z`` in ``B(0.5)``."""
    k = draw(st.integers(3, 5)) if m is None else m
    z = draw(points_in_ball(0.5))
    contacts = [draw(points_in_ball(2.0)) + z for _ in range(k)]
    normals = [draw(unit_vectors()) for _ in range(k)]
    return _grasp(contacts, normals, draw(_FRICTION), z)


@st.composite
def inward(draw: Any, m: int | None = None) -> Grasp:
    """Contacts at radius ``0.5 .. 2`` around ``z``, normals at ``z`` tilted by up to 0.6."""
    k = draw(st.integers(3, 5)) if m is None else m
    z = draw(points_in_ball(0.5))
    noise = draw(st.floats(0.0, 0.6))
    contacts, normals = [], []
    for _ in range(k):
        d = draw(unit_vectors())
        contacts.append(z + d * draw(st.floats(0.5, 2.0)))
        normals.append(-d + noise * draw(unit_vectors()))
    normals = [v if np.linalg.norm(v) > 1e-3 else -contacts[i] for i, v in enumerate(normals)]
    return _grasp(contacts, normals, draw(st.floats(0.2, 1.5)), z)


@st.composite
def near_critical(draw: Any) -> Grasp:
    """Force closure exactly when ``mu > tan(alpha)``; ``mu = tan(alpha)(1 +- 10^-e)``."""
    k = draw(st.integers(3, 5))
    alpha = draw(st.floats(0.05, 1.3))
    aligned = draw(st.booleans())
    if aligned:  # rays at multiples of pi / 4: the paper's 4- and 8-gons have a vertex in the
        # critical direction, so their polytopes miss the origin by about as little as S does
        phi = [math.pi / 4 * j for j in draw(st.sampled_from(_RAYS))]
    else:  # gaps below pi: the rays span the plane positively
        phi = [2 * math.pi * j / k + draw(st.floats(-0.4, 0.4)) * math.pi / k for j in range(k)]
    height = draw(st.floats(-1.0, 1.0))
    contacts, normals = [], []
    for a in phi:
        u = np.array([math.cos(a), math.sin(a), 0.0])
        contacts.append(draw(st.floats(0.3, 2.0)) * u + np.array([0.0, 0.0, height]))
        normals.append(-math.cos(alpha) * u + np.array([0.0, 0.0, math.sin(alpha)]))
    side = draw(st.sampled_from([-1.0, 1.0]))
    mu = math.tan(alpha) * (1.0 + side * 10.0 ** -draw(st.integers(2, 9)))
    R = np.eye(3) if aligned else draw(rotations())
    shift = draw(points_in_ball(2.0))
    com = draw(points_in_ball(1.0))
    return _grasp(np.array(contacts) @ R.T + shift, np.array(normals) @ R.T, mu, com + shift)


#: Rays at multiples of pi / 4 whose gaps are below pi (they span the plane positively).
_RAYS = [(0, 3, 5), (0, 2, 5), (0, 3, 6), (1, 4, 6), (0, 2, 4, 6), (0, 3, 4, 6)]


@st.composite
def pinch(draw: Any) -> Grasp:
    """An antipodal pinch (exact when its axis is a coordinate axis) and 0 to 2 more contacts."""
    if draw(st.booleans()):
        axis = np.eye(3)[draw(st.integers(0, 2))]
    else:
        axis = draw(unit_vectors())
    centre = draw(points_in_ball(1.0))
    half = draw(st.floats(0.2, 1.0))
    contacts, normals = [centre + half * axis, centre - half * axis], [-axis, axis]
    for _ in range(draw(st.integers(0, 2))):
        contacts.append(draw(points_in_ball(2.0)))
        normals.append(draw(unit_vectors()))
    return _grasp(contacts, normals, draw(_FRICTION))


@st.composite
def tangent(draw: Any) -> Grasp:
    """Contacts on a sphere, some normals within ``10^-e`` of tangent to it."""
    k = draw(st.integers(3, 5))
    grazing = [draw(st.booleans()) for _ in range(k)]
    grazing[0] = True
    contacts, normals = [], []
    for graze in grazing:
        d = draw(unit_vectors())
        other = draw(unit_vectors())
        t = np.cross(d, other)
        if np.linalg.norm(t) < 1e-6:
            t = np.cross(d, np.eye(3)[int(np.argmin(np.abs(d)))])
        t = t / np.linalg.norm(t)
        contacts.append(d * draw(st.floats(0.5, 2.0)))
        if graze:
            beta = math.pi / 2 - 10.0 ** -draw(st.integers(2, 9))
            normals.append(-math.cos(beta) * d + math.sin(beta) * t)
        else:
            normals.append(-d)
    return _grasp(contacts, normals, draw(st.floats(0.2, 2.0)))


_TETRAHEDRON = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]]) / math.sqrt(3.0)
_OCTAHEDRON = np.concatenate([np.eye(3), -np.eye(3)])
_CUBE = np.array([[x, y, z] for x in (1, -1) for y in (1, -1) for z in (1, -1)]) / math.sqrt(3.0)


@st.composite
def symmetric(draw: Any) -> Grasp:
    """A regular polygon (normals possibly tilted out of its plane) or polyhedron, inward."""
    shape = draw(st.sampled_from(["polygon", "tetrahedron", "octahedron", "cube"]))
    radius = draw(st.floats(0.5, 2.0))
    if shape == "polygon":
        k = draw(st.integers(3, 6))
        angle = 2 * np.pi * np.arange(k) / k
        u = np.stack([np.cos(angle), np.sin(angle), np.zeros(k)], axis=1)
        tilt = draw(st.sampled_from([0.0, 0.3, 0.7]))
        normals = -math.cos(tilt) * u + math.sin(tilt) * np.array([0.0, 0.0, 1.0])
        return _grasp(radius * u, normals, draw(_FRICTION))
    u = {"tetrahedron": _TETRAHEDRON, "octahedron": _OCTAHEDRON, "cube": _CUBE}[shape]
    return _grasp(radius * u, -u, draw(_FRICTION))


@st.composite
def far_com(draw: Any) -> Grasp:
    """A grasp whose centre of mass is ``10 .. 10^6`` away from its contacts."""
    g = draw(st.one_of(inward(), generic()))
    away = draw(unit_vectors()) * 10.0 ** draw(st.floats(1.0, 6.0))
    return Grasp(g.contacts, g.normals, g.mu, g.center_of_mass + away)


@st.composite
def units(draw: Any) -> Grasp:
    """A grasp in other units: contacts and centre of mass scaled by ``10^-4 .. 10^5``."""
    g = draw(st.one_of(inward(), generic(), pinch()))
    s = 10.0 ** draw(st.integers(-4, 5))
    return Grasp(s * g.contacts, g.normals, g.mu, s * g.center_of_mass)


@st.composite
def two_contacts(draw: Any) -> Grasp:
    """Two contacts (``Q = 0`` for hard contacts): random, or nearly antipodal."""
    if draw(st.booleans()):
        return draw(generic(m=2))
    axis = draw(unit_vectors())
    tilt = draw(unit_vectors()) * draw(st.floats(0.0, 0.3))
    return _grasp([axis, -axis], [-axis + tilt, axis - tilt], draw(_FRICTION))


STRATEGIES: dict[str, Callable[[], st.SearchStrategy[Grasp]]] = {
    "generic": generic,
    "inward": inward,
    "near_critical": near_critical,
    "pinch": pinch,
    "tangent": tangent,
    "symmetric": symmetric,
    "far_com": far_com,
    "units": units,
    "two_contacts": two_contacts,
}
#: The strategies the invariances draw from (not ``units`` and ``far_com``: there round-off
#: alone moves an honest value by more than a small tolerance).
INVARIANCE_BASE = ("generic", "inward", "near_critical", "pinch", "tangent", "symmetric")


def any_grasp(names: tuple[str, ...] = INVARIANCE_BASE) -> st.SearchStrategy[Grasp]:
    return st.one_of([STRATEGIES[name]() for name in names])


# --- the invariances ---------------------------------------------------------------------------


def translated(g: Grasp, t: np.ndarray) -> Grasp:
    """The whole grasp moved by ``t`` (contacts and centre of mass): ``Q`` is unchanged."""
    return Grasp(g.contacts + t, g.normals, g.mu, g.center_of_mass + t)


def rotated(g: Grasp, R: np.ndarray) -> Grasp:
    """The whole grasp rotated by ``R`` about its centre of mass: ``Q`` is unchanged (an
    ``l``-edge discretisation by at most ``Err(r, l)``: its polygons turn with ``R(n)``)."""
    z = g.center_of_mass
    return Grasp((g.contacts - z) @ R.T + z, g.normals @ R.T, g.mu, z)


def relabelled(g: Grasp, order: list[int]) -> Grasp:
    """The contacts listed in another order: ``Q`` is unchanged."""
    idx = np.asarray(order)
    mu = g.mu if np.ndim(g.mu) == 0 else np.asarray(g.mu)[idx]
    return Grasp(g.contacts[idx], g.normals[idx], mu, g.center_of_mass)


def with_friction(g: Grasp, factor: float) -> Grasp:
    """``mu`` multiplied by ``factor >= 1``: ``Q`` cannot decrease (the cones only grow)."""
    return Grasp(g.contacts, g.normals, np.asarray(g.mu) * factor, g.center_of_mass)


@st.composite
def translations(draw: Any) -> tuple[Grasp, np.ndarray]:
    g = draw(any_grasp())
    return g, draw(unit_vectors()) * 10.0 ** draw(st.floats(-2.0, 3.0))


@st.composite
def rigid_rotations(draw: Any) -> tuple[Grasp, np.ndarray]:
    return draw(any_grasp()), draw(rotations())


@st.composite
def relabellings(draw: Any) -> tuple[Grasp, list[int]]:
    g = draw(any_grasp())
    return g, draw(st.permutations(list(range(g.m))))


@st.composite
def frictions(draw: Any) -> tuple[Grasp, float]:
    return draw(any_grasp()), draw(st.floats(1.0, 3.0))
