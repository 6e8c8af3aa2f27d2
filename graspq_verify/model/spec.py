"""The measuring choices: the metric and the torque scale, checked once, as a ``Model``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, cast

from .. import validate
from ..conventions import OBJECT_CONVENTIONS, object_scale_message
from ..conventions import TORQUE_CONVENTIONS as TORQUE_CONVENTIONS
from ..errors import InvalidArgumentError
from .metrics import RULES, Metric, MetricRule


def check_metric(metric: Any) -> Metric:
    """The name of a registered metric (``metrics.RULES``): ``"L1"`` or ``"Linf"`` (``"L∞"``,
    ``"linf"``, ``"inf"`` are accepted for the latter), any case."""
    if isinstance(metric, str):
        key = metric.strip().lower()
        for name, rule in RULES.items():
            if key == name.lower() or key in rule.aliases:
                return cast(Metric, name)
    raise InvalidArgumentError("metric", f"must be one of {', '.join(RULES)}, got {metric!r}")


def check_torque_scale(torque_scale: Any) -> float:
    """A finite ``lambda > 0`` (torques are multiplied by it), or ``"unit"`` (1).

    ``"graspit"`` and ``"dexnet"`` are refused with what to pass instead: their number is the
    object's (``conventions.OBJECT_SCALES``), which a grasp does not know.
    """
    if isinstance(torque_scale, str):
        name = torque_scale.strip().lower()
        if name == "unit":
            return 1.0
        if name in OBJECT_CONVENTIONS:
            raise InvalidArgumentError("torque_scale", object_scale_message(name))
        raise InvalidArgumentError(
            "torque_scale",
            f"must be a number > 0 or one of {', '.join(TORQUE_CONVENTIONS)}, got {torque_scale!r}",
        )
    value = validate.number("torque_scale", torque_scale)
    if value.ndim != 0:
        raise InvalidArgumentError("torque_scale", f"must be one number, got shape {value.shape}")
    if not value > 0:
        raise InvalidArgumentError("torque_scale", f"must be > 0, got {float(value)!r}")
    return float(value)


@dataclass(frozen=True)
class Model:
    """How wrenches are measured: the metric and the torque scale ``lambda``.

    ``Model()`` is the paper's: L1 and torques in the units of the contacts.  The contact
    physics (per-contact ``mu``, soft-finger ``torsion``) comes from the grasp.  Every quality
    function takes one as ``model=``, or its two fields as ``metric=`` and ``torque_scale=``.
    A frozen dataclass: models compare and hash by their fields.

    Parameters
    ----------
    metric : str, default "L1"
        A registered metric (``METRICS``: ``"L1"`` or ``"Linf"``; ``"L∞"``, ``"linf"``,
        ``"inf"`` are accepted for the latter), any case; stored by its name.
    torque_scale : float or "unit", default 1.0
        A finite ``lambda > 0``: the wrench of a force ``f`` at ``c`` is
        ``(f, lambda (c - z) x f)`` (``"unit"`` is 1).

    Attributes
    ----------
    metric : str
        The metric's name, ``"L1"`` or ``"Linf"`` (or a registered one).
    torque_scale : float
        ``lambda``.
    is_default : bool
        The paper's model: L1 and ``lambda = 1``.
    rule : MetricRule
        The metric's operations (``metrics.py``).
    l1 : Model
        The same torque scale under L1 (the model of ``S`` itself).

    Raises
    ------
    InvalidArgumentError
        ``metric`` not a registered metric (named ``metric``); ``torque_scale`` not one finite
        number ``> 0``, or ``"graspit"`` / ``"dexnet"``, which are an object's number (the
        message says to pass ``obj.torque_scale(name)``), or another string (named
        ``torque_scale``).

    See Also
    --------
    METRICS : The built-in metrics.

    Notes
    -----
    ``"L1"`` is the paper's ``S(g) = conv(W_1 ∪ .. ∪ W_m)`` (the normal forces sum to 1);
    ``"Linf"`` is ``S_inf = conv({0} ∪ W_1) ⊕ .. ⊕ conv({0} ∪ W_m)`` (each normal force at
    most 1), ``docs/theory.md``, "Contact models".  For hard contacts a torque scale ``lambda``
    is the unscaled model on the contacts moved to ``z + lambda (c_i - z)``.

    Examples
    --------
    >>> import graspq_verify as gv
    >>> gv.Model() == gv.Model("l1", "unit"), gv.Model().is_default
    (True, True)
    >>> m = gv.Model("inf", 0.5)
    >>> m, m.l1.metric, m.to_dict()
    (Model(metric='Linf', torque_scale=0.5), 'L1', {'metric': 'Linf', 'torque_scale': 0.5})
    >>> try:
    ...     gv.Model("L2")
    ... except gv.InvalidArgumentError as err:
    ...     print(err)
    metric: must be one of L1, Linf, got 'L2'
    """

    metric: Metric = "L1"
    torque_scale: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "metric", check_metric(self.metric))
        object.__setattr__(self, "torque_scale", check_torque_scale(self.torque_scale))

    @property
    def is_default(self) -> bool:
        return self.metric == "L1" and self.torque_scale == 1.0

    @property
    def rule(self) -> MetricRule:
        """The metric's operations (``metrics.py``): what every layer asks instead of the name."""
        return RULES[self.metric]

    @property
    def l1(self) -> Model:
        """The same torque scale under L1: the model of ``S`` itself, whose sign of ``q`` and
        distance ``dist(0, S)`` every metric shares (rejection, the distance program)."""
        return self if self.metric == "L1" else Model("L1", self.torque_scale)

    def to_dict(self) -> dict[str, Any]:
        return {"metric": self.metric, "torque_scale": self.torque_scale}


