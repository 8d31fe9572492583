"""``python -m pm_dhj.cli``: the same as the ``pm-dhj`` console script."""

import sys

from . import main

sys.exit(main())
