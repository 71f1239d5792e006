"""Finds the trinav binary and starts `trinav sitl` for a test (on a free loopback port)."""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def trinav_bin() -> Path:
    if os.environ.get("TRINAV_BIN"):
        return Path(os.environ["TRINAV_BIN"])
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("release", "debug"):
        p = target / profile / "trinav"
        if p.exists():
            return p
    pytest.fail(f"no trinav binary under {target}: run `cargo build --release` or set TRINAV_BIN")


@pytest.fixture
def sitl_uri():
    """`trinav sitl` on lab-empty, port 0 (it prints the address it bound); killed after."""
    proc = subprocess.Popen(
        [str(trinav_bin()), "sitl", "--scenario", str(REPO / "scenarios/lab/empty.toml"),
         "--port", "0", "--duration", "120", "--no-noise"],
        stdout=subprocess.PIPE, text=True,
    )
    try:
        line = proc.stdout.readline()
        uri = line.split()[-1] if line.split() else ""
        assert uri.startswith("udp://127.0.0.1:"), f"sitl printed {line!r}"
        yield uri
    finally:
        proc.kill()
        proc.wait(timeout=10)
