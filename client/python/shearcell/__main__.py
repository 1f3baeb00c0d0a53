"""``python3 -m shearcell``."""

import sys

from .cli import main

sys.exit(main())
