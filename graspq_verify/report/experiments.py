"""The measurements behind a verification report: calls into the library on fresh grasps of D(2).

Every function takes the run's ``Store`` (finished pieces are reused on resume), the
``Profile`` (sizes) and the seed, and returns plain JSON-ready data.  Nothing here is a
result written by hand: the report's text and figures are drawn from what these return.
"""

from __future__ import annotations

import time
from functools import partial
from typing import Any, Callable, Optional, TypeVar

import numpy as np

from .. import socp
from ..bounds import contact_radius, grasp_distance, lipschitz_constant
from ..bracket import exact_bracket
from ..certify import certify, verify_certificate
from ..cones import edge_angles, friction_edges, rotation_to_normal
from ..grasp import GraspBatch
from ..hull import facet_margins, polytope_wrenches, quality_lower, quality_outer
from ..pipeline import DECIDED_BY, evaluate
from ..sampling import fig3_grasp, perturb, points_in_ball, sample_grasps, unit_vectors
from ..subgradient import RejectionMethod, reject_unstable, upper_bound
from ..wrench import adjoint, support_function
from .profiles import Profile
from .store import Store

#: ``q < -STRICT`` counts as strictly unstable (the rejection goal of issue 3).
STRICT = 1e-6
#: The paper's Q_20^- criterion for "stable".
SURVEY_EDGES = 20
#: Circle points per contact for the sampled maximum of Lemma 3.5.
CIRCLE_SAMPLES = 4096

Tick = Optional[Callable[[int], object]]
T = TypeVar("T")


def _seconds(fn: Callable[[], T]) -> tuple[T, float]:
    start = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - start


def survey_batch(profile: Profile, seed: int, mu: float) -> GraspBatch:
    """The survey's grasps: the same contacts and normals for every ``mu`` (as in Fig. 8)."""
    n = max(profile.survey, profile.survey_low_mu, profile.timing)  # one draw, whatever the mu
    return sample_grasps(n, mu=mu, seed=seed)


def survey(
    store: Store, profile: Profile, seed: int, mu: float, tick: Tick = None
) -> dict[str, Any]:
    """``Q_20^-`` of every survey grasp by the pipeline, with how each was decided.

    ``raw_positive`` marks grasps whose raw Qhull value (without the round-off rule) is
    positive although ``Q_20^- = 0``: what an implementation without that rule calls stable.
    """
    batch = survey_batch(profile, seed, mu)
    n = profile.survey if mu == 1.0 else profile.survey_low_mu

    def chunk(a: int, b: int) -> dict[str, Any]:
        sub = batch.subset(np.arange(a, b))
        result, seconds = _seconds(lambda: evaluate(sub, SURVEY_EDGES, progress=tick))
        raw_positive = np.zeros(len(sub), dtype=bool)
        candidates = np.flatnonzero(
            (result.values == 0) & np.isin(result.decided_by, ("pinch", "qhull"))
        )
        if candidates.size:
            raw = facet_margins(
                polytope_wrenches(sub.subset(candidates), SURVEY_EDGES), signed=True, roundoff=False
            ).value
            raw_positive[candidates] = raw > 0
        return {
            "values": result.values,
            "decided": result.decided_by.astype(str),
            "raw_positive": raw_positive,
            "seconds": seconds,
        }

    out = store.chunks(f"survey-mu{mu:g}", n, profile.chunk, chunk)
    out.update(mu=mu, n=n, edges=SURVEY_EDGES)
    return out


