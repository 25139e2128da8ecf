"""Shared fixtures: the `stride` CLI binary the comparison tests call."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs `stride ARGS --json` (target/release/stride, or $STRIDE_BIN) and parses its output."""
    binary = pathlib.Path(os.environ.get("STRIDE_BIN", REPO / "target" / "release" / "stride"))
    if not binary.exists():
        pytest.fail(f"{binary} not found: build it with `cargo build --release -p stride-sim`")

    def call(*args):
        out = subprocess.run(
            [str(binary), *args, "--json"], check=True, capture_output=True, text=True
        )
        return json.loads(out.stdout)

    return call
