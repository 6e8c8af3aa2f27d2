"""Audit other implementations: find the claimed qualities no sound implementation could return.

``audit`` referees the claimed values of a batch (``referee.py``); ``read_claims`` and
``write_claims`` handle claims files (``files.py``: the format); ``write_report`` writes the audit
report (``document.py``: HTML, Markdown, JSON, a plot and one certificate per impossible claim);
``audit_callable`` drives a quality function with Hypothesis (``fuzz.py``, strategies in
``strategies.py``; needs the ``audit`` extra).  ``conventions.py`` reads the peers' conventions.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import MissingExtraError
from .conventions import CONVENTIONS, Convention, convention_of
from .files import Claims, read_claims, write_claims
from .fuzz import INVARIANCES, CallableAudit, Violation, audit_callable
from .referee import KINDS, RULES, STAGES, Audit, Finding, audit


def write_report(
    result: Audit,
    out: str | Path,
    ids: list[str] | None = None,
    source: str = "",
    worst: int = 20,
) -> dict[str, Path]:
    """Write the audit report into the directory ``out`` (``document.write_report``; matplotlib
    is imported only here).

    Parameters
    ----------
    result : Audit
        What ``audit`` returned.
    out : str or path
        The directory (made if missing).
    ids : list of str, optional
        Grasp labels (ignored unless one per grasp).
    source : str, optional
        Where the claims came from, for the report's text.
    worst : int, optional
        How many of the worst claims to list (default 20).

    Returns
    -------
    dict of str to pathlib.Path
        ``"html"`` (``index.html``), ``"markdown"``, ``"json"``, ``"plot"`` and one
        ``"certificate <i>"`` per impossible claim.

    Examples
    --------
    >>> import tempfile
    >>> import graspq_verify as gv
    >>> from graspq_verify import audit
    >>> batch = gv.sample_grasps(20, seed=0)
    >>> claims = gv.evaluate(batch, 8, workers=1).values
    >>> claims[0] = 0.3
    >>> paths = audit.write_report(audit.audit(batch, claims, workers=1), tempfile.mkdtemp())
    >>> sorted(paths)
    ['certificate 0', 'html', 'json', 'markdown', 'plot']
    """
    from .document import write_report as write

    return write(result, out, ids, source, worst)


__all__ = [
    "audit",
    "Audit",
    "Finding",
    "KINDS",
    "RULES",
    "STAGES",
    "Convention",
    "CONVENTIONS",
    "convention_of",
    "Claims",
    "read_claims",
    "write_claims",
    "write_report",
    "audit_callable",
    "CallableAudit",
    "Violation",
    "INVARIANCES",
    "MissingExtraError",
]
