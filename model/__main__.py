"""``python -m model``: the ``robird`` command."""

import sys

from model.cli.main import run

sys.exit(run())
