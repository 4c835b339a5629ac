"""Reading logs: the MoTeC i2 and AiM Race Studio header layouts (hand-written sample
files in tests/data/logs, written after each program's documented export layout), plain
CSV, channel maps, uneven sampling and gaps."""

from pathlib import Path

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.logs.log import from_arrays, load_log
from damperopt.models.logs.readers import read_raw

DATA = Path(__file__).resolve().parents[1] / "data" / "logs"


def test_motec_header_block_names_and_units():
    raw = read_raw(DATA / "motec_i2_export.csv")
    assert raw.format == "motec"
    assert raw.metadata["Venue"] == "Hand-written sample"
    assert raw.metadata["Sample Rate"] == "100" and raw.metadata["Sample Rate Unit"] == "Hz"
    assert raw.metadata["Session"] == "Practice 1"  # second key column (5-6)
    assert raw.metadata["Start Time"] == "120.000"
    assert raw.metadata["Beacon Markers"] == ["120.050"]
    assert raw.names[0] == "Time" and raw.names[6] == "Damper Pos FL" and raw.names[-1] == "Engine RPM"
    assert raw.units[:3] == ("s", "km/h", "G")
    assert raw.data.shape == (12, 11)


def test_motec_channels_in_si():
    log = load_log(DATA / "motec_i2_export.csv")
    assert log.rate == 100.0 and log.time[0] == 0.0 and log.time[-1] == pytest.approx(0.11)
    assert log.report["start_s"] == pytest.approx(120.0)
    ch = log.channels
    assert ch["damper_FL"][:3] == pytest.approx([0.0125, 0.0128, 0.0132])  # mm
    assert ch["speed"][0] == pytest.approx(54.0 / 3.6)  # km/h
    assert ch["ay"][0] == pytest.approx(0.5 * 9.80665)  # G
    assert ch["ax"][0] == pytest.approx(-0.1 * 9.80665)
    assert ch["yaw_rate"][0] == pytest.approx(np.deg2rad(20.0))  # deg/s
    assert ch["steering_wheel_angle"][0] == pytest.approx(np.deg2rad(30.0))  # deg
    assert log.report["channels"]["damper_RR"]["column"] == "Damper Pos RR"
    assert "Engine RPM" not in log.channels  # not a damperopt channel


def test_aim_header_and_slow_channel():
    raw = read_raw(DATA / "aim_racestudio_export.csv")
    assert raw.format == "aim"
    assert raw.metadata["Racer"] == "Test Driver" and raw.metadata["Beacon Markers"] == ["0.050", "0.110"]
    log = load_log(DATA / "aim_racestudio_export.csv")
    assert log.channels["damper_FL"][0] == pytest.approx(0.5 * 0.0254)  # in
    # GPS Speed logged at 20 Hz in a 100 Hz export: empty cells, interpolated between its own samples
    sp = log.channels["speed"]
    assert sp[0] == pytest.approx(30 * 0.44704) and sp[5] == pytest.approx(31 * 0.44704)
    assert sp[2] == pytest.approx((30 + 0.4) * 0.44704)
    assert np.isnan(sp[-1])  # after its last sample: not extrapolated
    assert log.report["channels"]["speed"]["native_rate_hz"] == pytest.approx(20.0)
    assert log.report["channels"]["yaw_rate"]["column"] == "YawRate"


def test_aim_repeated_names_and_channel_numbers(tmp_path):
    text = ('"Format","AiM CSV File"\n"Session","x"\n"Sample Rate","10"\n\n'
            '"Time","Damper FL"\n"Time","Damper FL"\n"s","mm"\n"1","2"\n\n'
            + "".join(f'"{0.1 * k:.3f}","{k:.1f}"\n' for k in range(10)))
    p = tmp_path / "aim.csv"
    p.write_text(text)
    raw = read_raw(p)
    assert raw.units == ("s", "mm") and raw.data.shape == (10, 2) and len(raw.notes) == 2
    assert load_log(p).channels["damper_FL"][3] == pytest.approx(3e-3)


