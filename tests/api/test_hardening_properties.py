"""Property tests (Hypothesis) of the job and vehicle validators: any document either
validates or raises InputError naming a field (a 4xx), never anything else (a 5xx).

Documents are the small example job with values replaced, keys added or removed at
random paths, by JSON values of every kind: huge and tiny numbers, booleans, quoted
numbers, unit strings, nested lists and mappings, nulls.
"""

from __future__ import annotations

import copy
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from damperopt.errors import InputError
from damperopt.models.vehicle import parse_vehicle
from damperopt.optimizer.jobs import JobLimits, check_cost, parse_job

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("_api_conftest", Path(__file__).with_name("conftest.py"))
_conftest = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_conftest)
BASE_JOB = _conftest.small_job()
BASE_VEHICLE = BASE_JOB["vehicle"]

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10 ** 30, 10 ** 30),
    st.floats(allow_nan=False, allow_infinity=False), st.sampled_from([1e308, -1e308, 5e-324, 0.0, -0.0, 1e-300]),
    st.sampled_from(["Infinity", "NaN", "1e309", "278.2", "61 N/mm", "3 kg", "true", "", "csv", "scipy", "x" * 300]),
    st.text(max_size=12),
)
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=3),
                                                       st.dictionaries(st.text(max_size=8), inner, max_size=3)),
                      max_leaves=8)


def _paths(doc, prefix=()):
    out = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, prefix + (i,))
    return out


@st.composite
def mutated(draw, base):
    doc = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        path = draw(st.sampled_from(paths))
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        action = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
        if action == "delete" and isinstance(parent, dict):
            parent.pop(path[-1], None)
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(values)
        else:
            parent[path[-1]] = draw(values)
    return doc


FIELD = re.compile(r"^[\w.\-]+|[A-Za-z_]\w*(\.\w+)+")


def _names_a_field(exc: InputError) -> bool:
    return bool(exc.field) or bool(FIELD.search(str(exc)))


@settings(max_examples=150, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(mutated(BASE_JOB))
def test_any_job_validates_or_names_a_field(doc):
    try:
        job = parse_job(doc)
        check_cost(job, JobLimits())
    except InputError as exc:
        assert _names_a_field(exc), str(exc)
        assert len(str(exc)) < 20_000


@settings(max_examples=150, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
@given(mutated(BASE_VEHICLE))
def test_any_vehicle_validates_or_names_a_field(doc):
    from damperopt.optimizer.jobs import check_document, refuse_coercions

    try:
        check_document(doc, "vehicle")
        v = parse_vehicle(doc, "vehicle")
        refuse_coercions(doc, v.model_dump(mode="python", by_alias=True), "vehicle", units=True)
    except InputError as exc:
        assert _names_a_field(exc), str(exc)


@pytest.mark.parametrize("doc", [None, [], "job", 3, {"name": True}])
def test_not_a_mapping_is_an_input_error(doc):
    with pytest.raises(InputError):
        parse_job(doc)
