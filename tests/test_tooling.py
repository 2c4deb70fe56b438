"""CI enforces the linters: ruff over the code and the tests, mypy over the pure layers.

Both are configured in pyproject.toml ([tool.ruff], [tool.mypy]) and installed with the test
extras. docs/style.md says the type hints are checked: this is where.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def _tool(name: str) -> list[str]:
    """Run the tool of this interpreter's environment (the test extras install it), else from PATH."""
    here = Path(sys.executable).parent / name
    if here.exists():
        return [str(here)]
    found = shutil.which(name)
    if found is None:
        pytest.fail(f"{name} is not installed: `pip install -e '.[test]'` installs it")
    return [found]


def test_ruff_passes():
    done = subprocess.run([*_tool("ruff"), "check", "coachbot", "tests"], cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


def test_mypy_passes_on_the_pure_layers():
    done = subprocess.run([*_tool("mypy")], cwd=REPO, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