def test_plain_csv_units_in_brackets_and_in_a_row(tmp_path):
    p = tmp_path / "plain.csv"
    p.write_text("time [ms],damper_FL (in),speed\n,,mph\n0,1.0,10\n2,1.1,10\n4,1.2,10\n")
    log = load_log(p)
    assert log.rate == 500.0
    assert log.channels["damper_FL"] == pytest.approx([0.0254, 0.02794, 0.03048])
    assert log.channels["speed"][0] == pytest.approx(4.4704)


def test_semicolon_and_decimal_comma(tmp_path):
    p = tmp_path / "eu.csv"
    p.write_text("Time [s];Damper FL [mm]\n0,000;1,5\n0,002;1,6\n0,004;1,7\n")
    log = load_log(p)
    assert log.channels["damper_FL"] == pytest.approx([1.5e-3, 1.6e-3, 1.7e-3])


def test_channel_map_yaml_invert_and_unit(tmp_path):
    p = tmp_path / "log.csv"
    p.write_text("Zeit,Pot VL,Tempo\ns,,km/h\n0,10,36\n0.01,11,36\n0.02,12,36\n")
    m = tmp_path / "map.yaml"
    m.write_text("channels:\n  time: Zeit\n  damper_FL: {name: Pot VL, invert: true, unit: mm}\n  speed: Tempo\n")
    log = load_log(p, m)
    assert log.channels["damper_FL"] == pytest.approx([-0.010, -0.011, -0.012])
    assert log.channels["speed"][0] == pytest.approx(10.0)
    assert log.report["channels"]["damper_FL"]["inverted"] is True


def test_channel_map_unknown_channel_refused(tmp_path):
    m = tmp_path / "map.yaml"
    m.write_text("channels:\n  damper_XX: Pot\n")
    with pytest.raises(InputError, match="damper_XX"):
        load_log(DATA / "motec_i2_export.csv", m)


def test_uneven_sampling_resampled_and_reported():
    rng = np.random.default_rng(0)
    rate = 200.0
    t = np.arange(2000) / rate + rng.uniform(-0.2, 0.2, 2000) / rate  # +-20 % jitter
    x = 0.01 * np.sin(2 * np.pi * 1.3 * t)
    log = from_arrays(t, {"damper_FL": x})
    assert log.rate == rate
    assert np.allclose(np.diff(log.time), 1 / rate)
    assert 0.05 < log.report["jitter"] < 0.3
    # linear interpolation of a 1.3 Hz sine at 200 Hz: error <= (2 pi f)^2 A dt^2 / 8
    err = np.nanmax(np.abs(log.channels["damper_FL"] - 0.01 * np.sin(2 * np.pi * 1.3 * (log.time + t[0]))))
    assert err < (2 * np.pi * 1.3) ** 2 * 0.01 * (1.4 / rate) ** 2 / 8


def test_gap_is_nan_and_reported():
    t = np.r_[np.arange(0, 1.0, 0.002), np.arange(1.5, 2.5, 0.002)]  # 0.5 s drop-out
    log = from_arrays(t, {"damper_FL": np.ones(t.size) * 0.01})
    gaps = log.report["channels"]["damper_FL"]["gaps"]
    assert len(gaps) == 1 and gaps[0][0] == pytest.approx(0.998) and gaps[0][1] == pytest.approx(1.5)
    inside = (log.time > 0.998 + 1e-9) & (log.time < 1.5 - 1e-9)
    assert np.all(np.isnan(log.channels["damper_FL"][inside]))
    assert np.all(np.isfinite(log.channels["damper_FL"][~inside]))
    # one missing sample is not a gap: interpolated
    t2 = np.delete(np.arange(0, 1, 0.002), 100)
    log2 = from_arrays(t2, {"damper_FL": t2})
    assert log2.report["channels"]["damper_FL"]["gaps"] == []
    assert log2.channels["damper_FL"][100] == pytest.approx(0.2)


def test_duplicate_time_stamps_dropped():
    t = np.r_[0.0, 0.01, 0.01, 0.02, 0.03]
    log = from_arrays(t, {"damper_FL": [1.0, 2.0, 9.0, 3.0, 4.0]})
    assert log.report["duplicate_time_stamps_dropped"] == 1
    assert log.channels["damper_FL"] == pytest.approx([1.0, 2.0, 3.0, 4.0])
