"""Shared fixtures of the Python suite: the repository root and the `rrr3` command."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `rrr3` binary: ``$RRR3_CLI`` if set (CI points it at the one `cargo test` built),
    else built here with ``cargo build -p rrr3-cli --bin rrr3``."""
    given = os.environ.get("RRR3_CLI")
    if given:
        path = Path(given)
        if not path.is_absolute():
            path = ROOT / path
        assert path.is_file(), f"RRR3_CLI={given} is not a file"
        return path
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("the CLI comparison needs `cargo` (or RRR3_CLI=path/to/rrr3)")
    out = subprocess.run(
        [cargo, "build", "-p", "rrr3-cli", "--bin", "rrr3", "--message-format=json-render-diagnostics"],
        cwd=ROOT, check=True, stdout=subprocess.PIPE, text=True,
    ).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable"):
            if msg["target"]["name"] == "rrr3":
                return Path(msg["executable"])
    raise AssertionError("cargo built no rrr3 executable")
