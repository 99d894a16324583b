import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cellctl_bin() -> str:
    """The cellctl binary: $CELLCTL_BIN (set by scripts/test-all), else a debug build."""
    env = os.environ.get("CELLCTL_BIN")
    if env:
        return env
    exe = ROOT / "target" / "debug" / "cellctl"
    if not exe.exists():
        subprocess.run(["cargo", "build", "--bin", "cellctl"], cwd=ROOT, check=True)
    return str(exe)


@pytest.fixture()
def workdir(tmp_path):
    yield tmp_path
    shutil.rmtree(tmp_path, ignore_errors=True)
