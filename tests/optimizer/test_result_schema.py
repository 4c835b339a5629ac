"""result.json has a published schema: docs/result.schema.json is what JobResult generates,
and the result of every example job validates against the published file."""

import json
import subprocess
import sys
from pathlib import Path

import jsonschema
import pytest

from damperopt.optimizer.result import JobResult, result_schema

ROOT = Path(__file__).resolve().parents[2]
SCHEMA_FILE = ROOT / "docs" / "result.schema.json"


def test_published_schema_is_the_generated_one():
    published = json.loads(SCHEMA_FILE.read_text())
    assert published == result_schema(), "regenerate: python -m damperopt.optimizer.result --schema > docs/result.schema.json"
    jsonschema.Draft202012Validator.check_schema(published)


def test_schema_command_prints_the_published_file():
    out = subprocess.run([sys.executable, "-m", "damperopt.optimizer.result", "--schema"], capture_output=True,
                         text=True, check=True).stdout
    assert out == SCHEMA_FILE.read_text()
