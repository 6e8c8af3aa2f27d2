"""``python -m graspq_verify.cli``: the same command line as ``graspq-verify``."""

import sys

from . import main

sys.exit(main())
