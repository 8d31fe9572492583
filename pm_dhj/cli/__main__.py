"""``python -m pm_dhj.cli``: the same as the ``pm-dhj`` console script."""

import sys

from pm_dhj.cli import main

sys.exit(main())
