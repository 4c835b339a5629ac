"""``--backend dask`` without dask installed names the extra that provides it (exit 2, no
traceback); pyproject declares that extra."""

import sys
import tomllib
from pathlib import Path

from damperopt.api.cli import main

ROOT = Path(__file__).resolve().parents[2]


def test_missing_dask_names_the_extra(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)   # as on the plain install
    assert main(["optimise", str(ROOT / "examples" / "quarter_car_job.yaml"), "--backend", "dask",
                 "--scheduler", "tcp://127.0.0.1:1", "--quiet", "--no-cache"]) == 2
    err = capsys.readouterr().err
    assert "dask.distributed is not installed" in err and "damperopt[dask]" in err and "Traceback" not in err


def test_pyproject_declares_the_dask_extra():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    assert any(req.startswith("dask[distributed]") for req in extras["dask"])
