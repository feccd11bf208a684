"""``python -m ltlplan`` is the ``ltlplan`` command."""
import sys

from .cli import main

sys.exit(main())
