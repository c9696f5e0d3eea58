"""``python -m halfcar``: the same as the ``halfcar`` command."""

import sys

from halfcar.cli import main

sys.exit(main())
