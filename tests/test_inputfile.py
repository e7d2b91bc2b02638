"""railss.io.inputfile: only regular files, with a size limit, are read."""

import os

import pytest

from railss.errors import InputError
from railss.io.inputfile import read_input


def test_reads_a_regular_file_and_drops_a_bom(tmp_path):
    f = tmp_path / "a.toml"
    f.write_bytes(b"\xef\xbb\xbfm_c = 1.0\n")
    assert read_input(f, option="--params") == "m_c = 1.0\n"


@pytest.mark.parametrize("target", ["/dev/zero", "/dev/null"])
def test_devices_are_refused_before_reading(target):
    if not os.path.exists(target):
        pytest.skip(f"{target} not on this system")
    with pytest.raises(InputError, match=r"--params.*device"):
        read_input(target, option="--params")


def test_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="FIFO"):
        read_input(fifo, option="--params")


def test_directory_missing_empty_and_too_large(tmp_path):
    with pytest.raises(InputError, match="directory"):
        read_input(tmp_path, option="--params")
    with pytest.raises(InputError, match="cannot read"):
        read_input(tmp_path / "missing", option="--params")
    with pytest.raises(InputError, match="cannot read a parameter file from an empty path"):
        read_input("", option="--params", what="parameter file")
    big = tmp_path / "big"
    big.write_bytes(b"x" * 101)
    with pytest.raises(InputError, match="larger than 100 bytes"):
        read_input(big, option="--params", max_bytes=100)


def test_binary_is_refused(tmp_path):
    f = tmp_path / "bin"
    f.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InputError, match="not UTF-8"):
        read_input(f, option="--track-file")
