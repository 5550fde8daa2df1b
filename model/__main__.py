"""``python -m model``: the ``robird`` command."""

import sys

from model.cli.main import main

sys.exit(main())
