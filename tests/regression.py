"""The regression fixture: what every public computation returns on fixed grasps, bit for bit.

``snapshot()`` evaluates ``quality_lower``, ``quality_outer``, ``support_function``,
``reject_unstable``, ``upper_bound``, ``exact_bracket``, ``certify`` (the certificate's JSON),
``evaluate`` (with ``certified=True``), ``min_friction`` and ``audit`` on seeded grasps of the
paper's ``D(r)`` under every model: L1 and Linf, hard and soft contacts, per-contact friction
and a torque scale.  Floats are stored as ``float.hex`` strings, so equality is bitwise; timings
and package versions are left out.  ``tests/test_regression.py`` compares a fresh snapshot with
the committed one (``tests/data/regression.json.gz``).

A change that is meant to move a number regenerates the fixture and says so in CHANGELOG.md:

    python -m tests.regression --write
"""

from __future__ import annotations

import argparse
import dataclasses
import gzip
import json
from pathlib import Path
from typing import Any

import numpy as np

import graspq_verify as gv
from graspq_verify.audit import audit

FIXTURE = Path(__file__).resolve().parent / "data" / "regression.json.gz"

#: Left out of the snapshot: they measure the machine, not the mathematics.
UNSTABLE_KEYS = frozenset({"timings", "versions", "seconds"})

#: The models: the grasp's physics (per-contact friction, torsion) and the measuring choices.
#: Each has a batch size for the cheap functions and a few grasps for the certified ones (soft
#: and Linf certificates take up to seconds each).
MODELS: dict[str, dict[str, Any]] = {
    "L1-hard": {"metric": "L1", "torque_scale": 1.0, "torsion": 0.0, "per_contact": False},
    "L1-hard-mu_i": {"metric": "L1", "torque_scale": 1.0, "torsion": 0.0, "per_contact": True},
    "L1-hard-lambda": {"metric": "L1", "torque_scale": 0.5, "torsion": 0.0, "per_contact": False},
    "L1-soft": {"metric": "L1", "torque_scale": 1.0, "torsion": 0.05, "per_contact": False},
    "Linf-hard": {"metric": "Linf", "torque_scale": 1.0, "torsion": 0.0, "per_contact": False},
    "Linf-soft": {"metric": "Linf", "torque_scale": 2.0, "torsion": 0.05, "per_contact": True},
}
#: Grasps per model for the batch functions, and how many of them are certified.
BATCH, CERTIFIED = 40, 2
#: Edges per cone: Linf's Qhull input grows like (l + 1)^m, so it is measured at fewer edges.
EDGES = {"L1": 8, "Linf": 4}


