"""``python -m mpadrc`` runs the command line."""

import sys

from mpadrc.cli import main

sys.exit(main())
