"""Every search method against the analytic tyre-load optimum of the quarter car.

Reference: the URE05e front corner (van Rijk 2010, table 3.1) with a linear damper on the
study's road S(n) = 2e-6 n^-2 over 0.011-2.83 cycles/m at 20 m/s. The analytic optimum
of fz_rms is found by the frequency-domain integral of the linear model over the same
band (models.linear.spectral_rms): 3476 N s/m. The time-domain objective of one 60 s
road realisation (common to all evaluations) has its own minimum within ~1 % of it
(its flatness: +1.4 % of fz_rms at +-25 % in c, so the realisation shifts the minimum);
every method must land within 2 % of the analytic value (the issue's bound).
"""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from damperopt.models.linear import road_velocity_psd, spectral_rms
from damperopt.models.quarter_car import quarter_car, quarter_car_state_space
from damperopt.optimizer.jobs import parse_job
from damperopt.optimizer.run import run_job

URE = dict(sprung_mass=69.95, unsprung_mass=8.5, spring_rate=61000.0, motion_ratio=2.0, tyre_rate=124496.0)


@pytest.fixture(scope="module")
def analytic_optimum():
    band = (0.011 * 20.0, 2.83 * 20.0)

    def fz(c):
        lin = quarter_car_state_space(quarter_car(**URE, damping=c))
        return spectral_rms(lin, lambda f: road_velocity_psd(f, 20.0, c=2e-6), band)[0][lin.output_index("fz_corner")]

    return minimize_scalar(fz, bounds=(1000, 8000), method="bounded", options={"xatol": 0.5}).x


METHOD_OPTIONS = {
    "grid": {"grid": {"c": 141}},
    "casadi": {},
    "surrogate": {"options": {"rounds": 3}},
    "scipy": {"options": {"popsize": 5, "maxiter": 6, "polish_maxfev": 12}},
}


@pytest.fixture(scope="module")
def results():
    return {}


@pytest.mark.parametrize("method", ["grid", pytest.param("casadi", marks=pytest.mark.slow), "surrogate", "scipy"])
def test_method_finds_the_analytic_optimum(method, analytic_optimum, results, job_doc):
    assert analytic_optimum == pytest.approx(3476, abs=5)
    job = parse_job(job_doc(search={"method": method, **METHOD_OPTIONS[method]}))
    res = run_job(job, None, plots=False)
    c = res["optimum"]["front"]["c"]
    assert c == pytest.approx(analytic_optimum, rel=0.02), (method, c)
    results[method] = res["search"]["front"]["evaluations"]


def test_gradient_and_surrogate_need_far_fewer_evaluations(results):
    """A grid of the same accuracy needs a 50 N s/m step over 1000-8000 (141 points; at 100 N s/m the
    time-domain minimum 3448 rounds to 3400, 2.2 % off): casadi and the surrogate need a fraction."""
    if not {"grid", "casadi", "surrogate"} <= set(results):
        pytest.skip("needs the method runs above")
    assert results["grid"] == 141
    assert results["casadi"] <= 5  # one true check of IPOPT's optimum (+ nothing else)
    assert results["surrogate"] < results["grid"] / 1.4


def test_casadi_rollout_equals_the_simulator(job_doc):
    """For a linear damper the CasADi roll-out is the simulator's exact discretisation:
    the objectives agree to the tabulated damper law's error (< 1e-5 relative)."""
    from damperopt.optimizer.casadi_qc import casadi_solver
    from damperopt.optimizer.evaluate import make_simulate, problems_for

    job = parse_job(job_doc(search={"method": "casadi"}))
    base = job.vehicle_spec()
    pr = problems_for(job)[0]
    solve = casadi_solver(job, base, pr)
    sim = make_simulate(job, base, pr)
    X = np.array([[2000.0], [3500.0], [6000.0]])
    td = sim(X).objectives[:, 0]
    ca_vals = [solve.objective(x) for x in X]
    np.testing.assert_allclose(ca_vals, td, rtol=1e-5)


def test_casadi_smooth_law_equals_the_damper_module():
    import casadi as ca

    from damperopt.models.dampers import DamperBatch, DualRateDamper
    from damperopt.optimizer.casadi_qc import SMOOTH_WIDTH, _four_way_symbols, smooth_force_ca

    spec = DualRateDamper(c=3000, e_d=0.3, knee=0.05, c_high=1500)
    v = np.linspace(-0.3, 0.3, 121)
    ref = DamperBatch.from_specs([spec]).smooth_force(v[None, :], SMOOTH_WIDTH)[0]
    fw = _four_way_symbols("dual_rate", spec.model_dump())
    vs = ca.SX.sym("v")
    f = ca.Function("f", [vs], [smooth_force_ca(vs, fw)])
    got = np.array([float(f(x)) for x in v])
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9)
