"""graspq-verify: evaluate, bound and certify the classical L1 (Ferrari–Canny) grasp quality.

Re-verifies Pokorny & Kragic, "Classical Grasp Quality Evaluation: New Algorithms and Theory".
The public API is ``__all__``: the grasp data, the classical values, the paper's algorithms,
the batch pipeline (``evaluate``), the certified layer, the contact models (``Model``) and the
errors (all ``GraspqError``).

Examples
--------
Three fingers on the unit sphere (inward normals, friction 0.5), certified and re-checked:

>>> import numpy as np
>>> import graspq_verify as gv
>>> a = np.radians([0.0, 120.0, 240.0])
>>> c = np.stack([np.cos(a), np.sin(a), [0.1, -0.15, 0.05]], axis=1)
>>> c /= np.linalg.norm(c, axis=1, keepdims=True)
>>> g = gv.Grasp(c, -c, mu=0.5)
>>> cert = gv.certify(g, tol=0.05)
>>> cert.verdict, gv.verify_certificate(g, gv.Certificate.from_json(cert.to_json()))
('stable', True)
>>> bool(gv.quality_lower(g, 8) <= cert.Q_upper)  # the classical Q_8^- is below Q
True
"""

from __future__ import annotations

from . import audit, socp
from .bounds import contact_radius, error_bound, grasp_distance, lipschitz_constant
from .bracket import Bracket, exact_bracket
from .certify import Certificate, certify, check_certificate, verify_certificate
from .classical import hull_quality, quality_lower, quality_outer
from .cones import friction_edges, rotation_to_normal
from .distributed import ChunkSummary, evaluate_dataset
from .errors import (
    CertificateError,
    GraspqError,
    HullError,
    InvalidArgumentError,
    InvalidGraspError,
)
from .grasp import Grasp, GraspBatch
from .minimum_friction import MinFriction, min_friction, verify_min_friction
from .model import METRICS, Model, error_bounds, lipschitz_constants, support_function
from .pipeline import Evaluation, evaluate
from .rejection import RejectionResult, reject_unstable
from .robustness import (
    ExpectedQuality,
    Robustness,
    expected_pose_quality,
    expected_quality,
    robustness,
)
from .sampling import sample_grasps
from .upper_bound import UpperBoundResult, upper_bound
from .wrench import grasp_matrix, support_subgradient

__version__ = "0.2.0"

__all__ = [
    "Grasp",
    "GraspBatch",
    "GraspqError",
    "InvalidArgumentError",
    "InvalidGraspError",
    "HullError",
    "CertificateError",
    "quality_lower",
    "quality_outer",
    "hull_quality",
    "evaluate",
    "Evaluation",
    "evaluate_dataset",
    "ChunkSummary",
    "reject_unstable",
    "upper_bound",
    "RejectionResult",
    "UpperBoundResult",
    "support_function",
    "support_subgradient",
    "grasp_matrix",
    "friction_edges",
    "rotation_to_normal",
    "error_bound",
    "lipschitz_constant",
    "Model",
    "METRICS",
    "error_bounds",
    "lipschitz_constants",
    "grasp_distance",
    "contact_radius",
    "exact_bracket",
    "Bracket",
    "certify",
    "Certificate",
    "check_certificate",
    "verify_certificate",
    "sample_grasps",
    "min_friction",
    "MinFriction",
    "verify_min_friction",
    "robustness",
    "Robustness",
    "expected_quality",
    "expected_pose_quality",
    "ExpectedQuality",
    "socp",
    "audit",
    "__version__",
]
