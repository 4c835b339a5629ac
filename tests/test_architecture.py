"""The architecture, checked: imports point only down, one installed package, no dead links.

Layers, lowest first (docs/architecture.md)::

    damperopt core (errors, spec, jsonio, units)  <  damperopt.roads  <  damperopt.models
    <  damperopt.optimizer  <  damperopt.api.service  <  damperopt.api.web  <  damperopt.api.cli

A module may import its own layer and the layers below it, never one above. The
source folders are read from ``pyproject.toml``'s ``package-dir`` mapping, so a folder
added there is checked too (and must be given a layer here).
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

#: Layer rank of each package prefix (the longest matching prefix decides).
LAYERS: dict[str, int] = {
    "damperopt": 0,
    "damperopt.roads": 1,
    "damperopt.models": 2,
    "damperopt.optimizer": 3,
    "damperopt.api": 4,
    "damperopt.api.service": 4,
    "damperopt.api.web": 5,
    "damperopt.api.cli": 6,
}

#: The source folders' old top-level names: nothing may import them any more.
OLD_TOP_LEVEL = {"models", "roads", "optimizer", "api"}


def _setuptools() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def source_modules() -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is_package) for every module the wheel installs."""
    cfg = _setuptools()
    package_dir: dict[str, str] = cfg["package-dir"]
    out: dict[str, tuple[Path, bool]] = {}
    for pkg in cfg["packages"]:
        # the folder of a package: its own mapping, or its nearest mapped parent's
        parent = max((p for p in package_dir if pkg == p or pkg.startswith(p + ".")), key=len)
        folder = ROOT / package_dir[parent]
        for part in pkg[len(parent):].split(".")[1:]:
            folder = folder / part
        for f in sorted(folder.glob("*.py")):
            name = pkg if f.stem == "__init__" else f"{pkg}.{f.stem}"
            out[name] = (f, f.stem == "__init__")
    return out


def layer_of(module: str) -> int | None:
    """The rank of a ``damperopt`` module (None for third-party and standard modules)."""
    best = max((p for p in LAYERS if module == p or module.startswith(p + ".")), key=len, default=None)
    return None if best is None else LAYERS[best]


