"""``python -m oceanboat``: the same as the ``oceanboat`` command."""

import sys

from oceanboat.cli import main

sys.exit(main())