def timing(
    store: Store, profile: Profile, seed: int, mu: float, tick: Tick = None
) -> dict[str, Any]:
    """Naive ``Q_l^-`` against the pipeline on the same grasps and thread pool, per ``l``.

    The data of Figs. 2a and 8-10.
    """
    batch = survey_batch(profile, seed, mu).subset(np.arange(profile.timing))

    def chunk(a: int, b: int) -> dict[str, Any]:
        sub = batch.subset(np.arange(a, b))
        rows: dict[str, Any] = {}
        for l in profile.edges:
            naive = evaluate(sub, l, method="naive", progress=tick)
            fast = evaluate(sub, l)
            rows[str(l)] = {
                "naive_values": naive.values,
                "naive_s": naive.timings["total"],
                "pipeline_s": fast.timings["total"],
                "unequal": int(np.sum(naive.values != fast.values)),
                **{name: fast.counts.get(name, 0) for name in DECIDED_BY},
            }
        return rows

    out = store.chunks(f"timing-mu{mu:g}", profile.timing, profile.chunk, chunk)
    return {"mu": mu, "n": profile.timing, "edges": list(profile.edges), "per_edges": out}


def exact(store: Store, profile: Profile, seed: int, tick: Tick = None) -> dict[str, Any]:
    """The exact layer on the first ``profile.exact`` survey grasps (mu = 1).

    Certified brackets on ``q``, SOCP force-closure margins and distances, both rejection
    methods, ``Q_8^+`` (circumscribed cones) and the contact radii.
    """
    batch = survey_batch(profile, seed, 1.0).subset(np.arange(profile.exact))

    def chunk(a: int, b: int) -> dict[str, Any]:
        sub = batch.subset(np.arange(a, b))
        lower: list[float] = []
        upper: list[float] = []
        converged: list[bool] = []
        seconds: list[float] = []
        margin: list[float | None] = []
        sign: list[str] = []
        distance: list[float | None] = []
        for g in sub:
            br, s = _seconds(partial(exact_bracket, g))
            lower.append(br.lower)
            upper.append(br.upper)
            converged.append(br.converged)
            seconds.append(s)
            fc = socp.force_closure_margin(g)
            margin.append(fc.value)
            sign.append(fc.extra.get("sign", "undecided"))
            distance.append(socp.distance_to_wrench_set(g).value)
            if tick is not None:
                tick(1)
        return {
            "lower": lower,
            "upper": upper,
            "converged": converged,
            "bracket_s": seconds,
            "margin": margin,
            "sign": sign,
            "distance": distance,
            "radius": contact_radius(sub),
            "outer8": quality_outer(sub, 8),
            "rejected_minnorm": reject_unstable(sub).unstable,
            "rejected_paper": reject_unstable(sub, 400, method="paper").unstable,
        }

    out = store.chunks("exact", profile.exact, profile.chunk, chunk)
    out["n"] = profile.exact
    return out


def upper_bounds(store: Store, profile: Profile, seed: int) -> dict[str, Any]:
    """Algorithm 2 with each ``M`` of the profile and ``N = profile.iters``.

    On the first ``profile.upper`` grasps.
    """
    batch = survey_batch(profile, seed, 1.0).subset(np.arange(profile.upper))
    rows: dict[str, Any] = {}
    for m in profile.restarts:

        def chunk(a: int, b: int, m: int = m) -> dict[str, Any]:
            result, s = _seconds(
                lambda: upper_bound(batch.subset(np.arange(a, b)), m, profile.iters, seed)
            )
            return {"q_upper": result.q_upper, "seconds": s}

        rows[str(m)] = store.chunks(f"upper-M{m}", profile.upper, min(profile.chunk, 1000), chunk)
    return {"n": profile.upper, "iters": profile.iters, "per_restarts": rows}


def reference(store: Store, profile: Profile, seed: int, rejected: np.ndarray) -> dict[str, Any]:
    """The paper's ground truth ``Q_40^-`` on the first ``profile.reference`` unrejected grasps.

    Grasps with a witness have ``Q_l^- = 0`` for every ``l`` (Lemma 3.7), so the reference
    is computed only where it can be positive.
    """
    index = np.flatnonzero(~np.asarray(rejected, dtype=bool))[: profile.reference]
    if not index.size:
        return {"values": [], "seconds": 0.0, "index": index, "edges": profile.reference_edges}
    batch = survey_batch(profile, seed, 1.0).subset(index)

    def chunk(a: int, b: int) -> dict[str, Any]:
        values, s = _seconds(
            lambda: quality_lower(batch.subset(np.arange(a, b)), profile.reference_edges)
        )
        return {"values": values, "seconds": s}

    out = store.chunks(f"reference-l{profile.reference_edges}", len(index), profile.chunk, chunk)
    out.update(index=index, edges=profile.reference_edges)
    return out


