"""Bad logs and bad options: an InputError naming the channel (CLI exit 2, API 422)."""

from pathlib import Path

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.logs import report
from damperopt.models.logs.log import from_arrays, load_log

DATA = Path(__file__).resolve().parents[1] / "data" / "logs"


def _write(tmp_path, text, name="log.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


CASES = [
    ("no time channel", "Damper FL [mm],Speed [km/h]\n1,50\n2,50\n", None, r"^time: the log .* has no time channel"),
    ("map names a missing column", "Time [s],Damper FL [mm]\n0,1\n0.01,2\n",
     "channels:\n  damper_FL: Pot VL\n", r"^map\.channels\.damper_FL = 'Pot VL': no such column"),
    ("unknown unit", "Time [s],Damper FL [bananas]\n0,1\n0.01,2\n", None,
     r"^damper_FL \(column 'Damper FL'\): unknown unit 'bananas'"),
    ("unit of the wrong kind", "Time [s],Damper FL [mm/s]\n0,1\n0.01,2\n", None,
     r"^damper_FL \(column 'Damper FL'\): unit 'mm/s' is not a unit of length"),
    ("no unit", "Time [s],Damper FL\n0,1\n0.01,2\n", None, r"^damper_FL \(column 'Damper FL'\): the log gives no unit"),
    ("time going back", "Time [s],Damper FL [mm]\n0,1\n0.01,2\n0.005,3\n", None, r"^time: goes back"),
    ("one sample", "Time [s],Damper FL [mm]\n0,1\n", None, r"^time: the log has 1 time stamp"),
    ("empty file", "", None, r"the file is empty"),
    ("time base mostly gaps", "Time [s],Damper FL [mm]\n0,1\n0.001,2\n0.002,3\n1000,4\n", None,
     r"^time: 4 time stamps span 1000 s.*mostly gaps"),
    ("unknown channel in the map", "Time [s],Damper FL [mm]\n0,1\n0.01,2\n", "channels:\n  damper_X: a\n",
     r"^map\.channels: .*unknown channel\(s\) damper_X"),
]


@pytest.mark.parametrize("what,text,cmap,message", CASES, ids=[c[0] for c in CASES])
def test_bad_log_names_the_channel(tmp_path, what, text, cmap, message):
    p = _write(tmp_path, text)
    m = _write(tmp_path, cmap, "map.yaml") if cmap else None
    with pytest.raises(InputError, match=message):
        load_log(p, m)


def test_missing_file():
    with pytest.raises(InputError, match=r"log = .*nope.csv.*file not found"):
        load_log(DATA / "nope.csv")


def test_sample_rate_too_low_for_the_filter():
    t = np.arange(0, 20, 0.01)  # 100 Hz
    log = from_arrays(t, {"damper_FL": 0.01 * np.sin(t), "speed": np.full(t.size, 15.0)})
    with pytest.raises(InputError, match=r"^damper_FL: at 100 Hz a 20 ms Savitzky-Golay window holds 3 sample"):
        report.show(log)


def test_log_shorter_than_the_filter_window():
    # the hand-written MoTeC sample: 12 samples at 100 Hz; a 100 ms window needs 11 in a row, 200 ms 21
    with pytest.raises(InputError, match=r"^damper_FL: the longest stretch without gaps has 12 sample"):
        report.show(DATA / "motec_i2_export.csv", window_ms=200.0)


def test_no_damper_channel():
    log = from_arrays(np.arange(0, 1, 0.002), {"speed": np.full(500, 10.0)})
    with pytest.raises(InputError, match=r"^damper_FL: the log has no damper position channel"):
        report.show(log)


def test_road_without_speed():
    from damperopt.models.vehicle import load_vehicle

    t = np.arange(0, 20, 0.002)
    log = from_arrays(t, {"damper_FL": 0.01 * np.sin(t)})
    veh = load_vehicle(Path(__file__).resolve().parents[2] / "examples" / "ure05e_vehicle.yaml")
    with pytest.raises(InputError, match=r"^speed: the log has no such channel"):
        report.road(log, veh)


def test_bad_segment_range():
    with pytest.raises(InputError, match=r"^speed = '10-20': must be LO:HI"):
        report.parse_range("10-20", "speed")
