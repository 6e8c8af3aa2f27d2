"""Do brackets close?  Issue 29's goal 4 measured: ``exact_bracket`` at 1e-6 on ``n`` grasps of D(2)
per model, under the round rules before and now.

    python benchmarks/stalls.py [--n 100] [--seed 0]

Models as in ``models.py`` (m = 3, mu = 1): hard and soft (torsion 0.3) contacts under L1 and
Linf.  For each rule set: how many brackets closed, the mean time per grasp (measured in this
run, the same grasps), the widest bracket left and why the others stopped.  The rules:

* before: ``max_rounds = 60`` and the stall rule from round 20 for every model
  (``bracket.STALL_WIDE_FACES = True``: stop when the gap's rate over the last 10 rounds cannot
  close it in the rounds left);
* now: today's defaults (``bracket.MAX_ROUNDS``; the stall rule for hard contacts under L1 only).
"""

from __future__ import annotations

import argparse
import time
from collections import Counter

from graspq_verify import GraspBatch, bracket, exact_bracket, sample_grasps

MODELS = (
    ("hard L1", "L1", 0.0),
    ("soft L1", "L1", 0.3),
    ("hard Linf", "Linf", 0.0),
    ("soft Linf", "Linf", 0.3),
)
BEFORE = {"max_rounds": 60, "every_model": True}


def _rules(max_rounds: int, every_model: bool) -> dict[str, int]:
    bracket.STALL_WIDE_FACES = every_model
    return {"max_rounds": max_rounds}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--models", nargs="*", default=[m[0] for m in MODELS])
    args = parser.parse_args()
    now = {"max_rounds": bracket.MAX_ROUNDS, "every_model": bracket.STALL_WIDE_FACES}
    print(f"exact_bracket at 1e-6 on {args.n} grasps of D(2) per model (seed {args.seed})")
    print(f"rules (the stall rule on every model?): before {BEFORE}; now {now}")
    print(f"{'model':>10} {'rules':>7} {'closed':>9} {'ms/grasp':>9} {'max rounds':>10} "
          f"{'widest':>9}  why the others stopped")  # fmt: skip
    for name, metric, torsion in (m for m in MODELS if m[0] in args.models):
        b = sample_grasps(args.n, 3, 2.0, 1.0, seed=args.seed)
        batch = GraspBatch(b.contacts, b.normals, b.mu, b.center_of_mass, torsion)
        for label, rules in (("before", BEFORE), ("now", now)):
            kwargs = _rules(**rules)
            start = time.perf_counter()
            out = [exact_bracket(batch[k], metric=metric, **kwargs) for k in range(args.n)]
            ms = 1e3 * (time.perf_counter() - start) / args.n
            left = [r for r in out if not r.converged]
            why = Counter(r.reason.split(":")[0].split(" of ")[0][:40] for r in left)
            print(
                f"{name:>10} {label:>7} {args.n - len(left):>5}/{args.n:<3} {ms:>9.1f} "
                f"{max(r.rounds for r in out):>10} {max(r.width for r in out):>9.2e}  "
                f"{dict(why) if why else ''}"
            )
    _rules(**now)


if __name__ == "__main__":
    main()