def rejection(store: Store, profile: Profile, seed: int, survey1: dict[str, Any]) -> dict[str, Any]:
    """Fig. 7 on U' (survey grasps with ``Q_20^- = 0``): fraction rejected and seconds per ``N``.

    Per method; also the exact distance of each grasp (to count the strictly unstable ones) and
    naive ``Q_8^-`` on U'.
    """
    values = np.asarray(survey1["values"], dtype=float)
    index = np.flatnonzero(values == 0)[: profile.rejection]
    batch = survey_batch(profile, seed, 1.0).subset(index)

    def distances(a: int, b: int) -> dict[str, Any]:
        return {
            "distance": [
                socp.distance_to_wrench_set(g).value for g in batch.subset(np.arange(a, b))
            ]
        }

    dist = np.array(
        store.chunks("uprime-distance", len(index), profile.chunk, distances)["distance"],
        dtype=float,
    )
    strict = dist > STRICT
    curves = {}
    methods: tuple[RejectionMethod, ...] = ("paper", "minnorm")
    for method in methods:

        def run(method: RejectionMethod = method) -> dict[str, Any]:
            rows = []
            for n_iter in profile.rejection_iters:
                res, s = _seconds(partial(reject_unstable, batch, n_iter, method=method))
                rows.append(
                    {
                        "N": n_iter,
                        "seconds": s,
                        "rejected": int(res.unstable.sum()),
                        "rejected_strict": int(np.sum(res.unstable & strict)),
                        "rejected_not_separated": int(np.sum(res.unstable & ~(dist > 0))),
                    }
                )
            return {"rows": rows}

        curves[method] = store.piece(f"rejection-{method}", run)["rows"]
    sample = batch.subset(np.arange(min(len(index), profile.timing)))

    def naive() -> dict[str, Any]:
        _, s = _seconds(lambda: quality_lower(sample, 8))
        return {"grasps": len(sample), "seconds": s}

    return {
        "n": int(len(index)),
        "strict": int(strict.sum()),
        "unsolved": int(np.isnan(dist).sum()),
        "curves": curves,
        "naive_q8": store.piece("uprime-naive-q8", naive),
    }


def _inward(rng: np.random.Generator, n: int) -> GraspBatch:
    contacts = points_in_ball(rng, (n, 3), 2.0)
    normals = unit_vectors(rng, (n, 3))
    outward = np.sum(contacts * normals, axis=-1, keepdims=True) > 0
    return GraspBatch(contacts, np.where(outward, -normals, normals), 1.0)


#: A batch of ``n`` grasps drawn with a generator.
Sampler = Callable[[np.random.Generator, int], GraspBatch]

#: Other readings of "uniform grasps with ||c_i|| <= 2" that an implementation might have used.
VARIANTS: dict[str, Sampler] = {
    "D(2) as specified (contacts uniform in the ball)": lambda rng, n: sample_grasps(
        n, seed=int(rng.integers(2**31))
    ),
    "radius uniform in [0, 2] (not volume-uniform)": lambda rng, n: GraspBatch(
        unit_vectors(rng, (n, 3)) * 2.0 * rng.random((n, 3, 1)), unit_vectors(rng, (n, 3)), 1.0
    ),
    "contacts on the sphere of radius 2": lambda rng, n: GraspBatch(
        2.0 * unit_vectors(rng, (n, 3)), unit_vectors(rng, (n, 3)), 1.0
    ),
    "contacts uniform in the cube [-2, 2]^3": lambda rng, n: GraspBatch(
        rng.uniform(-2, 2, (n, 3, 3)), unit_vectors(rng, (n, 3)), 1.0
    ),
    "normals flipped to point towards the centre": _inward,
}


