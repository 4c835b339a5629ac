"""``python -m damperopt.api.cli``: the ``damperopt`` command line."""

import sys

from damperopt.api.cli import main

sys.exit(main())
