"""The batch-evaluation benchmark suite (the paper's Figs. 8-10, 5-6, and growth with size).

    python benchmarks/pipeline.py [--quick] [--seed S]

The same tables as ``graspq-verify bench``: (a) pipeline vs naive ``Q_l^-`` for l = 3..20 at
mu = 1 and mu = 0.2 on the same grasps (same thread pool), (b) mean and worst errors of
``Q_l^-`` and ``Q^+`` against the certified ``Q``, (c) time and peak memory against the batch
size and the number of contacts.  Every ratio is measured in the same run.
"""

import sys

from graspq_verify.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