def variants(store: Store, profile: Profile, seed: int) -> dict[str, Any]:
    """Fraction with ``Q_20^- > 0`` (mu = 1) under each sampling variant (``profile.variants``
    grasps each)."""
    out = {}
    for k, (name, draw) in enumerate(VARIANTS.items()):

        def run(k: int = k, draw: Sampler = draw) -> dict[str, Any]:
            batch = draw(np.random.default_rng([seed, 7, k]), profile.variants)
            return {
                "stable": int(np.sum(evaluate(batch, SURVEY_EDGES).values > 0)),
                "n": profile.variants,
            }

        out[name] = store.piece(f"variant-{k}", run)
    return out


def fig3(store: Store) -> dict[str, Any]:
    """Fig. 3: ``Q_3(g(eps, theta))`` for ``eps`` in [-0.01, 0.01] and three approach angles.

    Also the value at ``eps = 0``.
    """

    def run() -> dict[str, Any]:
        eps = np.linspace(-0.01, 0.01, 201)
        thetas = {"-3pi/4": -3 * np.pi / 4, "pi/2": np.pi / 2, "3pi/4": 3 * np.pi / 4}
        curves = {
            name: [quality_lower(fig3_grasp(e, t), 3) for e in eps] for name, t in thetas.items()
        }
        close = (1e-6, 1e-7, 1e-8, -1e-8, -1e-7, -1e-6)
        limits = {
            name: [quality_lower(fig3_grasp(e, t), 3) for e in close] for name, t in thetas.items()
        }
        return {
            "eps": eps,
            "curves": curves,
            "near_zero": list(close),
            "limits": limits,
            "at_pole": quality_lower(fig3_grasp(0.0, 0.0), 3),
        }

    return store.piece("fig3", run)


def lemma35(store: Store, profile: Profile, seed: int) -> dict[str, Any]:
    """Lemma 3.5: the closed form against the maximum over sampled circle points and the SOCP."""

    def run() -> dict[str, Any]:
        rng = np.random.default_rng([seed, 35])
        batch = sample_grasps(profile.directions, mu=1.0, seed=seed + 35)
        u = rng.standard_normal((profile.directions, 6))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        h = support_function(batch, u)
        angles = 2 * np.pi * np.arange(CIRCLE_SAMPLES) / CIRCLE_SAMPLES
        ring = np.stack([np.cos(angles), np.sin(angles), np.ones_like(angles)], axis=-1)
        ring[:, :2] *= batch.mu[0]  # the survey draws share mu = 1
        forces = np.einsum(
            "nmij,kj->nmki", rotation_to_normal(batch.normals), ring
        )  # points of C(n_i)
        v = adjoint(batch.offsets, u[:, None, :])[:, 0]  # (n, m, 3): v_i = a + b x (c_i - z)
        sampled = np.einsum("nmki,nmi->nmk", forces, v).max(axis=(1, 2))
        tangential = np.linalg.norm(np.cross(batch.normals, v), axis=-1)
        sag = (batch.mu[:, None] * tangential * (1 - np.cos(np.pi / CIRCLE_SAMPLES))).max(axis=1)
        k = min(profile.directions, 200)
        exact_values = [socp.support_function(batch[i], u[i]).value for i in range(k)]
        return {
            "n": profile.directions,
            "closed_minus_sampled": h - sampled,
            "sag": sag,
            "socp_n": k,
            "socp_diff": np.abs(np.array(exact_values, dtype=float) - h[:k]),
        }

    return store.piece("lemma35", run)


