"""``python -m pico_bt``: the same as the ``pico-bt`` command."""

import sys

from pico_bt.cli import main

sys.exit(main())
