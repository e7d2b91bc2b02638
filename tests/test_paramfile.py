"""TOML parameter files and --set overrides."""

import os

import pytest

from railss.errors import InputError, ParameterError, ParameterFileError
from railss.vehicle.paramfile import apply_settings, read_values, read_vehicle, write_vehicle
from railss.vehicle.params import Vehicle


def test_missing_keys_take_table1(tmp_path):
    p = tmp_path / "v.toml"
    p.write_text("EI = 2.5e9\nzeta_b = 0.1\n")
    v = read_vehicle(p)
    assert v.EI == 2.5e9
    assert v.zeta_b == pytest.approx(0.1)
    assert v.m_c == Vehicle().m_c


def test_round_trip(tmp_path):
    v = Vehicle(EI=1.5e9, c_zc=12345.0)
    p = tmp_path / "out.toml"
    write_vehicle(v, p)
    assert read_vehicle(p) == v
    assert not [f for f in tmp_path.iterdir() if f.name != "out.toml"]  # no temp files left


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("k_zz = 1.0\n", "k_zz"),
        ('m_c = "heavy"\n', "m_c"),
        ("m_c = -5.0\n", "m_c"),
        ("m_c = = 3\n", "not a valid TOML"),
        ("[vehicle]\nm_c = 3.0\n", "flat table"),
        ("a_b = 10.0\n", "a_b"),
    ],
)
def test_bad_files_name_key_and_file(tmp_path, text, fragment):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ParameterFileError) as exc:
        read_vehicle(p)
    assert fragment in str(exc.value)
    assert "bad.toml" in str(exc.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_vehicle(tmp_path / "nope.toml")


def test_a_bom_is_accepted(tmp_path):
    # Windows editors write UTF-8 with a byte-order mark; tomllib alone calls it
    # "Invalid statement"
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbfEI = 2.5e9\n")
    assert read_vehicle(p) == Vehicle(EI=2.5e9)


def test_files_are_read_through_read_input(tmp_path):
    # not regular, or not text: refused before tomllib sees them, naming the option
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    binary = tmp_path / "bin.toml"
    binary.write_bytes(b"EI = 1\n\xff\xfe\n")
    for path, fragment in ((fifo, "FIFO"), (tmp_path, "directory"), (binary, "not UTF-8")):
        with pytest.raises(InputError, match=fragment) as exc:
            read_values(path, option="--params")
        assert str(exc.value).startswith("--params = ")
        assert not isinstance(exc.value, ParameterFileError)


def test_content_errors_name_option_file_and_key(tmp_path):
    p = tmp_path / "v.toml"
    p.write_text("m_c = 1e308\n")
    with pytest.raises(ParameterFileError) as exc:
        read_vehicle(p, option="--params")
    assert str(exc.value).startswith(f"--params {p}: m_c = 1e+308: must lie between")
    assert (exc.value.key, exc.value.value, exc.value.path) == ("m_c", 1e308, str(p))
    assert isinstance(exc.value, InputError)
    p.write_text("m_c = 1\nm_c = 2\n")  # a TOML error: no key, the file named
    with pytest.raises(ParameterFileError, match=r"^--params .*v\.toml: not a valid TOML"):
        read_vehicle(p, option="--params")


def test_settings_later_wins_and_errors():
    v = apply_settings(Vehicle(), ["EI=1e9", "EI=2e9", "zeta_c=0.2"])
    assert v.EI == 2e9
    assert v.zeta_c == pytest.approx(0.2)
    for bad, fragment in (("EI", "NAME=VALUE"), ("foo=1", "foo"), ("EI=abc", "EI"),
                          ("EI=inf", "finite"), ("EI=-1", "EI")):  # fmt: skip
        with pytest.raises(ParameterError, match=fragment):
            apply_settings(Vehicle(), [bad])


def test_knob_and_damper_share_one_slot(tmp_path):
    # the later of zeta_c / c_zc wins, in either order
    v = apply_settings(Vehicle(), ["zeta_c=0.3", "c_zc=1000"])
    assert v.c_zc == 1000.0
    v = apply_settings(Vehicle(), ["c_zc=1000", "zeta_c=0.3"])
    assert v.zeta_c == pytest.approx(0.3)
    v = apply_settings(Vehicle(), ["zeta_b=0.1", "c_zb=5000", "k_zc=1e6"])
    assert v.c_zb == 5000.0
    # a file may not hold both
    p = tmp_path / "both.toml"
    p.write_text("c_zc = 1000.0\nzeta_c = 0.3\n")
    with pytest.raises(ParameterFileError, match="zeta_c and c_zc both given"):
        read_vehicle(p)


def test_file_knob_uses_final_stiffness(tmp_path):
    from railss.cli.common import vehicle_from

    p = tmp_path / "v.toml"
    p.write_text("zeta_c = 0.3\n")

    class Args:
        params = str(p)
        set = ["k_zc=1e6"]  # noqa: RUF012

    v = vehicle_from(Args)
    assert v.k_zc == 1e6
    assert v.zeta_c == pytest.approx(0.3)  # same as --set zeta_c=0.3 --set k_zc=1e6
