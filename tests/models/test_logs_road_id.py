"""Road identification and model validation on logs synthesised from the model.

Each log is the quarter-car simulation (the vehicle's own nonlinear dual-rate dampers,
left/right tracks, rear delayed) over a road synthesised by the roads package with a
known Gd(n0) and w, sampled like a logger (200-500 Hz) with 0.05 mm RMS sensor noise
and 0.02 mm quantisation (a 12-bit converter on a 75 mm potentiometer). Tolerances
from the issue: Gd(n0) within +-20 %, w within +-0.2 (each case is deterministic: fixed
road and noise seeds; the spread over seeds is in docs/logged-data.md).
"""

from pathlib import Path

import numpy as np
import scipy.signal as scipy_signal
import pytest

from damperopt.models.logs.log import from_arrays, load_log
from damperopt.models.logs.road_id import identify_road
from damperopt.models.logs.synthetic import synthesise_log, write_motec_csv
from damperopt.models.logs.validation import compare_with_model
from damperopt.models.vehicle import load_vehicle

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
NOISE, QUANTUM = 5e-5, 2e-5


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle(EXAMPLES / "ure05e_vehicle.yaml")


def _road(gd, w, seed, length=2500.0):
    return {"kind": "iso8608", "gd_n0": gd, "waviness": w, "length": length, "seed": seed}


TRUTHS = [  # gd_n0 [m^3], w, speed [m/s], logger rate [Hz], road seed
    (256e-6, 2.0, 15.0, 500.0, 3),   # ISO class C mean, the ISO waviness
    (64e-6, 2.5, 12.0, 200.0, 4),    # class B, steeper
    (256e-6, 3.0, 10.0, 250.0, 5),   # class C, steep
    (128e-6, 1.7, 18.0, 300.0, 6),   # between B and C, flatter (more short waves)
]


@pytest.mark.parametrize("gd,w,speed,rate,seed", TRUTHS)
def test_identified_road_within_tolerance(vehicle, gd, w, speed, rate, seed):
    t, ch = synthesise_log(vehicle, _road(gd, w, seed), speed, 90.0, rate=rate, noise=NOISE, quantum=QUANTUM,
                           seed=seed)
    est = identify_road(from_arrays(t, ch), vehicle)
    assert est.gd_n0 == pytest.approx(gd, rel=0.20)
    assert est.waviness == pytest.approx(w, abs=0.2)
    # the interval brackets the estimate with a plausible width (its coverage of the truth,
    # 45/48 for Gd(n0) and 44/48 for w over 12 roads per case, is in docs/logged-data.md)
    g0, g1 = est.gd_n0_interval
    assert g0 < est.gd_n0 < g1 and 0.02 < (g1 - g0) / (2 * est.gd_n0) < 0.25
    w0, w1 = est.waviness_interval
    assert w0 < est.waviness < w1 and 0.005 < (w1 - w0) / 2 < 0.15
    assert est.details["warnings"] == []
    spec = est.road_spec()
    assert spec["kind"] == "iso8608" and spec["gd_n0"] == pytest.approx(est.gd_n0, rel=1e-3)


def test_two_speeds_with_a_gap_through_a_motec_file(vehicle, tmp_path):
    """Windows at 12 and 20 m/s land on one spatial-frequency axis; the file path, the
    MoTeC reader, a 1 s drop-out and timing jitter are on the way."""
    gd, w = 128e-6, 2.2
    t1, c1 = synthesise_log(vehicle, _road(gd, w, 7), 12.0, 50.0, rate=400.0, noise=NOISE, quantum=QUANTUM, seed=1)
    t2, c2 = synthesise_log(vehicle, _road(gd, w, 8), 20.0, 50.0, rate=400.0, noise=NOISE, quantum=QUANTUM, seed=2)
    t = np.r_[t1, t2 + t1[-1] + 1.0]
    t = t + np.random.default_rng(0).uniform(-0.1, 0.1, t.size) / 400.0
    ch = {k: np.r_[c1[k], c2[k]] for k in c1}
    path = tmp_path / "two_speeds.csv"
    write_motec_csv(path, t, ch)
    log = load_log(path)
    assert log.rate == 400.0
    assert len(log.report["channels"]["damper_FL"]["gaps"]) == 1
    est = identify_road(log, vehicle)
    assert est.details["speed_m_s"][0] == pytest.approx(12.0, rel=1e-3)
    assert est.details["speed_m_s"][2] == pytest.approx(20.0, rel=1e-3)
    assert est.gd_n0 == pytest.approx(gd, rel=0.20)
    assert est.waviness == pytest.approx(w, abs=0.2)


def test_lift_off_is_flagged(vehicle):
    """A class D road with w = 1.6 at 20 m/s: the tyre is off the ground 35 % of the time;
    the linear inversion is biased and says so."""
    gd, w = 1024e-6, 1.6
    t, ch = synthesise_log(vehicle, _road(gd, w, 5), 20.0, 60.0, rate=300.0, noise=NOISE, quantum=QUANTUM)
    est = identify_road(from_arrays(t, ch), vehicle)
    assert est.details["warnings"] and "predicted dynamic load coefficient" in est.details["warnings"][0]
    assert max(d["predicted_dlc"] for d in est.details["corners"].values()) > 0.5


