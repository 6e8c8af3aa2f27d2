"""``python -m graspq_verify``: the command-line interface (``graspq_verify.cli``)."""

import sys

from .cli import main

sys.exit(main())
