"""Type checking: mypy is clean on the core layers (the damperopt core and damperopt.roads).

mypy cannot follow setuptools' editable finder, which maps the source folders under
``damperopt`` (``roads/`` is installed as ``damperopt.roads``). So the test lays the
core out as it is installed, with symbolic links in a temporary folder
(``damperopt/*.py`` and ``damperopt/roads -> roads/``), and runs mypy there with the
repository's ``[tool.mypy]`` settings. Error paths read ``damperopt/roads/x.py`` for
``roads/x.py``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def _installed_layout(tmp: Path) -> Path:
    pkg = tmp / "damperopt"
    pkg.mkdir(parents=True)
    for f in sorted((ROOT / "damperopt").glob("*.py")):
        (pkg / f.name).symlink_to(f)
    (pkg / "roads").symlink_to(ROOT / "roads", target_is_directory=True)
    return tmp


def test_mypy_clean_on_core_layers(tmp_path):
    pytest.importorskip("mypy", reason="mypy is not installed (pip install -e '.[test]')")
    where = _installed_layout(tmp_path / "tree")
    env = {k: v for k, v in os.environ.items() if k not in ("MYPYPATH", "PYTHONPATH")}
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
         "--cache-dir", str(tmp_path / "cache"), "-p", "damperopt"],
        cwd=where, env=env, capture_output=True, text=True, timeout=600,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"mypy found errors on the core layers:\n{out}"
    # the check ran over the core and the roads, not over nothing
    assert "Success: no issues found" in out, out
    checked = int(out.rsplit("in ", 1)[1].split()[0])
    assert checked >= len(list((ROOT / "roads").glob("*.py"))) + 3, out


def test_typecheck_sees_a_type_error(tmp_path):
    """The set-up can fail: a deliberately wrong annotation in a copy of the core is reported."""
    pytest.importorskip("mypy", reason="mypy is not installed (pip install -e '.[test]')")
    where = tmp_path / "tree"
    pkg = where / "damperopt"
    shutil.copytree(ROOT / "damperopt", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    (pkg / "roads").mkdir()
    (pkg / "roads" / "__init__.py").write_text("")
    (pkg / "roads" / "bad.py").write_text("def f(x: int) -> str:\n    return x\n")
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
         "--cache-dir", str(tmp_path / "cache"), "-p", "damperopt.roads"],
        cwd=where, capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "damperopt/roads/bad.py:2: error: Incompatible return value type" in proc.stdout
