"""Run `python -m btuf_cli`."""

import sys

from .main import main

sys.exit(main())