def continuity(store: Store, profile: Profile, seed: int) -> dict[str, Any]:
    """Lemma 3.4 and Theorem 3.3: the edge assignment ``R(n)`` away from and at the pole ``-e3``."""

    def run() -> dict[str, Any]:
        rng = np.random.default_rng([seed, 34])
        k = profile.directions
        z = rng.uniform(-0.9, 1.0, k)
        phi = rng.uniform(0, 2 * np.pi, k)
        n = np.stack(
            [np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], axis=-1
        )
        tangent = np.cross(n, unit_vectors(rng, (k,)))
        tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)

        def quotient(s: float) -> np.ndarray:
            moved = np.cos(s) * n + np.sin(s) * tangent
            return (
                np.linalg.norm(rotation_to_normal(moved) - rotation_to_normal(n), axis=(1, 2)) / s
            )

        q1, q2 = quotient(1e-5), quotient(1e-7)
        # Approaching -e3 along two directions theta: the first edge of the cone (mu = 1) jumps.
        eps = np.array([1e-2, 1e-4, 1e-6, 1e-8])
        t1, t2 = rng.uniform(0, 2 * np.pi, 2)

        def edge(e: float, t: float) -> np.ndarray:
            normal = np.array([[np.sin(e) * np.cos(t), np.sin(e) * np.sin(t), -np.cos(e)]])
            return friction_edges(normal[None], np.array([1.0]), 3)[0, 0, 0]

        jumps = [float(np.linalg.norm(edge(e, t1) - edge(e, t2))) for e in eps]
        moves = [float(np.linalg.norm(edge(e, t1) - edge(e / 10, t1))) for e in eps]
        first = np.array([np.cos(edge_angles(3)[0]), np.sin(edge_angles(3)[0]), 1.0])
        predicted = float(np.linalg.norm((_pole_limit(t1) - _pole_limit(t2)) @ first))
        return {
            "n": k,
            "quotient_rel_diff": np.abs(q1 - q2) / np.maximum(q1, 1e-3),
            "eps": eps,
            "theta": [t1, t2],
            "edge_jump": jumps,
            "edge_move": moves,
            "predicted_jump": predicted,
        }

    return store.piece("continuity", run)


def _pole_limit(theta: float) -> np.ndarray:
    """``lim_{eps -> 0} R(n(eps, theta)) = 2 v v^T - I``, ``v = (-sin theta, cos theta, 0)``.

    (The paper's Sec. III.)
    """
    v = np.array([-np.sin(theta), np.cos(theta), 0.0])
    return 2 * np.outer(v, v) - np.eye(3)


def lipschitz(
    store: Store, profile: Profile, seed: int, exact_data: dict[str, Any]
) -> dict[str, Any]:
    """Theorem 3.6: nearby pairs with certified brackets on both, translation invariance, and
    the certified radius used forward (grasps within it keep a positive force-closure margin)."""
    batch = survey_batch(profile, seed, 1.0).subset(np.arange(profile.exact))

    def run() -> dict[str, Any]:
        rng = np.random.default_rng([seed, 36])
        steps = (1e-3, 1e-2, 1e-1)
        rows = []
        for k in range(min(profile.pairs, len(batch))):
            g = batch[k]
            h = perturb(g, steps[k % len(steps)], rng)
            b = exact_bracket(h)
            lo, up = exact_data["lower"][k], exact_data["upper"][k]
            rows.append(
                {
                    "d": grasp_distance(g, h),
                    "L": lipschitz_constant(max(contact_radius(g), contact_radius(h)), g.mu),
                    "gap": max(up - b.lower, b.upper - lo),
                    "converged": bool(exact_data["converged"][k] and b.converged),
                }
            )
        shift = rng.uniform(-3, 3, (len(batch), 3))
        moved = GraspBatch(
            batch.contacts + shift[:, None, :],
            batch.normals,
            batch.mu,
            batch.center_of_mass + shift,
        )
        u = rng.standard_normal((len(batch), 6))
        translation = {
            "n": len(batch),
            "q8_diff": float(np.max(np.abs(quality_lower(moved, 8) - quality_lower(batch, 8)))),
            "h_diff": float(
                np.max(np.abs(support_function(moved, u) - support_function(batch, u)))
            ),
        }
        stable = [k for k in range(len(batch)) if exact_data["lower"][k] > 1e-6][: profile.pairs]
        forward = {"grasps": 0, "neighbours": 0, "kept_positive": 0, "unverified": 0}
        for k in stable:
            cert = certify(batch[k])
            if cert.verdict != "stable" or not verify_certificate(batch[k], cert):
                forward["unverified"] += 1
                continue
            forward["grasps"] += 1
            for _ in range(3):
                step = cert.certified_radius
                h = perturb(batch[k], step, rng)
                while grasp_distance(batch[k], h) >= cert.certified_radius:
                    step *= 0.9 * cert.certified_radius / grasp_distance(batch[k], h)
                    h = perturb(batch[k], step, rng)
                forward["neighbours"] += 1
                forward["kept_positive"] += (
                    socp.force_closure_margin(h).extra.get("sign") == "positive"
                )
        return {"pairs": rows, "translation": translation, "forward": forward}

    return store.piece("lipschitz", run)


