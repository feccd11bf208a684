"""ltlplan/report/atomic.py: files written whole or not at all, values made plain JSON."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from ltlplan.logic import parse
from ltlplan.report.atomic import atomic_write_bytes, atomic_write_text, to_jsonable


def test_a_write_replaces_the_file_and_leaves_no_temporary(tmp_path):
    p = tmp_path / "sub" / "report.json"
    atomic_write_text(p, "old")
    atomic_write_text(p, "néw ✓")
    assert p.read_bytes() == "néw ✓".encode("utf-8")
    assert sorted(q.name for q in p.parent.iterdir()) == ["report.json"]   # parent made, no .tmp


def test_the_mode_is_what_open_would_give(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write_bytes(tmp_path / "a", b"x")
    finally:
        os.umask(old)
    assert (tmp_path / "a").stat().st_mode & 0o777 == 0o640             # 0666 & ~umask, not 0600


def test_a_failed_write_keeps_the_old_file_and_removes_the_temporary(tmp_path, monkeypatch):
    p = tmp_path / "trace.csv"
    atomic_write_text(p, "complete old content")

    def crash(src, dst):
        raise KeyboardInterrupt                      # Ctrl-C just before the rename

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(KeyboardInterrupt):
        atomic_write_text(p, "half")
    assert p.read_text() == "complete old content"
    assert [q.name for q in tmp_path.iterdir()] == ["trace.csv"]


def test_to_jsonable_gives_strict_json():
    value = {"i": np.int64(3), "f": np.float32(0.5), "b": np.bool_(True), "nan": float("nan"),
             "inf": np.float64(-np.inf), "a": np.array([[1, 2], [3, 4]]), "t": (1, 2.5),
             "s": {"p2", "p1"}, 7: None, "formula": parse("F p1 & G !p2")}
    out = to_jsonable(value)
    assert json.loads(json.dumps(out, allow_nan=False)) == out
    assert out["i"] == 3 and type(out["i"]) is int
    assert out["f"] == 0.5 and type(out["f"]) is float
    assert out["b"] is True
    assert out["nan"] is None and out["inf"] is None
    assert out["a"] == [[1, 2], [3, 4]] and out["t"] == [1, 2.5]
    assert out["s"] == ["p1", "p2"]                  # sets sorted
    assert out["7"] is None                          # keys as text
    assert out["formula"] == "(F p1) & (G !p2)"      # formulas as text the parser reads back
    assert parse(out["formula"]) == value["formula"]