DEFAULT = Model()


def model_of(metric: Any = "L1", torque_scale: Any = 1.0) -> Model:
    """The ``Model`` of a quality function's ``metric=`` and ``torque_scale=`` arguments."""
    if isinstance(metric, Model):
        return metric
    if isinstance(metric, str) and metric == "L1" and type(torque_scale) is float:
        if torque_scale == 1.0:
            return DEFAULT
    return Model(metric, torque_scale)


def model_from_keywords(metric: Any, torque_scale: Any) -> Model:
    """``model_of`` at an API boundary: each keyword checked on its own first, so that a bad one
    is named (``model_of`` compares with the defaults before validating); the defaults without
    the checks' cost."""
    if (type(metric), metric, type(torque_scale), torque_scale) == (str, "L1", float, 1.0):
        return DEFAULT
    if not isinstance(metric, Model):
        check_metric(metric)
        check_torque_scale(torque_scale)
    return model_of(metric, torque_scale)


def model_from(model: Any, metric: Any, torque_scale: Any) -> Model:
    """The ``Model`` of a public function's keywords, turned into one once at the boundary:
    ``model=`` (a ``Model``), or the public spelling ``metric=`` / ``torque_scale=``.

    Both at once are refused (``InvalidArgumentError`` naming ``model``) when ``metric`` or
    ``torque_scale`` is not its default: the call would state two models.  (A default value
    given explicitly beside ``model=`` cannot be told from an omitted one.)
    """
    if model is None:
        return model_from_keywords(metric, torque_scale)
    if not isinstance(model, Model):
        raise InvalidArgumentError(
            "model", f"must be a graspq_verify.Model, got {type(model).__name__}"
        )
    default_scale = (
        isinstance(torque_scale, (int, float))
        and not isinstance(torque_scale, bool)
        and torque_scale == 1.0
    )
    if not (isinstance(metric, str) and metric == "L1") or not default_scale:
        raise InvalidArgumentError(
            "model",
            f"given together with metric={metric!r} / torque_scale={torque_scale!r}: pass the "
            "model once, as model= or as metric= and torque_scale=",
        )
    return model
