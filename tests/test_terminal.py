"""ltlplan/_terminal.py: the status line the run and the sweep rewrite in place."""

from __future__ import annotations

import io

import pytest

from ltlplan._terminal import StatusLine, isatty


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


class _Broken(io.StringIO):
    def isatty(self) -> bool:
        raise ValueError("I/O operation on closed file")


def test_isatty_of_terminals_files_closed_and_odd_streams():
    assert isatty(_Tty()) is True
    assert isatty(io.StringIO()) is False
    closed = io.StringIO()
    closed.close()
    assert isatty(closed) is False          # a closed stream is not a terminal, no error
    assert isatty(_Broken()) is False
    assert isatty(object()) is False         # no isatty at all


def test_a_shorter_line_blanks_the_rest_of_the_longer_one():
    s = StatusLine(io.StringIO())
    s.show("12/40 runs, 3 satisfied")
    s.show("13/40")
    text = s.stream.getvalue()
    assert text == "\r12/40 runs, 3 satisfied" + "\r13/40" + " " * (len("12/40 runs, 3 satisfied") - 5)
    # what a terminal shows after the carriage returns: only the last line
    assert text.rsplit("\r", 1)[-1].rstrip() == "13/40"


def test_a_kept_line_ends_with_a_newline_and_the_next_starts_fresh():
    s = StatusLine(io.StringIO())
    s.show("running stage 1")
    s.show("done", keep=True)
    s.show("ab")
    assert s.stream.getvalue() == "\rrunning stage 1" + "\rdone" + " " * 11 + "\n" + "\rab"


def test_clear_blanks_the_line_once():
    s = StatusLine(io.StringIO())
    s.clear()                                # nothing shown: nothing written
    assert s.stream.getvalue() == ""
    s.show("abc")
    s.clear()
    s.clear()
    assert s.stream.getvalue() == "\rabc" + "\r   \r"


@pytest.mark.parametrize("columns, expected", [(30, 29), (10, 20)])
def test_a_line_is_cut_to_the_terminal_width_but_a_kept_line_is_not(monkeypatch, columns, expected):
    import os
    import shutil

    monkeypatch.setattr(shutil, "get_terminal_size", lambda fallback=(100, 24): os.terminal_size((columns, 24)))
    s = StatusLine(io.StringIO())
    s.show("x" * 80)
    assert s.stream.getvalue() == "\r" + "x" * expected   # a wrapped line could not be rewritten
    s.show("y" * 80, keep=True)
    assert s.stream.getvalue().endswith("\r" + "y" * 80 + "\n")