def imported_modules(tree: ast.AST, module: str, is_package: bool, known: set[str]) -> list[tuple[int, str]]:
    """(line, absolute module name) of every import in a module, relative ones resolved.

    ``from X import a`` counts as an import of ``X.a`` when that is a module, otherwise of
    ``X``. Imports inside functions count too (a lazy import is still a dependency).
    """
    package = module if is_package else module.rpartition(".")[0]
    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base_parts = parts[: len(parts) - (node.level - 1)] if node.level > 1 else parts
                base = ".".join(base_parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.append((node.lineno, sub if sub in known else base))
    return found


def upward_imports(source: str, module: str, is_package: bool, known: set[str]) -> list[str]:
    """Every import in ``source`` that points to a higher layer, or to an old top-level name."""
    rank = layer_of(module)
    assert rank is not None, f"{module}: no layer assigned in LAYERS"
    bad = []
    for line, target in imported_modules(ast.parse(source), module, is_package, known):
        if target.split(".")[0] in OLD_TOP_LEVEL:
            bad.append(f"{module}:{line} imports {target} (an old top-level name; use damperopt.{target})")
            continue
        r = layer_of(target)
        if r is not None and r > rank:
            bad.append(f"{module}:{line} imports {target} (layer {r} above its own layer {rank})")
    return bad


# -- (a) imports point only down ------------------------------------------------------


def test_every_installed_package_has_a_layer():
    cfg = _setuptools()
    missing = [p for p in cfg["packages"] if layer_of(p) is None]
    assert not missing, f"packages without a layer in tests/test_architecture.py LAYERS: {missing}"
    assert len(source_modules()) > 60  # the scan sees the whole tree, not an empty folder


def test_imports_point_only_down():
    modules = source_modules()
    known = set(modules)
    bad = []
    for name, (path, is_pkg) in modules.items():
        bad += upward_imports(path.read_text(encoding="utf-8"), name, is_pkg, known)
    assert not bad, "upward imports:\n" + "\n".join(bad)


def test_the_checker_catches_upward_and_relative_imports():
    known = {"damperopt.models", "damperopt.models.vehicle", "damperopt.api", "damperopt.api.cli",
             "damperopt.api.web", "damperopt.api.web.app", "damperopt.roads", "damperopt.roads.profile"}
    src = ("from damperopt.roads.profile import generate\n"   # down: fine
           "import numpy as np\n"                              # third party: fine
           "def f():\n    from damperopt.models.vehicle import Vehicle\n"  # lazy, upward
           "from .. import models\n"                          # relative, upward
           "from ..models.vehicle import X\n"                 # relative, upward
           "from . import profile\n")                         # relative, same layer
    bad = upward_imports(src, "damperopt.roads.synthesis", False, known)
    assert len(bad) == 3, bad
    assert all("damperopt.models" in b for b in bad)
    web = upward_imports("from ..cli import main\n", "damperopt.api.web.app", False, known)
    assert len(web) == 1 and "damperopt.api.cli" in web[0]
    assert upward_imports("from models.vehicle import Vehicle\n", "damperopt.optimizer.run", False, known)
    assert not upward_imports("from damperopt.api.web.app import create_app\n",
                              "damperopt.api.cli.commands.serve", False, known)


def test_web_app_never_imports_the_cli():
    """Loaded for real: importing the web app (and building it) pulls in no CLI module."""
    code = (
        "import sys\n"
        "import damperopt.api.web.app as app\n"
        "import pkgutil, importlib\n"
        "import damperopt.api.web as web\n"
        "for m in pkgutil.walk_packages(web.__path__, 'damperopt.api.web.'):\n"
        "    importlib.import_module(m.name)\n"
        "print('\\n'.join(sorted(m for m in sys.modules if m.startswith('damperopt.api.cli'))))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd="/")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "", f"the web app imported CLI modules:\n{proc.stdout}"


# -- (b) one installed top-level name -------------------------------------------------


@pytest.mark.slow
def test_wheel_installs_only_damperopt(tmp_path):
    """Build the wheel from a copy of the source tree; its top level is damperopt only."""
    import shutil

    cfg = _setuptools()
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    for folder in sorted(set(cfg["package-dir"].values())):
        shutil.copytree(ROOT / folder, src / folder, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q", "-w", str(tmp_path / "dist")],
        capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (wheel,) = (tmp_path / "dist").glob("damperopt-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/")[0] for n in names}
    dist_info = {t for t in top if t.endswith(".dist-info")}
    assert top - dist_info == {"damperopt"}, sorted(top)
    assert len(dist_info) == 1 and dist_info.pop().startswith("damperopt-")
    # every source module is in the wheel under its damperopt name
    expected = {"/".join(m.split(".")) + ("/__init__.py" if pkg else ".py")
                for m, (_, pkg) in source_modules().items()}
    assert expected <= set(names), sorted(expected - set(names))


def test_every_source_file_is_in_an_installed_package():
    """A sub-folder missing from ``packages`` in pyproject.toml would silently not be installed."""
    cfg = _setuptools()
    on_disk = {p.relative_to(ROOT).as_posix() for f in set(cfg["package-dir"].values())
               for p in (ROOT / f).rglob("*.py") if "__pycache__" not in p.parts}
    listed = {f.relative_to(ROOT).as_posix() for f, _ in source_modules().values()}
    assert on_disk <= listed, f"add their packages to pyproject.toml packages: {sorted(on_disk - listed)}"


# -- (c) no dead links in the documents -----------------------------------------------

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
CODE = re.compile(r"```.*?```|`[^`\n]+`", re.S)
REPO_PATH = re.compile(r"(?<![\w./-])((?:docs|examples)/[\w.\-/]*[\w])")


def doc_links(text: str) -> list[str]:
    """Relative link targets of Markdown links, and ``docs/...``/``examples/...`` paths in code."""
    targets = [m.group(1) for m in LINK.finditer(CODE.sub("", text))]
    targets = [t for t in targets if not re.match(r"^[a-z][a-z0-9+.-]*:|^#", t)]
    for code in CODE.finditer(text):
        for m in REPO_PATH.finditer(code.group(0)):
            if not any(c in m.group(1) for c in "*{<"):
                targets.append("/" + m.group(1))  # repository-root relative
    return targets


def test_doc_link_parser():
    text = ("See [roads](roads.md#synthesis), [web](https://example.org/x), [top](#top), "
            "`examples/ure05e.yaml`, `docs/*.md`,\n```bash\ndamperopt optimise examples/job.yaml\n```\n"
            "and ![plot](img/p.png \"title\").")
    assert doc_links(text) == ["roads.md#synthesis", "img/p.png", "/examples/ure05e.yaml", "/examples/job.yaml"]


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_dead_relative_links(doc):
    dead = []
    for target in doc_links(doc.read_text(encoding="utf-8")):
        path = target.split("#")[0]
        if not path:
            continue
        resolved = ROOT / path.lstrip("/") if path.startswith("/") else doc.parent / path
        if not resolved.exists():
            dead.append(target)
    assert not dead, f"{doc.relative_to(ROOT)} points to paths the repository does not contain: {dead}"


#: Files of the material the project was built from, which a clone does not contain: the
#: wave-1 specifications (now docs/), the shared folder, the source documents by their file
#: number (cite them by author and title: docs/references.md) and the reference-data file.
OUTSIDE = re.compile(r"(?<![\w/])spec/(?:vehicle|scenarios|jobs|interfaces)\.md|\.\./shared|shared/(?:spec|seeds|reference)"
                     r"|seeds/\d{3}_|seed-data\.md|DESIGN\.md|\b[Ss]eed 00\d\b")


def test_no_references_to_files_outside_the_repository():
    """The project's documents and code cite only what a clone contains (docs/ for the specs)."""
    files = DOCS + sorted((ROOT / "examples").glob("*.y*ml")) + [
        p for p in ROOT.rglob("*.py") if not {".venv", "results", "build", ".git"} & set(p.relative_to(ROOT).parts)]
    bad = []
    for f in files:
        for i, line in enumerate(f.read_text(encoding="utf-8").splitlines(), 1):
            if OUTSIDE.search(line) and f != Path(__file__):
                bad.append(f"{f.relative_to(ROOT)}:{i}: {line.strip()[:100]}")
    assert not bad, "references to files outside the repository:\n" + "\n".join(bad)


# -- the interface document lists every command, option and route --------------------


def _commands(parser, prefix=""):
    """(command path, its parser) for every sub-command, nested ones included."""
    import argparse

    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                path = f"{prefix} {name}".strip()
                nested = _commands(sub, path)
                out += nested or [(path, sub)]
    return out


def test_interfaces_doc_lists_every_command_and_option():
    from damperopt.api.cli import build_parser

    doc = (ROOT / "docs" / "interfaces.md").read_text(encoding="utf-8")
    rows = [line for line in doc.splitlines() if line.startswith("| `damperopt ")]
    missing = []
    for path, sub in _commands(build_parser()):
        row = next((r for r in rows if r.startswith(f"| `damperopt {path} ") or r.startswith(f"| `damperopt {path}`")),
                   None)
        if row is None:
            missing.append(f"damperopt {path}: no row")
            continue
        for action in sub._actions:
            for opt in action.option_strings:
                if opt.startswith("--") and opt != "--help" and opt not in row:
                    missing.append(f"damperopt {path}: {opt}")
    assert len(rows) >= 10
    assert not missing, "docs/interfaces.md does not describe: " + ", ".join(missing)


def test_interfaces_doc_lists_every_route():
    import importlib
    import pkgutil

    from fastapi.routing import APIRoute

    import damperopt.api.web.routes as routes_pkg

    doc = (ROOT / "docs" / "interfaces.md").read_text(encoding="utf-8")
    norm = lambda p: re.sub(r"\{[^}]*\}", "{}", p.split("?")[0])  # noqa: E731
    documented = {(m, norm(p)) for m, p in re.findall(r"`(GET|POST|PUT|PATCH|DELETE) (/[^`\s]*)`", doc)}
    modules = [importlib.import_module(m.name) for m in pkgutil.iter_modules(routes_pkg.__path__, routes_pkg.__name__ + ".")]
    routes = {(m, norm(r.path)) for mod in modules for r in getattr(mod, "router").routes
              if isinstance(r, APIRoute) for m in r.methods}
    assert len(routes) >= 10
    assert routes <= documented, f"routes missing from docs/interfaces.md: {sorted(routes - documented)}"
