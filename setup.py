"""Build hook: the wheel ships the top-level data folders inside the package, as ``coachbot/_data/``.

``domains/``, ``dialogues/`` and ``transcripts/`` stay at the top of the repository (where the
checkout, the tests and the docs use them); ``build_py`` copies them into the build directory, so
an installed coachbot finds them with ``importlib.resources`` (``coachbot.paths``). An editable
install copies nothing: it reads the checkout's own folders. Everything else is in pyproject.toml.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
DATA_FOLDERS = ("domains", "dialogues", "transcripts")
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", ".*", "*.mcap")


class BuildPyWithData(build_py):
    """``build_py`` that also copies the data folders to ``<build_lib>/coachbot/_data/<folder>``."""

    def run(self) -> None:
        super().run()
        if self.editable_mode:
            return
        for name in DATA_FOLDERS:
            source = HERE / name
            if not source.is_dir():
                raise SystemExit(f"setup.py: {source} is missing; the wheel must ship the {name}/ folder")
            target = Path(self.build_lib) / "coachbot" / "_data" / name
            if target.exists():
                shutil.rmtree(target)
            shutil.copytree(source, target, ignore=IGNORE)

    def get_outputs(self, include_bytecode: bool = True) -> list[str]:
        outputs = super().get_outputs(include_bytecode)
        if self.editable_mode:
            return outputs
        data = Path(self.build_lib) / "coachbot" / "_data"
        return outputs + [str(p) for p in sorted(data.rglob("*")) if p.is_file()]


setup(cmdclass={"build_py": BuildPyWithData})
