"""The planners' robust quality, with error bars (issue 28, part 3): the Monte-Carlo mean of ``Q``
and of the signed value, and the probability of force closure, under Gaussian perturbations of
the grasp (``expected_quality``) or of a parallel-jaw gripper's pose with the contacts re-cast on
the mesh (``expected_pose_quality``), each with a confidence interval.

Dex-Net's robust quality (``RobustPointGraspMetrics3D.expected_quality``,
BerkeleyAutomation/dex-net ``src/dexnet/grasping/robust_grasp_quality.py``) is the sample mean and
variance of its quality over ``num_quality_samples`` joint draws of
``ParallelJawGraspPoseGaussianRV`` (the gripper pose), ``GraspableObjectPoseGaussianRV`` (the
object pose and centre of mass) and ``ParamsGaussianRV`` (the friction coefficient), defined in
``src/dexnet/grasping/random_variables.py``; it states no interval.  Here every sample is one grasp
through the batch pipeline ``evaluate`` (whose values equal the naive ``Q_l^-``), all samples of
all grasps in one call, and the result carries

- the mean of ``Q_l^-`` and of the signed ``Q_l^-`` (``quality_lower(signed=True)``: equal to
  ``Q_l^-`` where that is positive, else Qhull's most negative facet margin, the library's signed
  value, not a bound on ``q``), each with a **Student t interval** ``mean +- t_{N-1, (1+c)/2} s /
  sqrt(N)`` (``s`` the sample standard deviation, ``ddof = 1``).  It is asymptotically exact (the
  central limit theorem) for any variable of finite variance, which a bounded one has (``0 <=
  Q_l^- <=`` the wrench scale), not exact for a finite ``N``: a sample of equal values (every
  draw not force closure, say) gives the zero-width interval at that value whatever the true
  mean, so read it beside ``p_interval``.  ``Q``'s lower end is clipped at 0, where ``Q`` is;
  one sample gives ``(-inf, inf)`` (``(0, inf)`` for ``Q``);
- the share of samples with ``Q_l^- > 0`` (force closure of the inscribed ``l``-edge
  discretisation, which proves ``q > 0``; a draw with ``q > 0`` but ``Q_l^- = 0``, within
  Lemma 3.2's ``Err(r, l)`` of the boundary, counts as not force closure), with the **Wilson score
  interval** (Wilson 1927; ``wilson_interval``).

Both hold at ``confidence`` ``c``.  Every draw comes from ``numpy.random.default_rng(seed)`` in a
fixed order whatever the sigmas, so a seed reproduces the result bit for bit, and a sigma of 0
leaves its part of each grasp exactly as given (with every sigma 0 the mean is ``evaluate``'s
value exactly and ``p`` is 0 or 1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Union, cast

import numpy as np
import numpy.typing as npt
import scipy.special

from .. import validate
from ..classical import quality_lower
from ..cones import check_edges
from ..errors import InvalidArgumentError
from ..grasp import MAX_WRENCH_SCALE, AnyGrasp, Grasp, GraspBatch, as_batch
from ..model import Metric, Model, model_from
from ..pipeline import evaluate
from ..validate import MAX_MAGNITUDE

if TYPE_CHECKING:  # the objects package is imported only inside expected_pose_quality
    from ..objects.gripper import GripperSource
    from ..objects.mesh import ObjectSource

#: The smallest factor a friction draw multiplies ``mu`` by: ``mu_i * max(FRICTION_FLOOR, 1 +
#: N(0, friction_sigma^2))`` keeps every coefficient positive, as a grasp needs.  A sampler's
#: guard, not a tolerance: it decides which grasps are drawn, never what is concluded about one.
#: Dex-Net clips its draw at 0 (``ParamsGaussianRV.sample``, ``max(rv.rvs(size=1), 0)``), which
#: this library refuses as a friction coefficient; a factor this small leaves ``mu`` a round-off
#: of itself, so such a draw is as good as frictionless.
FRICTION_FLOOR = float(np.finfo(float).eps)

#: A per-grasp value: a float for one ``Grasp``, an ``(n,)`` array for a batch.
Value = Union[float, np.ndarray]


@dataclass(frozen=True)
class ExpectedQuality:
    """The Monte-Carlo robust quality of each grasp (floats for one ``Grasp``, ``(n,)`` arrays
    for a batch), over ``samples`` perturbed draws each (module doc for the methods).

    - ``mean_Q``, ``mean_Q_interval`` (``(lo, hi)``), ``std_Q``: the mean of ``Q_l^-``, its
      Student t interval and the sample standard deviation (``ddof = 1``; NaN for one sample);
    - ``mean_q``, ``mean_q_interval``, ``std_q``: the same for the signed ``Q_l^-``;
    - ``p_force_closure``, ``p_interval``: the share of draws with ``Q_l^- > 0`` and its Wilson
      score interval;
    - ``missed``: draws that gave no grasp (``expected_pose_quality``: a finger missed the object
      or started inside it), counted as ``Q = q = 0``, not force closure (Dex-Net's quality of a
      grasp whose contacts are not found is 0); always 0 for ``expected_quality``;
    - ``method`` states the intervals; ``confidence`` and ``edges`` what they were computed at.

    Made by ``expected_quality`` and ``expected_pose_quality``; the fields below are its
    constructor's parameters and its attributes (``Value``: a float, or an ``(n,)`` array).

    Parameters
    ----------
    mean_Q : float or numpy.ndarray
        The mean of ``Q_l^-`` over the draws.
    mean_Q_interval : tuple
        ``(lo, hi)`` of its Student t interval (``lo >= 0``).
    mean_q : float or numpy.ndarray
        The mean of the signed ``Q_l^-``.
    mean_q_interval : tuple
        ``(lo, hi)`` of its Student t interval.
    p_force_closure : float or numpy.ndarray
        The share of draws with ``Q_l^- > 0``.
    p_interval : tuple
        ``(lo, hi)`` of its Wilson score interval.
    samples : int
        Draws per grasp.
    std_Q, std_q : float or numpy.ndarray
        The sample standard deviations (``ddof = 1``).
    method : str
        The intervals, in words.
    missed : int or numpy.ndarray, optional
        Draws that gave no grasp (``expected_pose_quality``).
    confidence : float, optional
        The intervals' confidence level.
    edges : int, optional
        The ``l`` of ``Q_l^-``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> batch = gv.sample_grasps(3, seed=0)
    >>> e = gv.expected_quality(batch, samples=10, position_sigma=0.05, workers=1)
    >>> e.mean_Q.shape, e.p_interval[0].shape, e.samples, e.confidence
    ((3,), (3,), 10, 0.95)
    """

    mean_Q: Value
    mean_Q_interval: tuple[Value, Value]
    mean_q: Value
    mean_q_interval: tuple[Value, Value]
    p_force_closure: Value
    p_interval: tuple[Value, Value]
    samples: int
    std_Q: Value
    std_q: Value
    method: str
    missed: int | np.ndarray = 0
    confidence: float = 0.95
    edges: int = 8


def wilson_interval(
    successes: npt.ArrayLike, n: int, confidence: float
) -> tuple[np.ndarray, np.ndarray]:
    """The Wilson score interval for a binomial proportion (Wilson, *Probable inference, the law
    of succession, and statistical inference*, JASA 22, 1927): ``k`` successes of ``n`` draws,
    ``p = k / n``, ``z = Phi^-1((1 + confidence) / 2)``,

        (p + z^2 / (2n) -+ z sqrt(p (1 - p) / n + z^2 / (4 n^2))) / (1 + z^2 / n),

    the ``p0`` with ``|p - p0| <= z sqrt(p0 (1 - p0) / n)``, clipped to ``[0, 1]`` (it lies
    there in exact arithmetic; the clip removes round-off at ``k = 0`` and ``k = n``).
    Vectorised over ``successes``.

    Parameters
    ----------
    successes : int or array_like
        ``k``, the successes (``0 <= k <= n``).
    n : int
        The number of draws, ``>= 1``.
    confidence : float
        The confidence level ``c`` in ``(0, 1)``.

    Returns
    -------
    lo, hi : numpy.ndarray
        The interval's ends, of the shape of ``successes``.

    References
    ----------
    .. [1] E. B. Wilson, "Probable inference, the law of succession, and statistical
       inference", Journal of the American Statistical Association 22, 1927.

    Examples
    --------
    >>> from graspq_verify.robustness import wilson_interval
    >>> lo, hi = wilson_interval(20, 20, 0.95)
    >>> round(float(lo), 3), float(hi)
    (0.839, 1.0)
    """
    k = np.asarray(successes, dtype=float)
    z = float(scipy.special.ndtri(0.5 + 0.5 * confidence))
    p = k / n
    z2n = z * z / n
    centre = (p + 0.5 * z2n) / (1.0 + z2n)
    half = z * np.sqrt(p * (1.0 - p) / n + 0.25 * z2n / n) / (1.0 + z2n)
    return np.clip(centre - half, 0.0, 1.0), np.clip(centre + half, 0.0, 1.0)


def t_interval(
    x: np.ndarray, confidence: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(mean, std, lo, hi)`` over the last axis of ``x`` (``N`` samples): the Student t
    interval ``mean +- t_{N-1, (1+c)/2} std / sqrt(N)``, ``std`` with ``ddof = 1``.

    The sums are taken about the first sample, so ``N`` equal values give that value exactly
    (and ``std = 0``); one sample gives ``std = NaN`` and ``(-inf, inf)``.

    Parameters
    ----------
    x : numpy.ndarray, shape (..., N)
        The samples, along the last axis.
    confidence : float
        The confidence level ``c`` in ``(0, 1)``.

    Returns
    -------
    mean, std, lo, hi : numpy.ndarray
        Of shape ``x.shape[:-1]``.

    Examples
    --------
    >>> import numpy as np
    >>> from graspq_verify.robustness import t_interval
    >>> mean, std, lo, hi = t_interval(np.array([1.0, 2.0, 3.0]), 0.95)
    >>> float(mean), float(std), round(float(lo), 3), round(float(hi), 3)
    (2.0, 1.0, -0.484, 4.484)
    """
    n = x.shape[-1]
    shift = x[..., :1]
    d = x - shift
    mean_d = d.mean(axis=-1)
    mean = shift[..., 0] + mean_d
    if n < 2:
        nan = np.full(mean.shape, np.nan)
        return mean, nan, np.full(mean.shape, -np.inf), np.full(mean.shape, np.inf)
    std = np.sqrt(np.sum((d - mean_d[..., None]) ** 2, axis=-1) / (n - 1))
    t = float(scipy.special.stdtrit(n - 1, 0.5 + 0.5 * confidence))
    half = t * std / np.sqrt(n)
    return mean, std, mean - half, mean + half


