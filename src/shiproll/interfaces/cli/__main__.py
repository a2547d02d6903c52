"""``python -m shiproll.interfaces.cli``."""

import sys

from shiproll.interfaces.cli import main

sys.exit(main())
