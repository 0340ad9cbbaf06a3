"""``python -m taskrec``: the same as the ``taskrec`` command."""

import sys

from taskrec.apps.cli import main

sys.exit(main())
