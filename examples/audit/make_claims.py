"""Write ``claims.csv``, the bundled claims file: ``signed_magnitude`` scored on grasps of D(2).

    python examples/audit/make_claims.py [--n 30] [--seed 0] [--out examples/audit/claims.csv]

``signed_magnitude`` (``implementations.py``) returns ``|q|``, so every grasp of the sample
outside force closure carries a positive claimed ``Q``, which the audit proves impossible; on the
force-closure grasps its value is the 8-edge ``Q_8^-`` and passes.  The file is the input of
``graspq-verify audit examples/audit/claims.csv --edges 8`` (``README.md`` beside this script).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from graspq_verify import sample_grasps
from graspq_verify.audit import write_claims

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from implementations import signed_magnitude  # noqa: E402  (beside this script)


def make_claims(path: str | Path, n: int = 30, seed: int = 0) -> None:
    """Score ``n`` grasps of D(2) (``seed``) with ``signed_magnitude`` and write them to
    ``path`` (CSV), headed by a comment saying how the file was made."""
    batch = sample_grasps(n, m=3, r=2.0, mu=1.0, seed=seed)
    claims = [signed_magnitude(g.contacts, g.normals, g.mu, g.center_of_mass) for g in batch]
    ids = [f"d2-{k:02d}" for k in range(n)]
    path = Path(path)
    write_claims(path, batch, claims, ids=ids)
    body = path.read_text()
    path.write_text(
        f"# signed_magnitude (examples/audit/implementations.py) on {n} grasps of D(2), seed "
        f"{seed}\n# written by: python examples/audit/make_claims.py --n {n} --seed {seed}\n" + body
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=30, help="grasps of D(2) (default 30)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=str(HERE / "claims.csv"), help="the CSV file to write")
    args = parser.parse_args()
    make_claims(args.out, args.n, args.seed)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
