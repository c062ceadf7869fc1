"""Review 13 (GNSS from real receivers): RINEX layouts a real receiver's file can have."""

from __future__ import annotations

import numpy as np
import pytest

from gnss_helpers import NAV, rinex3_obs
from posekit.errors import InputError
from posekit.gnss import read_nav, read_obs, spp


def _scaled(obs, factors: dict[str, int], record: str, tmp_path):
    """The first 5 epochs as RINEX 3.04 with each code's values stored times its factor
    (codes as rinex3_obs names them) and the given SYS / SCALE FACTOR record(s)."""
    names = {"C1": "C1C", "L1": "L1C", "P2": "C2W", "L2": "L2W"}
    codes = [names[c] for c in obs.header.obs_types["G"]]
    out = []
    for line in rinex3_obs(obs, 5).splitlines():
        if line.startswith("G") and "OBS TYPES" not in line:
            fields = [line[3 + 16 * i : 17 + 16 * i] for i in range(len(codes))]
            line = line[:3] + "".join(
                (f"{float(v) * factors.get(c, 1):14.3f}" if v.strip() else v.ljust(14)) + "  "
                for c, v in zip(codes, fields, strict=True)
            )
        if "INTERVAL" in line:
            out += [r.ljust(60) + "SYS / SCALE FACTOR" for r in record.split("\n")]
        out.append(line.rstrip())
    path = tmp_path / "scaled.rnx"
    path.write_text("\n".join(out) + "\n")
    return path


@pytest.fixture
def plain(obs, tmp_path):
    path = tmp_path / "plain.rnx"
    path.write_text(rinex3_obs(obs, 5))
    return read_obs(path)


def test_scale_factor_of_one_code_is_divided_out(obs, plain, tmp_path):
    """SYS / SCALE FACTOR (RINEX 3.0x: "factor to divide stored observations with before
    use") was ignored: C1C stored ×10 came out 10× (every epoch failed as residual_test)."""
    path = _scaled(obs, {"C1C": 10}, "G   10   1 C1C", tmp_path)
    got = read_obs(path)
    assert got.header.scale_factors == {"G": {"C1C": 10}}
    np.testing.assert_allclose(got.data["C1C"], plain.data["C1C"], rtol=1e-15)
    np.testing.assert_array_equal(got.data["L1C"], plain.data["L1C"])
    fix = spp(got, NAV)
    assert fix.success.all()
    np.testing.assert_allclose(fix.position, spp(plain, NAV).position, atol=1e-6)


def test_scale_factor_for_all_types_and_two_records(obs, plain, tmp_path):
    """A blank number of types means every type of that system; records per factor."""
    path = _scaled(obs, {c: 100 for c in ("L1C", "C1C", "L2W", "C2W")}, "G  100", tmp_path)
    got = read_obs(path)
    for code in plain.data:
        np.testing.assert_allclose(got.data[code], plain.data[code], rtol=1e-14)
    path = _scaled(obs, {"L1C": 10, "L2W": 100}, "G   10   1 L1C\nG  100   1 L2W", tmp_path)
    got = read_obs(path)
    assert got.header.scale_factors == {"G": {"L1C": 10, "L2W": 100}}
    for code in plain.data:
        np.testing.assert_allclose(got.data[code], plain.data[code], rtol=1e-14)


@pytest.mark.parametrize(
    ("record", "message"),
    [
        ("G    7   1 C1C", "line 7: expected a scale factor of 1, 10, 100 or 1000"),
        ("G   10   1 C5Q", "line 7: 'SYS / SCALE FACTOR' names 'C5Q'"),
        ("G   10   2 C1C", "line 7: expected 2 observation types"),
        ("G   1x   1 C1C", "line 7: expected an integer for the scale factor"),
    ],
)
def test_bad_scale_factor_records_name_the_line(obs, tmp_path, record, message):
    with pytest.raises(InputError, match=message):
        read_obs(_scaled(obs, {}, record, tmp_path))


def test_rinex2_has_no_scale_factor(obs):
    assert obs.header.scale_factors == {}


