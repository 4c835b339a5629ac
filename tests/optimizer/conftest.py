"""Shared job documents for the optimiser tests (the URE05e corners of van Rijk 2010, table 3.1)."""

import copy

import pytest

URE05E = {
    "name": "URE05e",
    "front": {"corner_sprung_mass": 69.95, "unsprung_mass": 8.5, "spring_rate": 61000, "motion_ratio": 2.0,
              "damper_stroke": 0.05, "track": 1.2,
              "tyre": {"radius": 0.23, "vertical_rate": 124496},
              "damper": {"model": "dual_rate", "c": 3000, "e_d": 0.3, "knee": 0.05, "c_high": 1500}},
    "rear": {"corner_sprung_mass": 69.15, "unsprung_mass": 8.75, "spring_rate": 61000, "motion_ratio": 2.0,
             "damper_stroke": 0.05, "track": 1.2,
             "tyre": {"radius": 0.23, "vertical_rate": 124496},
             "damper": {"model": "dual_rate", "c": 3000, "e_d": 0.2, "knee": 0.05, "c_high": 1500}},
}

STRAIGHT = {"name": "straight", "kind": "straight_line", "speed": 20.0, "settle": 1.0, "step": 0.002,
            "duration": 60.0, "road": {"kind": "psd", "c": 2e-6, "w": 2, "length": 1215, "dx": 0.05, "seed": 1,
                                       "tracks": "identical"}}


def make_job(**overrides):
    job = {
        "name": "qc-test",
        "vehicle": copy.deepcopy(URE05E),
        "model": "quarter",
        "scenarios": [copy.deepcopy(STRAIGHT)],
        "search": {"axles": ["front"], "damper_model": "linear", "parameters": {"c": [1000, 8000]},
                   "method": "grid", "grid": {"c": 71}},
        "window": {"tolerance": 0.02, "points": 5},
    }
    for k, v in overrides.items():
        if isinstance(v, dict) and isinstance(job.get(k), dict):
            job[k] = {**job[k], **v}
        else:
            job[k] = v
    return job


@pytest.fixture
def job_doc():
    return make_job
