"""Shared fixtures: the repository's paths and the `pqcontact` command line the
bindings are compared with."""

import os
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "scenes").glob("*.toml"))


def cli_binary():
    """The `pqcontact` binary: $PQCONTACT_BIN, else target/release, else target/debug
    (CARGO_TARGET_DIR honoured), else one on PATH; None if there is none."""
    if os.environ.get("PQCONTACT_BIN"):
        return Path(os.environ["PQCONTACT_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    for profile in ("release", "debug"):
        exe = target / profile / "pqcontact"
        if exe.is_file():
            return exe
    found = shutil.which("pqcontact")
    return Path(found) if found else None


@pytest.fixture(scope="session")
def cli():
    exe = cli_binary()
    if exe is None:
        pytest.skip(
            "no pqcontact binary (build it with `cargo build`, or set PQCONTACT_BIN): "
            "the comparison with the CLI did not run"
        )
    return exe