def _sigma(field: str, value: Any) -> float:
    """A standard deviation: one finite number ``>= 0``."""
    arr = validate.number(field, value, nonnegative=True)
    if arr.ndim:
        raise InvalidArgumentError(field, f"must be one number, got shape {arr.shape}")
    return float(arr)


def _confidence(value: Any) -> float:
    arr = validate.number("confidence", value)
    if arr.ndim or not 0.0 < float(arr) < 1.0:
        raise InvalidArgumentError("confidence", f"must be one number in (0, 1), got {value!r}")
    return float(arr)


def _unit_rows(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _tangents(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents ``t1, t2`` with ``(t1, t2, n)`` right-handed, for unit ``normals``
    (``(..., 3)``): ``t1`` is ``n`` crossed with the coordinate axis least aligned with it."""
    helper = np.eye(3)[np.argmin(np.abs(normals), axis=-1)]
    t1 = _unit_rows(np.cross(normals, helper))
    return t1, np.cross(normals, t1)


def _friction_factors(rng: np.random.Generator, shape: tuple[int, ...], sigma: float) -> np.ndarray:
    """``max(FRICTION_FLOOR, 1 + sigma Z)``, ``Z ~ N(0, 1)``: exactly 1 where ``sigma = 0``."""
    return np.maximum(FRICTION_FLOOR, 1.0 + sigma * rng.standard_normal(shape))


def _scaled_mu(mu: np.ndarray, factor: np.ndarray) -> np.ndarray:
    """``mu`` (per grasp ``(k,)`` or per contact ``(k, m)``) times one factor per grasp, in the
    same form (the paper's fast paths need one ``mu`` per grasp: ``model.is_paper``)."""
    return mu * (factor if mu.ndim == 1 else factor[:, None])


def _check_reach(
    contacts: np.ndarray,
    com: np.ndarray,
    mu: np.ndarray,
    torsion: np.ndarray,
    moved: list[str],
    friction: str | None,
) -> None:
    """Refuse perturbed grasps beyond the limits every grasp meets (``validate.MAX_MAGNITUDE``
    for coordinates, friction and the contacts' distance ``r`` from the centre of mass,
    ``grasp.MAX_WRENCH_SCALE`` for ``(1 + mu)(1 + r) + gamma``).  The grasps as given met them,
    so a perturbation did not: ``friction`` (its field, or None) for friction beyond the limit,
    the first of ``moved`` (the fields of the nonzero position sigmas) for a coordinate, and
    either for the scale."""
    offsets = contacts - com[:, None, :]
    r = np.sqrt(np.max(np.einsum("kij,kij->ki", offsets, offsets), axis=1))
    mu_max = mu.max(axis=1) if mu.ndim == 2 else mu
    gamma = torsion.max(axis=1) if torsion.ndim == 2 else torsion
    scale = (1.0 + mu_max) * (1.0 + r) + gamma
    reach = max(float(np.max(np.abs(contacts))), float(np.max(np.abs(com))), float(np.max(r)))
    if not reach <= MAX_MAGNITUDE:
        field, what, limit = moved[0], f"coordinates or distances up to {reach:.3g}", MAX_MAGNITUDE
    elif not float(np.max(mu_max)) <= MAX_MAGNITUDE:
        field, what, limit = str(friction), f"friction up to {np.max(mu_max):.3g}", MAX_MAGNITUDE
    elif not float(np.max(scale)) <= MAX_WRENCH_SCALE:
        field = friction if friction is not None else moved[0]
        what, limit = f"a wrench scale of {np.max(scale):.3g}", MAX_WRENCH_SCALE
    else:
        return
    raise InvalidArgumentError(
        field,
        f"the perturbed grasps reach {what}, beyond {limit:g}: the perturbation is too large for "
        "these grasps",
    )


def perturb_grasps(
    g: AnyGrasp,
    samples: int,
    position_sigma: float = 0.0,
    normal_sigma: float = 0.0,
    friction_sigma: float = 0.0,
    com_sigma: float = 0.0,
    seed: int = 0,
) -> GraspBatch:
    """``samples`` perturbed copies of each grasp, as one batch: row ``i * samples + s`` is draw
    ``s`` of grasp ``i``.  Each draw, independently:

    - every contact ``c_i`` moves to ``c_i + position_sigma Z_i``, ``Z_i ~ N(0, I_3)`` (isotropic,
      in the grasp's units);
    - every normal ``n_i`` turns by ``theta_i = normal_sigma |Y_i|``, ``Y_i ~ N(0, 1)`` (a
      half-normal angle, radians) about the axis ``k_i = cos(phi_i) t1 + sin(phi_i) t2``,
      ``phi_i ~ U[0, 2 pi)``, uniform on the unit circle perpendicular to ``n_i``:
      ``n_i' = cos(theta_i) n_i + sin(theta_i) k_i x n_i`` (Rodrigues' formula), so ``n_i'`` makes
      the angle ``theta_i`` with ``n_i`` (for ``theta_i <= pi``) in a uniform direction;
    - friction becomes ``mu_i * max(FRICTION_FLOOR, 1 + friction_sigma X)``, ``X ~ N(0, 1)``, one
      factor per draw shared by the grasp's contacts (Dex-Net draws one ``friction_coef`` per
      sample; here relative to ``mu``, so per-contact friction keeps its ratios); torsion is kept;
    - the centre of mass moves to ``z + com_sigma W``, ``W ~ N(0, I_3)``.

    The standard normals are drawn from ``numpy.random.default_rng(seed)`` in this order
    (positions, angles, axes, friction, centre of mass) whatever the sigmas, and a sigma of 0
    leaves its part bit for bit as given.  Arguments are ``expected_quality``'s.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The ``n`` grasps (a grasp is a batch of one).
    samples : int
        Draws per grasp, ``>= 1``.
    position_sigma : float, optional
        The standard deviation ``>= 0`` of the contacts' moves (the grasp's length unit, e.g.
        metres).
    normal_sigma : float, optional
        The scale ``>= 0`` of the normals' half-normal turn, in radians.
    friction_sigma : float, optional
        The relative standard deviation ``>= 0`` of the friction (dimensionless).
    com_sigma : float, optional
        The standard deviation ``>= 0`` of the centre of mass's move (the grasp's length unit).
    seed : int, optional
        The seed ``>= 0`` of ``numpy.random.default_rng``.

    Returns
    -------
    GraspBatch
        ``n * samples`` grasps.

    Raises
    ------
    InvalidArgumentError
        A sigma negative, NaN, infinite or not one number; ``samples`` not an integer
        ``>= 1``; ``seed`` not an integer ``>= 0``; sigmas so large that a drawn grasp's
        wrench scale would overflow.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> from graspq_verify.robustness import perturb_grasps
    >>> draws = perturb_grasps(g, 4, position_sigma=0.01, normal_sigma=0.05, seed=0)
    >>> len(draws), bool(np.allclose(np.linalg.norm(draws.normals, axis=-1), 1.0))
    (4, True)
    >>> bool(np.array_equal(perturb_grasps(g, 2).contacts[1], g.contacts))  # sigmas 0
    True
    """
    batch = as_batch(g)
    samples = validate.integer("samples", samples)
    seed = validate.integer("seed", seed, least=0)
    sp, sn = _sigma("position_sigma", position_sigma), _sigma("normal_sigma", normal_sigma)
    sf, sc = _sigma("friction_sigma", friction_sigma), _sigma("com_sigma", com_sigma)
    n, m = len(batch), batch.m
    k = n * samples
    rng = np.random.default_rng(seed)
    dpos = rng.standard_normal((n, samples, m, 3))
    theta = sn * np.abs(rng.standard_normal((n, samples, m)))
    phi = 2.0 * np.pi * rng.random((n, samples, m))
    factor = _friction_factors(rng, (n, samples), sf).reshape(k)
    dcom = rng.standard_normal((n, samples, 3))

    contacts = (batch.contacts[:, None] + sp * dpos).reshape(k, m, 3)
    normals = np.broadcast_to(batch.normals[:, None], (n, samples, m, 3)).reshape(k, m, 3)
    if sn > 0:
        t1, t2 = _tangents(normals)
        phi, theta = phi.reshape(k, m, 1), theta.reshape(k, m, 1)
        axis = np.cos(phi) * t1 + np.sin(phi) * t2
        turned = np.cos(theta) * normals + np.sin(theta) * np.cross(axis, normals)
        normals = np.where(theta > 0, _unit_rows(turned), normals)
    else:
        normals = normals.copy()
    com = (batch.center_of_mass[:, None] + sc * dcom).reshape(k, 3)
    mu = np.repeat(batch.mu, samples, axis=0)
    if sf > 0:
        mu = _scaled_mu(mu, factor)
    torsion = np.repeat(batch.torsion, samples, axis=0)
    moved = [f for f, s in (("position_sigma", sp), ("com_sigma", sc)) if s > 0]
    if moved or sf > 0:
        _check_reach(contacts, com, mu, torsion, moved, "friction_sigma" if sf > 0 else None)
    # every array is the validated grasps' own, moved by finite amounts within the limits just
    # checked, with unit normals: no second validation (which would normalise the normals again
    # and move them by an ulp, so that a sigma of 0 would not leave the grasp as given)
    return GraspBatch._trusted(contacts, normals, mu, com, torsion)


def _summary(
    values: np.ndarray,
    signed: np.ndarray,
    samples: int,
    confidence: float,
    edges: int,
    single: bool,
    missed: np.ndarray,
) -> ExpectedQuality:
    """The statistics of ``(n, samples)`` values of ``Q_l^-`` and of the signed ``Q_l^-``."""
    mean_Q, std_Q, lo_Q, hi_Q = t_interval(values, confidence)
    mean_q, std_q, lo_q, hi_q = t_interval(signed, confidence)
    lo_Q = np.maximum(lo_Q, 0.0)
    hits = np.sum(values > 0, axis=1)
    p = hits / samples
    p_lo, p_hi = wilson_interval(hits, samples, confidence)
    method = (
        f"mean_Q, mean_q: Student t interval, mean +- t(N - 1, (1 + c) / 2) s / sqrt(N) (s the "
        f"sample standard deviation, N = {samples} samples; asymptotic, by the central limit "
        "theorem; mean_Q's lower end clipped at 0); p_force_closure (Q_l^- > 0): Wilson score "
        f"interval; confidence c = {confidence:g}; l = {edges} edges"
    )

    def out(a: np.ndarray) -> Value:
        return float(a[0]) if single else a

    return ExpectedQuality(
        mean_Q=out(mean_Q),
        mean_Q_interval=(out(lo_Q), out(hi_Q)),
        mean_q=out(mean_q),
        mean_q_interval=(out(lo_q), out(hi_q)),
        p_force_closure=out(p),
        p_interval=(out(p_lo), out(p_hi)),
        samples=samples,
        std_Q=out(std_Q),
        std_q=out(std_q),
        method=method,
        missed=int(missed[0]) if single else missed,
        confidence=confidence,
        edges=edges,
    )


def _values(
    batch: GraspBatch, edges: int, workers: int | None, model: Model
) -> tuple[np.ndarray, np.ndarray]:
    """``Q_l^-`` of every grasp (one ``evaluate`` call) and the signed ``Q_l^-`` (Qhull again
    only on the grasps whose ``Q_l^-`` is 0: elsewhere the two are the same number)."""
    values = evaluate(batch, edges, workers=workers, model=model).values
    signed = values.copy()
    zero = np.flatnonzero(values == 0)
    if len(zero):
        margins = quality_lower(batch.subset(zero), edges, True, workers, model=model)
        signed[zero] = np.minimum(margins, 0.0)
    return values, signed


def expected_quality(
    g: AnyGrasp,
    samples: int = 100,
    position_sigma: float = 0.0,
    normal_sigma: float = 0.0,
    friction_sigma: float = 0.0,
    com_sigma: float = 0.0,
    seed: int = 0,
    edges: int = 8,
    confidence: float = 0.95,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> ExpectedQuality:
    """The Monte-Carlo robust quality of a grasp or of each grasp of a batch: ``samples`` draws
    of ``perturb_grasps`` (its doc states the distributions exactly: contacts moved by
    ``N(0, position_sigma^2 I)``, normals turned by a half-normal angle of scale
    ``normal_sigma`` about a uniform perpendicular axis, friction scaled by ``max(FRICTION_FLOOR,
    1 + N(0, friction_sigma^2))``, the centre of mass moved by ``N(0, com_sigma^2 I)``), all
    evaluated in one ``evaluate`` call (``edges``, ``workers`` and the model keywords are its
    own: ``metric``, ``torque_scale`` or ``model=``), summarised as an ``ExpectedQuality`` with
    Student t intervals for the means and the Wilson interval for the probability of force
    closure at ``confidence`` (module doc).  Floats for a ``Grasp``, ``(n,)`` arrays for a
    batch.

    Refused naming the argument: a sigma that is negative, NaN or infinite, ``samples`` not an
    integer ``>= 1``, ``seed`` not an integer ``>= 0``, ``confidence`` outside ``(0, 1)``, bad
    ``edges``, ``workers`` or model keywords, and sigmas so large that a perturbed grasp's
    wrench scale would overflow.

    Parameters
    ----------
    g : Grasp or GraspBatch
        The grasp, or ``n`` grasps.
    samples : int, optional
        Draws per grasp, ``>= 1`` (default 100).
    position_sigma : float, optional
        The standard deviation ``>= 0`` of the contacts' isotropic Gaussian moves (the grasp's
        length unit, e.g. metres); default 0.
    normal_sigma : float, optional
        The scale ``>= 0`` of the normals' half-normal turn, in radians; default 0.
    friction_sigma : float, optional
        The relative standard deviation ``>= 0`` of the friction; default 0.
    com_sigma : float, optional
        The standard deviation ``>= 0`` of the centre of mass's move (the grasp's length
        unit); default 0.
    seed : int, optional
        The seed ``>= 0`` of ``numpy.random.default_rng`` (default 0).
    edges : int, optional
        The ``l`` of the evaluated ``Q_l^-`` (default 8).
    confidence : float, optional
        The level of the intervals, in ``(0, 1)`` (default 0.95).
    workers : int, optional
        Threads of ``evaluate`` (None: one per core).
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric (as in ``evaluate``).
    torque_scale : float or "unit", optional
        Keyword only: the torque scale ``lambda > 0``.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    ExpectedQuality
        The means with their intervals and the probability of force closure: floats for a
        ``Grasp``, ``(n,)`` arrays for a batch.

    Raises
    ------
    InvalidArgumentError
        As listed above, naming the argument.
    InvalidGraspError
        ``g`` is neither a ``Grasp`` nor a ``GraspBatch``.

    See Also
    --------
    perturb_grasps : The draws.
    robustness : A certified radius and box instead of a sample.

    Notes
    -----
    A sample statistic, not a certificate: the Student t interval is asymptotic (module doc).
    ``p_force_closure`` counts ``Q_l^- > 0``, which proves ``q > 0``; a draw within Lemma
    3.2's ``Err(r, l)`` of the boundary may count as not force closure.

    Examples
    --------
    >>> import numpy as np
    >>> import graspq_verify as gv
    >>> a = np.radians([0.0, 120.0, 240.0])
    >>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
    >>> c /= np.linalg.norm(c, axis=1, keepdims=True)
    >>> g = gv.Grasp(c, -c, mu=0.5)  # three fingers on the unit sphere
    >>> e = gv.expected_quality(g, samples=50, position_sigma=0.02, normal_sigma=0.05,
    ...                         seed=0, workers=1)
    >>> round(e.mean_Q, 2), e.p_force_closure, e.samples
    (0.25, 1.0, 50)
    >>> lo, hi = e.mean_Q_interval
    >>> bool(lo <= e.mean_Q <= hi)
    True

    With every sigma 0 each draw is the grasp itself: the mean is its ``Q_l^-``.

    >>> e0 = gv.expected_quality(g, samples=5, workers=1)
    >>> bool(e0.mean_Q == gv.quality_lower(g, 8)), e0.std_Q
    (True, 0.0)
    """
    single = isinstance(g, Grasp)
    batch = as_batch(g)
    edges = check_edges(edges)
    confidence = _confidence(confidence)
    workers = validate.workers(workers)
    chosen = model_from(model, metric, torque_scale)
    draws = perturb_grasps(
        batch, samples, position_sigma, normal_sigma, friction_sigma, com_sigma, seed
    )
    values, signed = _values(draws, edges, workers, chosen)
    shape = (len(batch), int(samples))
    missed = np.zeros(len(batch), dtype=np.int64)
    return _summary(
        values.reshape(shape),
        signed.reshape(shape),
        int(samples),
        confidence,
        edges,
        single,
        missed,
    )


def rotations(xi: np.ndarray) -> np.ndarray:
    """``exp([xi]_x)`` for rotation vectors ``xi`` (``(..., 3)``): the rotation by ``|xi|``
    radians about ``xi / |xi|`` (Rodrigues' formula; the identity, exactly, where ``xi = 0``)."""
    angle = np.linalg.norm(xi, axis=-1)
    safe = np.where(angle > 0, angle, 1.0)
    k = xi / safe[..., None]
    skew = np.zeros((*xi.shape[:-1], 3, 3))
    skew[..., 0, 1], skew[..., 0, 2], skew[..., 1, 2] = -k[..., 2], k[..., 1], -k[..., 0]
    skew[..., 1, 0], skew[..., 2, 0], skew[..., 2, 1] = k[..., 2], -k[..., 1], k[..., 0]
    s, c = np.sin(angle)[..., None, None], (1.0 - np.cos(angle))[..., None, None]
    rot = np.eye(3) + s * skew + c * (skew @ skew)
    return np.where((angle > 0)[..., None, None], rot, np.eye(3))


def perturb_poses(
    poses: np.ndarray,
    offsets: np.ndarray,
    approach: npt.ArrayLike,
    samples: int,
    translation_sigma: float,
    rotation_sigma: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """``samples`` perturbed copies of each checked pose (``(k, 4, 4)``; ``offsets`` ``(k,)`` the
    contact offsets ``d`` along the gripper's ``approach`` axis), ``(k * samples, 4, 4)``, row
    ``i * samples + s`` draw ``s`` of pose ``i``: the jaw centre ``c = p + d R a`` moves to
    ``c + translation_sigma T`` and the gripper turns about it to ``R' = exp([rotation_sigma
    Xi]_x) R``, ``T, Xi ~ N(0, I_3)`` (in the object's frame; isotropic, so the gripper's frame
    gives the same distribution), drawn from ``rng`` in that order.  The new origin is ``p' = p
    + translation_sigma T + d (R a - R' a)``, so that ``p' + d R' a = c + translation_sigma T``
    and a sigma of 0 leaves its part bit for bit as given.  This is Dex-Net's
    ``ParallelJawGraspPoseGaussianRV``: its grasp centre drawn from ``N(center, sigma_trans^2
    I)`` and its axis turned by ``expm(skew(xi))``, ``xi ~ N(0, sigma_rot^2 I)``.
    """
    k = len(poses)
    dt = rng.standard_normal((k, samples, 3))
    xi = rng.standard_normal((k, samples, 3))
    rot = np.repeat(poses[:, :3, :3], samples, axis=0)
    origin = np.repeat(poses[:, :3, 3], samples, axis=0)
    d = np.repeat(offsets, samples)
    a = np.asarray(approach, dtype=float)
    out = np.repeat(poses, samples, axis=0)
    if rotation_sigma > 0:
        turned = rotations(rotation_sigma * xi.reshape(-1, 3)) @ rot
        shift = d[:, None] * (np.einsum("kij,j->ki", rot, a) - np.einsum("kij,j->ki", turned, a))
        out[:, :3, :3] = turned
    else:
        shift = np.zeros_like(origin)
    out[:, :3, 3] = origin + translation_sigma * dt.reshape(-1, 3) + shift
    return out


def expected_pose_quality(
    obj: ObjectSource,
    pose: npt.ArrayLike,
    width: npt.ArrayLike,
    gripper: GripperSource,
    samples: int = 100,
    translation_sigma: float = 0.0,
    rotation_sigma: float = 0.0,
    friction_sigma: float = 0.0,
    seed: int = 0,
    torsion: npt.ArrayLike = 0.0,
    edges: int = 8,
    confidence: float = 0.95,
    mu: npt.ArrayLike | None = None,
    depth: npt.ArrayLike | None = None,
    workers: int | None = None,
    *,
    metric: Metric | str = "L1",
    torque_scale: float = 1.0,
    model: Model | None = None,
) -> ExpectedQuality:
    """The robust quality of parallel-jaw gripper poses on a mesh, as Dex-Net computes it: each
    pose is perturbed ``samples`` times (``perturb_poses``: the jaw centre moved by
    ``N(0, translation_sigma^2 I)``, the gripper turned about it by ``exp([xi]_x)``, ``xi ~
    N(0, rotation_sigma^2 I)``), the contacts re-cast on the mesh by ``objects.jaw_from_pose``
    (one call for every draw of every pose; ``obj``, ``pose``, ``width``, ``gripper``, ``mu``,
    ``torsion`` and ``depth`` are its own), friction scaled per draw by ``max(FRICTION_FLOOR,
    1 + N(0, friction_sigma^2))`` as in ``perturb_grasps``, and every draw that gives a grasp
    evaluated in one ``evaluate`` call.  A draw whose jaws give no grasp (a finger misses the
    object, or starts inside it) counts as ``Q = q = 0``, not force closure, and
    ``ExpectedQuality.missed`` says how many there were.  Floats for one pose (``(4, 4)``),
    ``(n,)`` arrays for ``(n, 4, 4)``; ``seed``, ``edges``, ``confidence``, ``workers`` and the
    model keywords as in ``expected_quality``.  Needs the ``objects`` extra.

    With every sigma 0 the mean is ``evaluate(jaw_from_pose(...))``'s value exactly, for a pose
    whose jaws give a grasp (``missed == samples`` otherwise).  Refused naming the argument: what
    ``jaw_from_pose`` refuses (checked once, before drawing), a bad sigma, ``samples``, ``seed``
    or ``confidence``.

    Parameters
    ----------
    obj : GraspObject, trimesh.Trimesh, str or path
        The object (``objects.load_object``'s sources, e.g. ``"ycb:mustard_bottle"``).
    pose : array_like, shape (4, 4) or (n, 4, 4)
        Rigid transforms from the gripper frame to the object's (translations in metres).
    width : float or array_like, shape (n,)
        The opening, ``> 0`` and at most the gripper's ``max_width`` (metres).
    gripper : Gripper or str
        A ``Gripper`` or a preset's name (``"franka_panda"``, ``"graspnet"``, ``"dexnet"``).
    samples : int, optional
        Draws per pose, ``>= 1`` (default 100).
    translation_sigma : float, optional
        The standard deviation ``>= 0`` of the jaw centre's move (metres); default 0.
    rotation_sigma : float, optional
        The standard deviation ``>= 0`` of the rotation vector's entries (radians); default 0.
    friction_sigma : float, optional
        The relative standard deviation ``>= 0`` of the friction; default 0.
    seed : int, optional
        The seed ``>= 0`` of ``numpy.random.default_rng`` (default 0).
    torsion : float or array_like, shape (2,), optional
        The fingers' torsional friction ``>= 0`` (metres: a moment per unit normal force);
        jaws need ``torsion > 0`` for force closure.
    edges : int, optional
        The ``l`` of ``Q_l^-`` (default 8).
    confidence : float, optional
        The level of the intervals, in ``(0, 1)`` (default 0.95).
    mu : float or array_like, shape (2,), optional
        The fingers' friction ``> 0`` (default the object's ``mu``).
    depth : float or array_like, shape (n,), optional
        The contact offset along the approach axis (metres; default the gripper's ``offset``).
    workers : int, optional
        Threads of ``evaluate`` (None: one per core).
    metric : {"L1", "Linf"}, optional
        Keyword only: the metric (as in ``evaluate``).
    torque_scale : float or "unit", optional
        Keyword only: the torque scale ``lambda > 0``.
    model : Model, optional
        Keyword only: the model, instead of ``metric`` and ``torque_scale``.

    Returns
    -------
    ExpectedQuality
        Floats for one pose, ``(n,)`` arrays for ``n``; ``missed`` counts the draws whose jaws
        gave no grasp.

    Raises
    ------
    InvalidArgumentError
        What ``jaw_from_pose`` refuses, a bad sigma, ``samples``, ``seed``, ``confidence``,
        ``edges``, ``workers`` or model keywords, naming the argument.
    MissingExtraError
        The ``objects`` extra (trimesh) is not installed.

    References
    ----------
    .. [1] J. Mahler et al., "Dex-Net 2.0: Deep Learning to Plan Robust Grasps with Synthetic
       Point Clouds and Analytic Grasp Metrics", Robotics: Science and Systems, 2017.

    Examples
    --------
    A jaw closing on a 4 cm x 4 cm x 10 cm box, with soft fingers:

    >>> import numpy as np
    >>> import trimesh
    >>> import graspq_verify as gv
    >>> from graspq_verify import objects
    >>> box = objects.load_object(trimesh.creation.box(extents=[0.04, 0.04, 0.1]), mu=0.5)
    >>> e = gv.expected_pose_quality(box, np.eye(4), 0.05, "dexnet", samples=10,
    ...                              translation_sigma=0.005, rotation_sigma=0.05,
    ...                              torsion=0.005, edges=4, workers=1)
    >>> e.samples, bool(0.0 <= e.p_force_closure <= 1.0), bool(e.mean_Q > 0)
    (10, True, True)
    """
    from ..objects.contacts import as_object
    from ..objects.errors import ContactError
    from ..objects.gripper import as_gripper, check_poses, contact_offsets, jaw_centers, per_pose
    from ..objects.gripper import jaw_from_pose as cast_jaws

    samples = validate.integer("samples", samples)
    seed = validate.integer("seed", seed, least=0)
    st, sr = (
        _sigma("translation_sigma", translation_sigma),
        _sigma("rotation_sigma", rotation_sigma),
    )
    sf = _sigma("friction_sigma", friction_sigma)
    edges = check_edges(edges)
    confidence = _confidence(confidence)
    workers = validate.workers(workers)
    chosen = model_from(model, metric, torque_scale)
    # checked here as parallel_jaw checks them, since a call whose draws all miss casts no grasp
    fingers = [] if mu is None else [("mu", validate.number("mu", mu, positive=True))]
    fingers.append(("torsion", validate.number("torsion", torsion, nonnegative=True)))
    for field, arr in fingers:
        if arr.shape not in ((), (2,)):
            raise validate.error(field, f"must be a number or one per finger, got {arr.shape}")
    g = as_gripper(gripper)
    target = as_object(obj)
    poses, batch = check_poses(pose)
    n = len(poses)
    widths = per_pose("width", width, n, batch, positive=True)
    jaw_centers(g, poses, widths, depth, batch)  # refuses a width above the maximum, a bad depth
    d = contact_offsets(g, depth, n, batch)
    rng = np.random.default_rng(seed)
    drawn = perturb_poses(poses, d, g.approach, samples, st, sr, rng)
    factor = _friction_factors(rng, (n * samples,), sf)
    k = n * samples
    values, signed = np.zeros(k), np.zeros(k)
    try:
        jaws = cast_jaws(
            target,
            drawn,
            np.repeat(widths, samples),
            g,
            mu=mu,
            torsion=torsion,
            depth=np.repeat(d, samples),
        )
    except ContactError:  # no draw of any pose gives a grasp (the inputs were checked above)
        hit = np.zeros(0, dtype=np.int64)
    else:
        cast_batch = cast(GraspBatch, jaws)  # a batch of poses gives a batch
        hit = np.asarray(cast_batch.meta["index"], dtype=np.int64)
        if sf > 0:
            mu_hit = _scaled_mu(cast_batch.mu, factor[hit])
            _check_reach(
                cast_batch.contacts,
                cast_batch.center_of_mass,
                mu_hit,
                cast_batch.torsion,
                [],
                "friction_sigma",
            )
            cast_batch = GraspBatch._trusted(
                cast_batch.contacts,
                cast_batch.normals,
                mu_hit,
                cast_batch.center_of_mass,
                cast_batch.torsion,
            )
        values[hit], signed[hit] = _values(cast_batch, edges, workers, chosen)
    missed = samples - np.bincount(hit // samples, minlength=n)
    shape = (n, samples)
    return _summary(
        values.reshape(shape),
        signed.reshape(shape),
        samples,
        confidence,
        edges,
        not batch,
        missed.astype(np.int64),
    )