def plain(value: Any) -> Any:
    """``value`` as JSON with every float a ``float.hex`` string (bitwise comparable)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return plain({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items() if str(k) not in UNSTABLE_KEYS}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "f":
            return {"shape": list(value.shape), "hex": [float(v).hex() for v in value.ravel()]}
        return {"shape": list(value.shape), "values": value.ravel().tolist()}
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (float, np.floating)):
        return float(value).hex()
    if isinstance(value, (int, np.integer)):
        return int(value)
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"cannot snapshot {type(value).__name__}")


def batch_of(name: str) -> gv.GraspBatch:
    """The seeded grasps of model ``name``: ``D(1)`` (half of them force closure at mu = 1)."""
    spec = MODELS[name]
    seed = sorted(MODELS).index(name)
    batch = gv.sample_grasps(BATCH, m=3, r=1.0, mu=1.0, seed=100 + seed)
    mu: Any = batch.mu
    if spec["per_contact"]:
        rng = np.random.default_rng(200 + seed)
        mu = rng.uniform(0.3, 1.2, size=(BATCH, 3))
    return gv.GraspBatch(batch.contacts, batch.normals, mu, batch.center_of_mass, spec["torsion"])


def _certified(batch: gv.GraspBatch, quality: np.ndarray) -> list[int]:
    """The grasps certified: the first force-closure ones and one that is not."""
    closed = [int(k) for k in np.flatnonzero(quality > 0)[: CERTIFIED - 1]]
    open_ = [int(k) for k in np.flatnonzero(quality <= 0)[:1]]
    return closed + open_


def snapshot_model(name: str) -> dict[str, Any]:
    spec = MODELS[name]
    model = {"metric": spec["metric"], "torque_scale": spec["torque_scale"]}
    batch = batch_of(name)
    edges = EDGES[spec["metric"]]
    rng = np.random.default_rng(300)
    directions = rng.normal(size=(8, 6))
    out: dict[str, Any] = {}
    lower = gv.quality_lower(batch, edges, signed=True, **model)
    out["quality_lower"] = lower
    out["quality_outer"] = gv.quality_outer(batch, edges, signed=True, **model)
    u = np.broadcast_to(directions, (len(batch), *directions.shape)).copy()
    out["support_function"] = gv.support_function(batch, u, **model)
    out["reject_unstable"] = gv.reject_unstable(batch, **model)
    out["upper_bound"] = gv.upper_bound(batch, restarts=2, iters=200, seed=0, **model)
    picked = _certified(batch, np.asarray(lower))
    out["certified"] = picked
    out["evaluate"] = gv.evaluate(batch.subset(picked), edges, certified=True, workers=1, **model)
    out["exact_bracket"] = [gv.exact_bracket(batch[k], **model) for k in picked]
    out["certify"] = [json.loads(gv.certify(batch[k], **model).to_json()) for k in picked]
    out["min_friction"] = [json.loads(gv.min_friction(batch[k]).to_json()) for k in picked]
    # claims: the classical value, one 1e-3 too high, one 1e-3 too low (Q >= 0)
    offsets = np.array([0.0, 1e-3, -1e-3])[: len(picked)]
    claims = np.maximum(np.asarray(lower)[picked] + offsets, 0.0)
    result = audit(batch.subset(picked), claims, edges=edges, workers=1, **model)
    audited = {
        f.name: getattr(result, f.name)
        for f in dataclasses.fields(result)
        if f.name not in ("certificates", "findings", "grasps")
    }
    audited["findings"] = [
        {"rule": f.rule, "excess": f.excess, "certificate": json.loads(f.certificate.to_json())}
        for f in result.findings
    ]
    out["audit"] = audited
    return plain(out)


#: The libraries whose arithmetic the numbers depend on: bitwise equality is a claim under the
#: same versions only (another Qhull, BLAS build or Clarabel moves the last digits).
LIBRARIES = ("numpy", "scipy", "clarabel", "cvxpy")


def library_versions() -> dict[str, str]:
    from importlib.metadata import version

    return {name: version(name) for name in LIBRARIES}


def snapshot() -> dict[str, Any]:
    """Every model's outputs, and the library versions they were computed with."""
    return {"libraries": library_versions(), **{name: snapshot_model(name) for name in MODELS}}


def load() -> dict[str, Any]:
    with gzip.open(FIXTURE, "rt") as fh:
        stored: dict[str, Any] = json.load(fh)
    return stored


def write() -> None:
    FIXTURE.parent.mkdir(exist_ok=True)
    text = json.dumps(snapshot(), sort_keys=True, separators=(",", ":"))
    with gzip.GzipFile(FIXTURE, "wb", mtime=0) as fh:
        fh.write(text.encode())
    print(f"wrote {FIXTURE} ({FIXTURE.stat().st_size / 1024:.0f} KiB)")


def differences(stored: Any, fresh: Any, where: str = "", limit: int = 10) -> list[str]:
    """Where two snapshots differ (the first ``limit`` places), as readable paths."""
    found: list[str] = []

    def walk(a: Any, b: Any, path: str) -> None:
        if len(found) >= limit:
            return
        if isinstance(a, dict) and isinstance(b, dict):
            for key in sorted(set(a) | set(b)):
                if key not in a or key not in b:
                    found.append(f"{path}/{key}: only in {'stored' if key in a else 'fresh'}")
                else:
                    walk(a[key], b[key], f"{path}/{key}")
        elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
            for k, (x, y) in enumerate(zip(a, b)):
                walk(x, y, f"{path}[{k}]")
        elif a != b:
            shown = [_value(a), _value(b)]
            found.append(f"{path}: stored {shown[0]}, fresh {shown[1]}")

    walk(stored, fresh, where)
    return found


def _value(x: Any) -> str:
    if isinstance(x, str) and x.startswith(("0x", "-0x", "inf", "-inf", "nan")):
        try:
            return repr(float.fromhex(x))
        except ValueError:
            return repr(x)
    text = repr(x)
    return text if len(text) < 80 else text[:77] + "..."


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="regenerate the fixture")
    args = parser.parse_args()
    if args.write:
        write()
    else:
        diff = differences(load(), snapshot())
        print("\n".join(diff) if diff else "bitwise equal")
        raise SystemExit(1 if diff else 0)