def test_validation_separates_the_true_road_from_a_rougher_one(vehicle):
    road = _road(256e-6, 2.0, 3)
    t, ch = synthesise_log(vehicle, road, 15.0, 60.0, rate=500.0, noise=NOISE, quantum=QUANTUM, seed=1)
    log = from_arrays(t, ch)
    same = compare_with_model(log, vehicle, _road(256e-6, 2.0, 11))  # same statistics, other phases
    rough = compare_with_model(log, vehicle, _road(512e-6, 2.0, 11))
    for c in ("FL", "RR"):
        s, r = same["corners"][c], rough["corners"][c]
        assert s["ks_statistic"] < 0.03 and s["l1_bin_error"] < 0.1
        assert r["ks_statistic"] > 2 * s["ks_statistic"] and r["l1_bin_error"] > 0.2
        for k in ("low_speed_bump", "high_speed_bump", "low_speed_rebound", "high_speed_rebound"):
            assert s["log"]["shares"][k] == pytest.approx(s["model"]["shares"][k], abs=0.02)
        # the rougher road moves samples from low to high speed
        assert r["model"]["shares"]["high_speed_bump"] > r["log"]["shares"]["high_speed_bump"] + 0.02
        assert s["knee_m_s"] == [0.05, 0.05]


def test_validation_runs_the_model_at_the_logged_speeds(vehicle):
    """Half the log at 10 m/s, half at 22 m/s: the model pooled over the two speed classes
    matches the logged histogram better than one run at the mean speed (16 m/s)."""
    road = lambda s: _road(256e-6, 2.0, s)  # noqa: E731
    t1, c1 = synthesise_log(vehicle, road(7), 10.0, 40.0, rate=400.0, noise=NOISE, quantum=QUANTUM, seed=1)
    t2, c2 = synthesise_log(vehicle, road(8), 22.0, 40.0, rate=400.0, noise=NOISE, quantum=QUANTUM, seed=2)
    log = from_arrays(np.r_[t1, t2 + t1[-1] + 1.0], {k: np.r_[c1[k], c2[k]] for k in c1})
    pooled = compare_with_model(log, vehicle, road(11))
    single = compare_with_model(log, vehicle, road(11), speed_bin=None)
    assert [round(c["speed_m_s"]) for c in pooled["speed_classes"]] == [10, 22]
    assert [c["share"] for c in pooled["speed_classes"]] == pytest.approx([0.5, 0.5], abs=0.01)
    for c in ("FL", "FR", "RL", "RR"):
        p, s = pooled["corners"][c], single["corners"][c]
        assert p["ks_statistic"] < 0.015 and p["ks_statistic"] < 0.75 * s["ks_statistic"]
        assert p["l1_bin_error"] < 0.75 * s["l1_bin_error"]


def test_leakage_factor_matches_the_mean_hann_periodogram(vehicle):
    """kappa(f) against a Monte-Carlo reference: the mean Hann periodogram of 2000 windows of
    a Gaussian signal whose PSD has the model's shape, over that PSD, on the band's lowest
    lines (tolerance: 3 standard errors of a mean of 2000 periodogram values, 3/sqrt(2000)
    = 6.7 %; the scale is set at 10-20 Hz, where kappa is 1 to 1e-3)."""
    from damperopt.models.logs.channels import savgol_gain
    from damperopt.models.logs.road_id import damper_velocity_response, leakage_factor

    rate, window_s, w, c = 200.0, 4.0, 2.0, 2000.0
    nper = int(rate * window_s)
    f_lines = np.fft.rfftfreq(nper, 1 / rate)[4:12]  # 1.0 .. 2.75 Hz, below the body mode
    kappa = leakage_factor(f_lines, rate / nper, vehicle, "front", c, w, rate, 20.0, 3)
    # the signal: white noise shaped in the frequency domain on a long record
    n_total = nper * 2000
    f = np.fft.rfftfreq(n_total, 1 / rate)
    shape = np.zeros_like(f)
    shape[1:] = (damper_velocity_response(vehicle, "front", c, f[1:]) * savgol_gain(f[1:], rate) ** 2
                 * f[1:] ** (2.0 - w))
    rng = np.random.default_rng(0)
    x = np.fft.irfft(np.sqrt(shape) * (rng.normal(size=f.size) + 1j * rng.normal(size=f.size)), n=n_total)
    _, P = scipy_signal.welch(x, rate, window="hann", nperseg=nper, noverlap=0, detrend=False)
    S_lines = np.interp(f_lines, f, shape)
    ratio = P[4:12] / S_lines
    ratio = ratio / np.mean(P[40:80] / np.interp(np.fft.rfftfreq(nper, 1 / rate)[40:80], f, shape))  # scale
    assert kappa[0] > 1.15 and abs(ratio[0] - 1) > 0.15  # the effect is there, and is measured
    assert ratio == pytest.approx(kappa, rel=0.067)
