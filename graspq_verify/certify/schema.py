"""The JSON Schema of certificates, shipped with the package (``certificate.schema.json``).

It describes the documents ``Certificate.to_json`` writes and ``Certificate.from_json`` reads,
and those of ``MinFriction``: structure only (keys, types, signs, enumerations).  Whether the
claims hold is what ``check_certificate`` (``graspq-verify verify``) re-checks.  Loading it needs
only the standard library; validating with it needs a JSON Schema validator (``jsonschema``,
the ``test`` extra), which the package never imports.
"""

from __future__ import annotations

import json
from importlib import resources
from typing import Any

from ..errors import InvalidArgumentError

#: The schema's file name inside ``graspq_verify/certify``.
SCHEMA_FILE = "certificate.schema.json"

#: The document kinds the schema defines (its ``$defs``), by name.
KINDS = ("certificate", "min_friction")


def certificate_schema(kind: str | None = None) -> dict[str, Any]:
    """The JSON Schema of certificates (draft 2020-12), as a dict.

    Parameters
    ----------
    kind : {None, "certificate", "min_friction"}
        ``None``: either document (``oneOf``); a name: a schema whose root is that definition,
        so that a validator's messages name that document's fields.

    Returns
    -------
    dict
        The schema read from ``certificate.schema.json`` in the package.

    Raises
    ------
    InvalidArgumentError
        ``kind`` is none of these.

    Examples
    --------
    >>> from graspq_verify.certify import certificate_schema
    >>> schema = certificate_schema("certificate")
    >>> schema["$ref"]
    '#/$defs/certificate'
    >>> schema["$defs"]["certificate"]["properties"]["verdict"]["enum"]
    ['stable', 'unstable', 'marginal', 'undecided']
    """
    text = resources.files(__package__).joinpath(SCHEMA_FILE).read_text(encoding="utf-8")
    schema: dict[str, Any] = json.loads(text)
    if kind is None:
        return schema
    if kind not in KINDS:
        raise InvalidArgumentError("kind", f"must be one of {', '.join(KINDS)} or None")
    return {
        "$schema": schema["$schema"],
        "$ref": f"#/$defs/{kind}",
        "$defs": schema["$defs"],
    }
