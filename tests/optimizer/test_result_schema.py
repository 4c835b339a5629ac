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


def _short(doc: dict) -> dict:
    """An example job made short, through the same pipeline: a 2-point grid per searched
    parameter, 5-point lines, runs of at most 2 s on at most 200 m of road."""
    doc = json.loads(json.dumps(doc))
    doc["search"]["grid"] = {p: 2 for p in doc["search"]["grid"]}
    doc["window"]["points"] = 5
    for sc in doc["scenarios"]:
        if "duration" in sc:
            sc["duration"] = min(sc["duration"], 2.0)
        if "settle" in sc:
            sc["settle"] = min(sc["settle"], 0.5)
        if isinstance(sc.get("road"), dict) and "length" in sc["road"]:
            sc["road"]["length"] = min(sc["road"]["length"], 200)
    return doc


EXAMPLES = sorted(p for p in (ROOT / "examples").glob("*.yaml") if "scenarios:" in p.read_text())


def test_every_example_job_is_found():
    assert {p.name for p in EXAMPLES} >= {"quarter_car_job.yaml", "ure05e.yaml"}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_result_of_every_example_validates_against_the_published_schema(path, tmp_path):
    from damperopt.optimizer.jobs import load_job, parse_job
    from damperopt.optimizer.run import run_job

    job = load_job(path)
    short = parse_job(_short(job.model_dump(mode="json", exclude_none=True)))
    returned = run_job(short, tmp_path, plots=False)
    written = json.loads((tmp_path / "result.json").read_text())
    assert written == returned
    schema = json.loads(SCHEMA_FILE.read_text())
    jsonschema.Draft202012Validator(schema).validate(written)
    assert JobResult.model_validate_json((tmp_path / "result.json").read_text()).to_document() == written
    assert set(written["windows"]) == set(job.search.axles)


def test_schema_refuses_what_a_result_cannot_hold():
    """The published schema is not vacuous: an unknown window quantity, a range that is not
    [low, high], a null set-point and missing fields are refused."""
    schema = json.loads(SCHEMA_FILE.read_text())
    v = jsonschema.Draft202012Validator(schema)
    window = {"c": [1000.0, 2000.0], "critical_damping": 4131.3, "bound_by": {"c": ["a", "b"]}}
    sub = {"$ref": "#/$defs/AxleWindowResult", "$defs": schema["$defs"]}
    wv = jsonschema.Draft202012Validator(sub)
    assert wv.is_valid(window)
    assert not wv.is_valid({**window, "cc": [1.0, 2.0]})           # unknown quantity
    assert not wv.is_valid({**window, "c": [1.0]})                 # not [low, high]
    assert not wv.is_valid({k: v for k, v in window.items() if k != "critical_damping"})
    assert not wv.is_valid({**window, "critical_damping": None})   # set-points are finite numbers
    assert not v.is_valid({"name": "x"})                           # missing fields
