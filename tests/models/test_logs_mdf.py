"""ASAM MDF logs through asammdf (the ``mdf`` extra, installed with the test extra):
channels on their own time bases, units from the file."""

import numpy as np
import pytest

from damperopt.errors import InputError
from damperopt.models.logs.log import load_log

asammdf = pytest.importorskip("asammdf")


def test_mdf_channels_on_their_own_time_bases(tmp_path):
    from asammdf import MDF, Signal

    t = np.arange(0, 2, 0.002)  # dampers at 500 Hz
    ts = np.arange(0, 2, 0.02) + 0.001  # speed at 50 Hz, offset by 1 ms
    m = MDF(version="4.10")
    m.append([Signal(10 * np.sin(2 * np.pi * t), t, name="Damper Pos FL", unit="mm"),
              Signal(0.4 * np.cos(t), t, name="Damper Pos RR", unit="in")])
    m.append([Signal(36 + ts, ts, name="Ground Speed", unit="km/h")])
    p = tmp_path / "run.mf4"
    m.save(p, overwrite=True)
    log = load_log(p)
    assert log.report["format"] == "mdf"
    assert log.rate == 500.0
    k = 100  # t = 0.2 s
    assert log.channels["damper_FL"][k] == pytest.approx(0.01 * np.sin(2 * np.pi * 0.2), abs=1e-12)
    assert log.channels["damper_RR"][k] == pytest.approx(0.4 * 0.0254 * np.cos(0.2), abs=1e-12)
    assert log.channels["speed"][k] == pytest.approx((36 + 0.2) / 3.6, rel=1e-9)  # linear between its samples
    assert log.report["channels"]["speed"]["native_rate_hz"] == pytest.approx(50.0)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # asammdf's __del__ on a broken file
def test_broken_mdf_is_an_input_error(tmp_path):
    p = tmp_path / "broken.mf4"
    p.write_bytes(b"MDF     4.10    " + bytes(48))
    with pytest.raises(InputError, match="not a readable MDF file"):
        load_log(p)
