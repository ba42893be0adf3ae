"""``python -m dynrough`` runs the command line (see :mod:`dynrough.cli`)."""
import sys

from .cli import main

sys.exit(main())
