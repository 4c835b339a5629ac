"""Bad road input: one table, each message naming the field, the value and the allowed range."""

import pytest

from damperopt.errors import InputError
from damperopt.roads.profile import parse_road

BASE = {"kind": "iso8608", "class": "A"}


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"kind": "iso8608", "class": "J"}, r"road\.class = 'J': unknown ISO 8608 class; allowed: A, B, C, D, E, F, G, H"),
        ({**BASE, "length": 0}, r"road\.length = 0: Input should be greater than 0"),
        ({**BASE, "length": -10.0}, r"road\.length = -10\.0: Input should be greater than 0"),
        ({**BASE, "dx": 0}, r"road\.dx = 0: Input should be greater than 0"),
        ({**BASE, "band": [2.0, 1.0]}, r"road\.band = \[2\.0, 1\.0\]: the lower bound must be below the upper bound"),
        ({**BASE, "band": [1.0, 1.0]}, r"road\.band = \[1\.0, 1\.0\]: the lower bound must be below"),
        ({**BASE, "band": [0.0, 1.0]}, r"road\.band = \[0\.0, 1\.0\]: the lower bound must be > 0"),
        ({**BASE, "dx": 0.25}, r"road\.dx = 0\.25: too coarse .* must be at most 1/\(2\*2\.83\) = 0\.176678 m"),
        ({**BASE, "lenght": 100}, r"road\.lenght: unknown key \(allowed keys: band, class, dx, events, gd_n0, kind, length"),
        ({"kind": "iso8608"}, r"give exactly one of class \(A-H\) and gd_n0"),
        ({"kind": "iso8608", "class": "A", "gd_n0": 1e-5}, r"give exactly one of class"),
        ({"kind": "iso8608", "gd_n0": -1e-5}, r"road\.gd_n0 = -1e-05: Input should be greater than 0"),
        ({**BASE, "waviness": 0}, r"road\.waviness = 0: Input should be greater than 0"),
        ({**BASE, "tracks": "both"}, r"road\.tracks = 'both': Input should be 'identical', 'independent' or 'correlated'"),
        ({"kind": "psd", "w": 2}, r"road\.c: required field is missing"),
        ({"kind": "gravel"}, r"road\.kind = 'gravel': unknown road kind; allowed: iso8608, psd, flat, csv"),
        ({"kind": "flat", "events": [{"kind": "bump", "at": 1, "height": 0.05}]}, r"road\.events\.0\.length: required field is missing"),
        ({"kind": "flat", "events": [{"kind": "pothole", "at": 1, "length": 1, "depth": -0.1}]},
         r"road\.events\.0\.depth = -0\.1: Input should be greater than 0"),
        ({"kind": "flat", "events": [{"kind": "step", "at": 1, "height": 0.1, "side": "left"}]},
         r"road\.events\.0\.side: unknown key \(allowed keys: at, height, kind, tracks\)"),
        ({"kind": "flat", "events": [{"kind": "ramp", "at": 1}]}, r"road\.events\.0: .*'step', 'bump', 'pothole'"),
    ],
)
def test_bad_road_input(spec, message):
    with pytest.raises(InputError, match=message):
        parse_road(spec)


def test_bad_csv_files(tmp_path):
    from damperopt.roads.profile import generate

    (tmp_path / "cols.csv").write_text("x_m,z_left_m\n0,0\n1,0\n")
    with pytest.raises(InputError, match=r"missing column\(s\) z_right_m"):
        generate({"kind": "csv", "path": str(tmp_path / "cols.csv")})
    (tmp_path / "uneven.csv").write_text("x_m,z_left_m,z_right_m\n0,0,0\n1,0,0\n3,0,0\n")
    with pytest.raises(InputError, match=r"x_m must increase with uniform spacing"):
        generate({"kind": "csv", "path": str(tmp_path / "uneven.csv")})
    with pytest.raises(InputError, match=r"road\.path = '.*nope\.csv': file not found"):
        generate({"kind": "csv", "path": str(tmp_path / "nope.csv")})
