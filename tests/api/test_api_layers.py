"""api/ is three programs: the web app never imports the CLI, the service imports neither;
no module strings find the job runner; the CLI starts without the physics."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

API = Path(__file__).resolve().parents[2] / "api"


def _imports(path: Path) -> set[str]:
    """Every module a file imports (absolute names; relative imports resolved against damperopt.api)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    pkg = "damperopt." + ".".join(path.relative_to(API.parent).with_suffix("").parts[:-1])
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([base] if base else []))
            out.add(base)
            out |= {f"{base}.{a.name}" for a in node.names}
    return out


@pytest.mark.parametrize("program, forbidden", [
    ("web", ("damperopt.api.cli",)),
    ("service", ("damperopt.api.cli", "damperopt.api.web")),
])
def test_programs_import_only_downward(program, forbidden):
    files = sorted((API / program).rglob("*.py"))
    assert files
    bad = {f"{f.relative_to(API)}: {m}" for f in files for m in _imports(f) if m.startswith(forbidden)}
    assert not bad, f"api/{program} imports {sorted(bad)}"


def test_the_job_runner_is_resolved_in_one_place():
    # no module strings: importlib and getattr lookups of the runner live in service/runner.py only
    offenders = [str(f.relative_to(API)) for f in API.rglob("*.py")
                 if f.name != "runner.py" and ("import_module" in f.read_text() or "__import__" in f.read_text())]
    assert offenders == []
    for f in API.rglob("*.py"):
        text = f.read_text()
        assert "JOB_MODULE" not in text and "optimizer.jobs\"" not in text, f


def _modules_after(code: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", code + "\nimport sys; print('\\n'.join(sys.modules))"],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return set(out.stdout.split())


@pytest.mark.slow
def test_web_app_loaded_without_the_cli(tmp_path):
    mods = _modules_after(
        "from damperopt.api.service.settings import Settings\n"
        "from damperopt.api.web.app import create_app\n"
        f"app = create_app(Settings(results_dir={str(tmp_path)!r}))\n"
        "app.openapi()")
    assert "damperopt.api.web.app" in mods
    assert not any(m.startswith("damperopt.api.cli") for m in mods)


@pytest.mark.parametrize("flag", ["--help", "--version"])
def test_cli_help_and_version_import_no_physics(flag):
    mods = _modules_after(
        "from damperopt.api.cli import main\n"
        f"try:\n    main([{flag!r}])\nexcept SystemExit as e:\n    assert e.code == 0\n")
    heavy = sorted(m for m in mods if m.split(".")[0] in ("numpy", "scipy", "pandas", "matplotlib", "numba",
                                                          "sqlalchemy", "fastapi", "pydantic", "tqdm")
                   or m.startswith(("damperopt.models", "damperopt.optimizer", "damperopt.roads",
                                    "damperopt.api.service", "damperopt.api.web")))
    assert heavy == []


def test_cli_version_prints_the_package_version():
    from importlib.metadata import version

    out = subprocess.run([sys.executable, "-m", "damperopt.api.cli", "--version"], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == f"damperopt {version('damperopt')}"
