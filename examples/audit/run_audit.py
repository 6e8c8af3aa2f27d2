"""Audit the example quality functions: claims on D(2), then Hypothesis on the callables.

    python examples/audit/run_audit.py [--n 600] [--examples 25] [--seed 0] [--out DIR]
                                       [--shrink-seconds 10]

1. Each function of ``implementations.py`` scores ``--n`` grasps of D(2); ``audit`` referees the
   claims twice, without a stated discretisation (only impossible claims are sought) and with the
   paper's 8 edges stated (also inconsistent ones); each audit report goes to
   ``DIR/<function>/`` (HTML, Markdown, JSON, a plot and one certificate per impossible claim).
2. ``audit_callable`` drives each function with the adversarial strategies and the invariances,
   ``--examples`` examples per property, and prints every violation shrunk to a minimal example
   (at most ``--shrink-seconds`` of shrinking per property).

The flawed functions are caught, the clean one passes.  Run from anywhere; about two minutes.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from graspq_verify import sample_grasps
from graspq_verify.audit import audit, audit_callable, write_report

sys.path.insert(0, str(Path(__file__).resolve().parent))
from implementations import CLEAN, FLAWED  # noqa: E402  (beside this script)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=600, help="grasps of D(2) (default 600)")
    parser.add_argument("--examples", type=int, default=25, help="examples per property")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="audit-examples", help="report directory")
    parser.add_argument(
        "--shrink-seconds", type=float, default=10.0, help="shrinking per property (default 10)"
    )
    args = parser.parse_args()
    batch = sample_grasps(args.n, m=3, r=2.0, mu=1.0, seed=args.seed)
    functions = {**FLAWED, **CLEAN}
    print(f"1. claims on {args.n} grasps of D(2)")
    print(f"{'function':<18} {'edges':>5}  {'impossible':>10} {'inconsistent':>12}  seconds")
    for name, fn in functions.items():
        claims = np.array([fn(g.contacts, g.normals, float(g.mu), g.center_of_mass) for g in batch])
        for edges in (None, 8):
            result = audit(batch, claims, edges=edges)
            assert all(f.check() for f in result.findings)  # every finding re-checks
            c = result.counts
            print(
                f"{name:<18} {edges or '-':>5}  {c['impossible']:>10} {c['inconsistent']:>12}"
                f"  {result.timings['total']:7.2f}"
            )
        write_report(result, Path(args.out) / name, source=f"{name} on D(2)")
    print(f"   reports in {args.out}/<function>/index.html")
    print(f"\n2. audit_callable, {args.examples} examples per property, seed {args.seed}")
    for name, fn in functions.items():
        start = time.perf_counter()
        report = audit_callable(
            fn, n=args.examples, seed=args.seed, edges=8, shrink_seconds=args.shrink_seconds
        )
        verdict = "passed" if report.passed else f"{len(report.violations)} violation(s)"
        print(f"{name}: {verdict} ({time.perf_counter() - start:.0f} s)")
        for v in report.violations:
            truth = ", ".join(f"{c.verdict} Q <= {c.Q_upper:.3g}" for c in v.certificates)
            print(f"  [{v.property}] {v.kind}: {v.message[:150]} ({truth})")


if __name__ == "__main__":
    main()