# --- beyond the paper: contact models and metrics -------------------------------------------------

#: The contact models of the report's last part: grasp physics (``mu``, ``torsion``) and the
#: measuring choices (``metric``, ``torque_scale``), with the ``l`` at which ``Q_l^-`` is checked
#: against the model's error bound (Linf only at ``l = 4``: its Minkowski sums grow as
#: ``(l + 1)^m``).
MODEL_CASES: dict[str, dict[str, Any]] = {
    "L1 hard": {"mu": 1.0, "torsion": 0.0, "metric": "L1", "torque_scale": 1.0, "edges": [4, 8]},
    "L1 soft gamma = 0.3": {
        "mu": 1.0,
        "torsion": 0.3,
        "metric": "L1",
        "torque_scale": 1.0,
        "edges": [4, 8],
    },
    "L1 hard lambda = 0.3": {
        "mu": 1.0,
        "torsion": 0.0,
        "metric": "L1",
        "torque_scale": 0.3,
        "edges": [4, 8],
    },
    "Linf hard": {"mu": 1.0, "torsion": 0.0, "metric": "Linf", "torque_scale": 1.0, "edges": [4]},
    "L1 hard mu = (0.5, 1, 1.5)": {
        "mu": [0.5, 1.0, 1.5],
        "torsion": 0.0,
        "metric": "L1",
        "torque_scale": 1.0,
        "edges": [4, 8],
    },
}
#: The models timed side by side (evaluate at ``MODEL_TIMING_EDGES`` and exact_bracket).
MODEL_TIMING = ("L1 hard", "L1 soft gamma = 0.3", "Linf hard")
MODEL_TIMING_EDGES = 8
#: Steps of the perturbed neighbours (cycled over the grasps), as for Theorem 3.6.
MODEL_STEPS = (1e-3, 1e-2, 1e-1)
#: The neighbours' brackets close to this (the base grasps' to exact_bracket's 1e-6): their width
#: enters the checked bound on ``|q - q'|``, against ``L d`` of 1e-2 and more at these steps.
NEIGHBOUR_TOL = 1e-4
#: The torque scale of the identity ``Q_l^-(g; lambda) = Q_l^-(contacts z + lambda (c - z))``.
IDENTITY_SCALE = 0.3


def model_batch(
    contacts: np.ndarray, normals: np.ndarray, case: dict[str, Any], torsion_factor: float = 1.0
) -> GraspBatch:
    """The grasps ``(contacts, normals)`` (centre of mass 0) with the physics of ``case``."""
    n, m = np.shape(contacts)[:2]
    mu = np.broadcast_to(np.asarray(case["mu"], dtype=float), (n, m))
    return GraspBatch(contacts, normals, mu, torsion=torsion_factor * float(case["torsion"]))


