"""ltlplan/mission/yamlsafe.py: read_text_file, the one reader of every user file (bounded, regular
files only, UTF-8 with the position of a bad byte)."""

from __future__ import annotations

import os
import socket

import pytest

from ltlplan.errors import MissionError
from ltlplan.mission.yamlsafe import read_text_file


def test_text_is_read_and_a_bom_dropped(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_bytes(b"\xef\xbb\xbfname: caf\xc3\xa9\n")
    assert read_text_file(p) == "name: café\n"
    assert read_text_file(str(p), max_bytes=len(p.read_bytes())) == "name: café\n"   # at the limit


def test_a_file_over_the_limit_is_refused_with_its_size(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_bytes(b"x" * 101)
    with pytest.raises(MissionError) as info:
        read_text_file(p, max_bytes=100, what="campaign file")
    assert info.value.reason == "campaign file too large (101 bytes; the limit is 100 bytes)"
    assert info.value.path == str(p)


@pytest.mark.parametrize("kind", ["a directory", "a FIFO", "a socket"])
def test_what_is_not_a_regular_file_is_refused_before_opening(tmp_path, kind):
    p = tmp_path / "thing"
    sock = None
    if kind == "a directory":
        p.mkdir()
    elif kind == "a FIFO":
        os.mkfifo(p)                        # opening it would block: never opened
    else:
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(p))
    try:
        with pytest.raises(MissionError) as info:
            read_text_file(p, what="HOA file")
    finally:
        if sock is not None:
            sock.close()
    assert info.value.reason == f"cannot read the HOA file: it is not a regular file ({kind})"
    assert info.value.hint == "give the path of an ordinary file"


def test_a_device_is_refused():
    with pytest.raises(MissionError, match=r"not a regular file \(a character device\)"):
        read_text_file("/dev/zero")          # reading it would never end


def test_a_missing_file_says_so(tmp_path):
    with pytest.raises(MissionError) as info:
        read_text_file(tmp_path / "nope.yaml")
    assert info.value.reason == "cannot read the mission file: No such file or directory"


def test_bad_utf8_is_located_by_line_and_column(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_bytes(b"name: a\nsystem: {model: p\xe9per}\n")
    with pytest.raises(MissionError) as info:
        read_text_file(p)
    e = info.value
    assert e.reason == "the mission file is not valid UTF-8 text"
    assert (e.line, e.column) == (2, 18)        # the byte 0xe9, 1-based
    assert f"{p}:2:18" in str(e)
