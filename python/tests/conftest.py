"""Shared fixtures: the command-line binary the Python results are compared with."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """A function running the `swarmsearch` binary (SWARMSEARCH_BIN, else target/release/)."""
    given = os.environ.get("SWARMSEARCH_BIN")
    path = pathlib.Path(given) if given else REPO / "target" / "release" / "swarmsearch"
    if not path.exists():
        if given:
            pytest.fail(f"SWARMSEARCH_BIN={given} does not exist")
        pytest.skip("no swarmsearch binary: cargo build --release, or set SWARMSEARCH_BIN")

    def run(*args, check=True):
        return subprocess.run(
            [str(path), *map(str, args)], capture_output=True, text=True, check=check
        )

    return run