def models(store: Store, profile: Profile, seed: int, tick: Tick = None) -> dict[str, Any]:
    """The contact-model part: ``profile.models`` grasps of D(2), each under every model case.

    Per case: certified brackets on the model's signed ``q`` of each grasp and of a perturbed
    neighbour (the same neighbour for every case), ``Q_l^-`` (Qhull) at the case's ``l``; for
    the timed models the pipeline's seconds on the whole batch; and the torque-scale identity
    (signed ``Q_l^-`` with ``torque_scale`` against the contacts moved towards ``z``).  The
    bounds themselves (``model.error_bounds``, ``model.lipschitz_constants``) are left to the
    claims, which recompute them from the stored grasps.
    """
    base = sample_grasps(profile.models, seed=seed + 41)

    def chunk(a: int, b: int) -> dict[str, Any]:
        contacts, normals = base.contacts[a:b], base.normals[a:b]
        near_c, near_n, distance = [], [], []
        for k in range(a, b):
            rng = np.random.default_rng([seed, 41, k])
            h = perturb(base[k], MODEL_STEPS[k % len(MODEL_STEPS)], rng)
            near_c.append(h.contacts)
            near_n.append(h.normals)
            distance.append(grasp_distance(base[k], h))
        near = (np.array(near_c), np.array(near_n))
        cases: dict[str, Any] = {}
        for name, case in MODEL_CASES.items():
            kw = {"metric": case["metric"], "torque_scale": case["torque_scale"]}
            batch, neighbours = model_batch(contacts, normals, case), model_batch(*near, case)
            keys = ("lower", "upper", "converged", "lower_near", "upper_near", "converged_near")
            row: dict[str, Any] = {k: [] for k in keys + ("bracket_s",)}
            for g, h in zip(batch, neighbours):
                br, s = _seconds(partial(exact_bracket, g, **kw))
                br_near = exact_bracket(h, NEIGHBOUR_TOL, **kw)
                for key, b_ in (("", br), ("_near", br_near)):
                    row["lower" + key].append(b_.lower)
                    row["upper" + key].append(b_.upper)
                    row["converged" + key].append(b_.converged)
                row["bracket_s"].append(s)
                if tick is not None:
                    tick(1)
            row["q_lower"] = {str(l): quality_lower(batch, l, **kw) for l in case["edges"]}
            if name in MODEL_TIMING:
                evaluate(batch[:1], MODEL_TIMING_EDGES, **kw)  # warm-up (caches, thread pool)
                _, s = _seconds(partial(evaluate, batch, MODEL_TIMING_EDGES, **kw))
                row["evaluate_s"] = s
            cases[name] = row
        moved_contacts = IDENTITY_SCALE * contacts  # z + lambda (c - z), z = 0
        identity: dict[str, Any] = {}
        for name, l, factor in (
            ("L1 hard", 4, 1.0),
            ("L1 hard", 8, 1.0),
            ("L1 soft gamma = 0.3", 4, IDENTITY_SCALE),
            ("L1 soft gamma = 0.3", 8, IDENTITY_SCALE),
            ("Linf hard", 4, 1.0),
        ):
            case = MODEL_CASES[name]
            metric = case["metric"]
            scaled = quality_lower(
                model_batch(contacts, normals, case),
                l,
                signed=True,
                metric=metric,
                torque_scale=IDENTITY_SCALE,
            )
            on_moved = quality_lower(
                model_batch(moved_contacts, normals, case, factor), l, signed=True, metric=metric
            )
            identity[f"{name}, l = {l}"] = {"scaled": scaled, "moved": on_moved}
        return {
            "n": b - a,
            "contacts": contacts,
            "normals": normals,
            "distance": distance,
            "cases": cases,
            "identity": identity,
        }

    out = store.chunks("models", profile.models, profile.chunk, chunk)
    out["spec"] = MODEL_CASES
    out.update(
        steps=list(MODEL_STEPS),
        neighbour_tol=NEIGHBOUR_TOL,
        timing_models=list(MODEL_TIMING),
        timing_edges=MODEL_TIMING_EDGES,
        identity_scale=IDENTITY_SCALE,
    )
    return out