def test_rinex2_obs_scale_factor_is_refused_unless_one(tmp_path):
    """RINEX 2.20's OBS SCALE FACTOR was read past: values stored ×10 came out ×10."""
    from gnss_helpers import OBS

    lines = OBS.read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if "INTERVAL" in line)
    for factor, ok in ((1, True), (10, False)):
        record = f"{factor:6d}{0:6d}".ljust(60) + "OBS SCALE FACTOR"
        path = tmp_path / f"s{factor}.05o"
        path.write_text("\n".join([*lines[:at], record, *lines[at:]]) + "\n")
        if ok:
            assert len(read_obs(path)) == 120
        else:
            with pytest.raises(InputError, match=rf"line {at + 1}: expected no OBS SCALE FACTOR"):
                read_obs(path)


def test_compressed_files_say_so(tmp_path):
    """GEONET and the IGS serve Hatanaka-compressed (.d, .crx) and gzipped files; the error
    was 'expected a RINEX file starting with RINEX VERSION / TYPE' with the first line."""
    import gzip

    from gnss_helpers import OBS

    crx = tmp_path / "07590920.05d"
    crx.write_text(
        "1.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE\n"
        "RNX2CRX ver.4.0.7                       02-Apr-05 00:00     CRINEX PROG / DATE\n"
    )
    with pytest.raises(InputError, match=r"line 1: .*Hatanaka-compressed .*crx2rnx"):
        read_obs(crx)
    gz = tmp_path / "07590920.05o.gz"
    gz.write_bytes(gzip.compress(OBS.read_bytes()))
    with pytest.raises(InputError, match=r"line 1: .*gzip-compressed"):
        read_obs(gz)
    with pytest.raises(InputError, match=r"line 1: .*gzip-compressed"):
        read_nav(gz)


@pytest.mark.parametrize(
    ("label", "field"),
    [("APPROX POSITION XYZ", "approx_position"), ("ANTENNA: DELTA H/E/N", "antenna_delta"),
     ("INTERVAL", "interval"), ("LEAP SECONDS", "leap_seconds")],
)  # fmt: skip
def test_an_optional_header_record_written_blank_is_absent(obs, tmp_path, label, field):
    """A kinematic logger's blank APPROX POSITION XYZ (RINEX 3: optional for moving
    platforms) refused the whole file ('expected a number for APPROX POSITION XYZ')."""
    from gnss_helpers import OBS

    lines = OBS.read_text().splitlines()
    if not any(line[60:].strip() == label for line in lines):  # LEAP SECONDS: add one
        lines.insert(lines.index(" " * 60 + "END OF HEADER"), f"{13:6d}".ljust(60) + label)
    lines = [" " * 60 + label if line[60:].strip() == label else line for line in lines]
    path = tmp_path / "blank.05o"
    path.write_text("\n".join(lines) + "\n")
    got = read_obs(path)
    value = getattr(got.header, field)
    assert value is None or np.isnan(value).all()
    np.testing.assert_array_equal(got.data["C1"], obs.data["C1"])
    assert spp(got, NAV).success.all()


def test_a_comment_between_the_observation_type_lines(obs, tmp_path):
    """A COMMENT line between a system's type lines (comments may stand anywhere in the
    header) was 'expected 10 observation types ... the type lines end after 9'."""
    from gnss_helpers import OBS

    codes = ["L1", "C1", "L2", "P2", "D1", "D2", "S1", "S2", "P1", "C2"]
    head = f"{10:6d}" + "".join(f"{c:>6}" for c in codes[:9])
    lines = OBS.read_text().splitlines()
    at = next(i for i, line in enumerate(lines) if "TYPES OF OBSERV" in line)
    records = [
        head.ljust(60) + "# / TYPES OF OBSERV",
        "types continue below".ljust(60) + "COMMENT",
        (" " * 6 + f"{codes[9]:>6}").ljust(60) + "# / TYPES OF OBSERV",
    ]
    end = lines.index(" " * 60 + "END OF HEADER")
    path = tmp_path / "comment.05o"
    path.write_text("\n".join([*lines[:at], *records, *lines[at + 1 : end + 1]]) + "\n")
    got = read_obs(path)  # the header only matters here: no epochs follow
    assert got.header.obs_types["G"] == tuple(codes) and len(got) == 0
