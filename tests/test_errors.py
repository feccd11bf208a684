"""ltlplan/errors.py: one base class, the matching builtins, exit codes and the rendered messages
(where: file, line, column, key; what; how to fix)."""

from __future__ import annotations

import pytest

import ltlplan.errors as E


@pytest.mark.parametrize("cls, builtin, code", [
    (E.LTLSyntaxError, ValueError, 2), (E.FormulaClassError, ValueError, 2),
    (E.AutomatonTooLargeError, RuntimeError, 2), (E.MissionError, ValueError, 2),
    (E.ExpressionError, ValueError, 2), (E.NoAcceptingPathError, ValueError, 2),
    (E.ControllerError, ValueError, 2), (E.ControllerDivergedError, RuntimeError, 1),
    (E.OutputError, OSError, 2), (E.InvalidArgumentError, ValueError, 2), (E.HOAError, ValueError, 2)])
def test_every_error_is_an_ltlplan_error_and_its_builtin(cls, builtin, code):
    assert issubclass(cls, E.LtlplanError) and issubclass(cls, builtin)
    assert cls.exit_code == code
    assert cls.__name__ in E.__all__


def test_a_syntax_error_echoes_the_line_with_a_caret_under_the_token():
    e = E.LTLSyntaxError("unexpected ')'", line=2, column=5, text="F p\nG (q))", length=1,
                         hint="remove the extra parenthesis")
    lines = str(e).split("\n")
    assert lines[0] == "unexpected ')' (line 2, column 5)"
    assert lines[1] == "  G (q))"
    assert lines[2] == "  " + " " * 4 + "^"                  # under the 5th character
    assert lines[3] == "remove the extra parenthesis"
    assert e.reason == "unexpected ')'" and (e.line, e.column) == (2, 5)


def test_a_tab_before_the_token_keeps_the_caret_aligned():
    e = E.LTLSyntaxError("bad token", line=1, column=3, text="\tp $", length=1)
    assert str(e).split("\n")[2] == "  \t ^"


def test_a_very_long_line_is_echoed_as_a_window_around_the_column():
    text = "p & " * 100 + "?" + " & q" * 100
    col = text.index("?") + 1
    e = E.LTLSyntaxError("unexpected '?'", line=1, column=col, text=text)
    _, src, caret = str(e).split("\n")
    assert len(src) == 2 + 120 and src[2 + caret.index("^") - 2] == "?"


def test_an_end_of_input_error_points_just_past_the_text():
    e = E.LTLSyntaxError("unexpected end of input", line=1, column=4, text="F (")
    assert str(e).split("\n")[2] == "  " + "   " + "^"


def test_a_mission_error_names_file_line_column_key_and_hint():
    e = E.MissionError("must be > 0, got -1", path="m.yaml", key="predicates.p1.epsilon", line=12,
                       column=27, hint="the tolerance is a distance")
    assert str(e) == "m.yaml:12:27: predicates.p1.epsilon: must be > 0, got -1\n  hint: the tolerance is a distance"
    assert str(E.MissionError("no file", path="m.yaml")) == "m.yaml: no file"
    assert str(E.MissionError("bad", path="m.yaml", line=3)) == "m.yaml:3: bad"
    assert str(E.MissionError("bad", key="a.b")) == "a.b: bad"
    assert E.MissionError("bad", key="a.b").reason == "bad"


def test_an_expression_error_marks_the_token():
    e = E.ExpressionError("unknown name 'y'", text="x + y*2", column=5, length=1)
    assert str(e) == "unknown name 'y' (column 5)\n  x + y*2\n      ^"
    assert e.offset is None and e.entry is None


def test_other_errors_carry_their_details():
    e = E.AutomatonTooLargeError("too many states", limit=100, reached=101)
    assert (e.limit, e.reached, str(e)) == (100, 101, "too many states")
    h = E.HOAError("no Start: header", line=3, column=1)
    assert str(h) == "HOA: no Start: header (line 3, column 1)" and h.reason == "no Start: header"
    assert str(E.HOAError("empty")) == "HOA: empty"
    d = E.ControllerDivergedError("non-finite state", time=1.5, state=[1.0], weights=None)
    assert d.time == 1.5 and d.weights == {} and d.partial is None
    o = E.OutputError("out is a file", path="out")
    assert str(o) == "out is a file" and o.path == "out" and o.errno is None
    n = E.NoAcceptingPathError("no path", allowed_letters=[frozenset({"p"})])
    assert n.allowed_letters == [frozenset({"p"})]
    assert E.ControllerError("Q must be > 0").param is None
