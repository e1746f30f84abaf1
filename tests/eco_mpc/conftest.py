"""Fixtures shared by the bench's tests."""

import pytest


@pytest.fixture
def cli_exit(capsys):
    """Run ``eco-mpc ARGS`` in this process: (exit code, stderr), an argparse usage error included."""
    from eco_mpc.cli import main

    def run(*argv):
        try:
            rc = main(list(argv))
        except SystemExit as exc:
            rc = exc.code
        return rc, capsys.readouterr().err

    return run
