"""Property-based checks of the API against its own OpenAPI document (schemathesis, in-process ASGI).

Every operation is called with generated requests; the checks: no server error, status
codes and content types documented, responses valid against their schemas.
"""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, settings

from schemathesis.specs.openapi.checks import positive_data_acceptance

from damperopt.api.web.app import create_app
from damperopt.api.service.settings import Settings


_TMP = Path(tempfile.mkdtemp(prefix="damperopt-schemathesis-"))
atexit.register(shutil.rmtree, _TMP, True)
schema = schemathesis.openapi.from_asgi(
    "/openapi.json", create_app(Settings(results_dir=_TMP / "results", max_evaluations=1000)))


@pytest.mark.slow
@schema.parametrize()
@settings(max_examples=12, deadline=None, derandomize=True, database=None,
          suppress_health_check=list(HealthCheck))
def test_api_conforms_to_its_openapi(case):
    # A job or vehicle can be valid JSON-schema-wise and still be refused with 422 by the
    # physical checks of the job and vehicle parsers: that check alone is left out.
    case.call_and_validate(excluded_checks=[positive_data_acceptance])
