"""Shared test fixtures."""

import numpy as np
import pytest

from model.cli.main import main
from model.flight.params import Params


@pytest.fixture(scope="session")
def seed_params() -> Params:
    return Params()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20181)


@pytest.fixture
def cli(capsys):
    """Run ``robird ARGV...`` in-process: returns (exit code, stdout, stderr)."""

    def run(*argv):
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse usage errors
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err

    return run


@pytest.fixture(scope="session")
def limited_robird():
    """``robird`` cases in a worker with memory and CPU limits (see ``limited_run.py``)."""
    from limited_run import LimitedRobird

    runner = LimitedRobird()
    yield runner
    runner.close()
