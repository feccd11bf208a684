"""Parser: precedence, spellings, spans, golden error messages, limits."""

from __future__ import annotations

import importlib.resources

import pytest

import ltlplan
from ltlplan.errors import LTLSyntaxError
from ltlplan.logic import parser as parser_mod
from ltlplan.logic.parser import MAX_DEPTH, parse
from ltlplan.logic.syntax import (FALSE, TRUE, Always, And, Atom, Equiv, Eventually, Implies, Next,
                                  Not, Or, Release, StrongRelease, Until, WeakUntil, Xor, depth)

p, q, r, a, b, c = (Atom(n) for n in "pqrabc")


# ---------------------------------------------------------------------------
# precedence and associativity (the done-when list of the issue)

@pytest.mark.parametrize("text, expected", [
    ("F p U q", Until(Eventually(p), q)),
    ("a -> b -> c", Implies(a, Implies(b, c))),
    ("a U b U c", Until(a, Until(b, c))),
    ("!a U b", Until(Not(a), b)),
    ("a & b | c", Or((And((a, b)), c))),
    ("X F p", Next(Eventually(p))),
    ("[]<> p", Always(Eventually(p))),
    # more of the ladder
    ("a | b & c", Or((a, And((b, c))))),
    ("a <-> b -> c", Equiv(a, Implies(b, c))),
    ("a -> b <-> c", Implies(a, Equiv(b, c))),
    ("a xor b xor c", Xor(Xor(a, b), c)),
    ("a xor b | c", Or((Xor(a, b), c))),     # Spot: | binds weaker than xor
    ("a | b xor c", Or((a, Xor(b, c)))),
    ("a xor b & c", Xor(a, And((b, c)))),
    ("a -> b xor c", Implies(a, Xor(b, c))),
    ("a & b U c", And((a, Until(b, c)))),
    ("a U b & c", And((Until(a, b), c))),
    ("a R b W c M p", Release(a, WeakUntil(b, StrongRelease(c, p)))),
    ("a V b", Release(a, b)),
    ("G p U q", Until(Always(p), q)),
    ("X p U q", Until(Next(p), q)),
    ("! F p", Not(Eventually(p))),
    ("F ! p", Eventually(Not(p))),
    ("!(a U b)", Not(Until(a, b))),
    ("F (p U q)", Eventually(Until(p, q))),
    ("a & b & c", And((a, b, c))),
    ("a & (b & c)", And((a, b, c))),
    ("(a | b) | (c | p)", Or((a, b, c, p))),
    ("(a & b) | c & p", Or((And((a, b)), And((c, p))))),
    ("((p))", p),
])
def test_precedence(text, expected):
    assert parse(text) == expected


def test_and_or_are_flat_after_parsing():
    f = parse("a & (b & (c & (p & q))) & r")
    assert f == And((a, b, c, p, Atom("q"), Atom("r")))
    assert not any(isinstance(o, And) for o in f.operands)


@pytest.mark.parametrize("ascii_, unicode_", [
    ("!p", "¬p"), ("~p", "¬p"),
    ("a & b", "a ∧ b"), ("a && b", "a ∧ b"), ("a /\\ b", "a ∧ b"),
    ("a | b", "a ∨ b"), ("a || b", "a ∨ b"), ("a \\/ b", "a ∨ b"),
    ("a -> b", "a → b"), ("a => b", "a → b"), ("a --> b", "a ⇒ b"),
    ("a <-> b", "a ↔ b"), ("a <=> b", "a ↔ b"), ("a <--> b", "a ⇔ b"),
    ("a xor b", "a ⊕ b"), ("a ^ b", "a ⊕ b"),
    ("X p", "○p"), ("() p", "○p"), ("X[!] p", "○p"),
    ("F p", "◇p"), ("<> p", "◇p"),
    ("G p", "□p"), ("[] p", "□p"),
    ("G (p -> F q)", "□(p → ◇q)"),
    ("[](p -> <>q)", "□(p → ◇q)"),
])
def test_unicode_and_ascii_spellings_agree(ascii_, unicode_):
    assert parse(ascii_) == parse(unicode_)


@pytest.mark.parametrize("text", ["true", "True", "TRUE", "1", "⊤"])
def test_true_spellings(text):
    assert parse(text) == TRUE


@pytest.mark.parametrize("text", ["false", "False", "FALSE", "0", "⊥"])
def test_false_spellings(text):
    assert parse(text) == FALSE


def test_atoms_and_keywords():
    assert parse("p1 & charging_station & _x & pUq") == And(
        (Atom("p1"), Atom("charging_station"), Atom("_x"), Atom("pUq")))
    # keywords are whole words: these are atoms
    assert parse("xorx & trueish & false_alarm") == And(
        (Atom("xorx"), Atom("trueish"), Atom("false_alarm")))


def test_quoted_atoms():
    assert parse('"x > 3"') == Atom("x > 3")
    assert parse('"p"') == Atom("p")                  # quoting a plain name changes nothing
    assert parse('"true"') == Atom("true")            # ... but makes keywords atoms
    assert parse('"say \\"hi\\"" & "a\\\\b"') == And((Atom('say "hi"'), Atom("a\\b")))
    assert parse('G !"x > 3"') == Always(Not(Atom("x > 3")))


def test_whitespace_and_newlines_are_ignored():
    assert parse("  F\n\tp \r\n U  q ") == Until(Eventually(p), q)


def test_spans_carry_source_positions():
    text = "F p1 & (G q U r)"
    f = parse(text)
    assert (f.span.start, f.span.end, f.span.column) == (0, len(text), 1)
    fp, u = f.operands
    assert text[fp.span.start:fp.span.end] == "F p1"
    assert text[u.span.start:u.span.end] == "G q U r"     # parentheses are not part of a node
    assert u.left.span.column == 9 and u.right.span.column == 15
    g = parse("a\n  & G q")
    assert (g.operands[1].span.line, g.operands[1].span.column) == (2, 5)


def test_equality_ignores_spans():
    assert parse("a & b") == parse("a  &   b")
    assert hash(parse("F (p)")) == hash(parse("F p"))


def test_public_entry_point():
    assert ltlplan.parse is parse
    assert ltlplan.logic.parse is parse


def test_parse_rejects_non_strings():
    with pytest.raises(TypeError):
        parse(b"p")


# ---------------------------------------------------------------------------
# golden error messages: exact text and position

def _err(text):
    with pytest.raises(LTLSyntaxError) as info:
        parse(text)
    return info.value


GOLDEN = [
    # (input, line, column, exact message)
    ("", 1, 1,
     "empty input: expected a formula (line 1, column 1)\n"
     "  \n"
     "  ^"),
    ("   ", 1, 4,
     "empty input: expected a formula (line 1, column 4)\n"
     "     \n"
     "     ^"),
    ("p U", 1, 4,
     "missing right operand for `U`: expected a formula, found end of input (line 1, column 4)\n"
     "  p U\n"
     "     ^"),
    ("p U )", 1, 5,
     "missing right operand for `U`: expected a formula, found `)` (line 1, column 5)\n"
     "  p U )\n"
     "      ^"),
    ("& q", 1, 1,
     "missing left operand for `&`: expected a formula before it (line 1, column 1)\n"
     "  & q\n"
     "  ^"),
    ("(U q)", 1, 2,
     "missing left operand for `U`: expected a formula before it (line 1, column 2)\n"
     "  (U q)\n"
     "   ^"),
    ("F", 1, 2,
     "missing operand for `F`: expected a formula, found end of input (line 1, column 2)\n"
     "  F\n"
     "   ^"),
    ("(p & q", 1, 7,
     "missing closing parenthesis: expected `)` for the `(` at column 1, found end of input "
     "(line 1, column 7)\n"
     "  (p & q\n"
     "        ^"),
    ("p )", 1, 3,
     "unexpected `)` without a matching `(`: expected a binary operator or end of input "
     "(line 1, column 3)\n"
     "  p )\n"
     "    ^"),
    ("p $ q", 1, 3,
     "unknown character `$`: expected a binary operator or end of input (line 1, column 3)\n"
     "  p $ q\n"
     "    ^"),
    ("Fgoal", 1, 1,
     "operator `F` glued to atom `goal`: did you mean `F goal`? (line 1, column 1)\n"
     "  Fgoal\n"
     "  ^^^^^\n"
     "hint: separate operators from atoms with a space; atoms start with a lower-case letter"),
    ("GFp", 1, 1,
     "operators `G F` glued to atom `p`: did you mean `G F p`? (line 1, column 1)\n"
     "  GFp\n"
     "  ^^^\n"
     "hint: separate operators from atoms with a space; atoms start with a lower-case letter"),
    ("Goal", 1, 1,
     "atom `Goal` starts with an upper-case letter: atoms start with a lower-case letter or `_`, "
     "or are double-quoted (line 1, column 1)\n"
     "  Goal\n"
     "  ^^^^\n"
     'hint: write `goal` or `"Goal"`; or `G oal` for the operator applied to `oal`'),
    ("F p q", 1, 5,
     "trailing input after a complete formula: found atom `q`, expected a binary operator or end "
     "of input (line 1, column 5)\n"
     "  F p q\n"
     "      ^\n"
     "hint: two formulas must be joined by a binary operator such as `&`, `|` or `U`"),
]


@pytest.mark.parametrize("text, line, column, message", GOLDEN, ids=[g[0] or "empty" for g in GOLDEN])
def test_golden_error_messages(text, line, column, message):
    e = _err(text)
    assert (e.line, e.column, e.text) == (line, column, text)
    assert str(e) == message


@pytest.mark.parametrize("text, column, start", [
    ("p & & q", 5, "missing right operand for `&`: expected a formula, found `&`"),
    ("F & q", 3, "missing operand for `F`: expected a formula, found `&`"),
    ("( )", 1, "empty parentheses: expected a formula between `(` and `)`"),
    ("(", 2, "missing formula after `(`: expected a formula, found end of input"),
    ("(p q)", 4, "unexpected atom `q`: expected a binary operator or `)`"),
    ("p q", 3, "trailing input after a complete formula: found atom `q`"),
    ("(a & b) )", 9, "unexpected `)` without a matching `(`"),
    (") p", 1, "unexpected `)` without a matching `(`: expected a formula"),
    ("p - q", 3, "unknown character `-`: expected a binary operator or end of input"),
    ('p & "abc', 5, 'unterminated quoted atom: expected a closing `"` on the same line'),
    ('p & ""', 5, 'empty quoted atom `""`: expected a name between the quotes'),
    ("10 & p", 1, "`10` is not an atom"),
    ("p & Hello", 5, "atom `Hello` starts with an upper-case letter"),
    ("p Fq", 3, "operator `F` glued to atom `q`"),
    ("Xp1 & q", 1, "operator `X` glued to atom `p1`: did you mean `X p1`?"),
    ("p U q U", 8, "missing right operand for `U`"),
    ("p $", 3, "unknown character `$`"),
])
def test_specific_errors(text, column, start):
    e = _err(text)
    assert e.column == column
    assert str(e).startswith(start), str(e)


def test_hint_for_partial_operator():
    assert "did you mean `->` (implies)?" in str(_err("p - q"))


def test_multiline_errors_point_at_the_right_line():
    e = _err("a\n& (b |")
    assert (e.line, e.column) == (2, 7)
    assert str(e).splitlines()[1:] == ["  & (b |", "        ^"]
    e = _err("(a &\n b")
    assert (e.line, e.column) == (2, 3)
    assert "for the `(` at line 1, column 1" in str(e)


def test_end_of_input_errors_point_just_past_the_end():
    for text in ["p U", "p &   ", "(p", "G (p -> F"]:
        e = _err(text)
        assert e.column == len(text) + 1, text


def test_error_is_a_value_error_with_reason():
    e = _err("p U")
    assert isinstance(e, ValueError)
    assert e.reason.startswith("missing right operand")


# ---------------------------------------------------------------------------
# limits: deep and long input

def test_deep_parentheses_parse():
    assert parse("(" * 5000 + "p" + ")" * 5000) == p


def test_deep_parenthesised_and_chain_is_flat():
    f = parse("(p & " * 5000 + "q" + ")" * 5000)
    assert isinstance(f, And) and len(f.operands) == 5001 and depth(f) == 1


def test_chain_of_10000_and_parses_flat():
    f = parse(" & ".join(f"p{i}" for i in range(10_001)))
    assert isinstance(f, And) and len(f.operands) == 10_001
    assert depth(f) == 1


def test_max_depth_is_accepted_and_safe_for_eq_hash_repr():
    text = "!" * MAX_DEPTH + "p"
    f, g = parse(text), parse(text)
    assert depth(f) == MAX_DEPTH

    def nested(k):  # eq/hash/repr called from deep inside other code must still work
        if k:
            return nested(k - 1)
        return f == g, hash(f) == hash(g), len(repr(f))

    assert nested(250)[:2] == (True, True)


def test_a_sequenced_visit_of_1000_waypoints_parses_compares_and_prints():
    # F(p1 & F(p2 & ... F p1000)): operator depth 1999, far past Python's recursion limit
    from ltlplan.automata.families import sequenced
    from ltlplan.logic.printing import to_string

    text = sequenced(1000)
    f, g = parse(text), parse(text)
    assert depth(f) == 1999
    assert f == g and hash(f) == hash(g) and f is not g
    assert parse(to_string(f)) == f
    assert repr(f).startswith("Eventually(operand=And(operands=(Atom(name='p1'), Eventually(")
    h = parse(text.replace("p1000", "p999"))
    assert h != f and not (h == f)


def test_formula_hash_is_the_same_in_another_process_and_pickle_keeps_it():
    import pickle
    import subprocess
    import sys

    text = "F(p1 & F(\"x > 3\" U !q)) | G r"
    code = ("import sys; from ltlplan.logic.parser import parse; "
            f"print(hash(parse({text!r})))")
    import os
    from pathlib import Path

    root = str(Path(__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONHASHSEED": "123",
           "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         cwd=root, check=True)
    f = parse(text)
    assert int(out.stdout) == hash(f)
    g = pickle.loads(pickle.dumps(f))
    assert g == f and hash(g) == hash(f) and {f: 1}[g] == 1


@pytest.mark.slow
def test_too_deep_is_refused_where_the_limit_is_crossed():
    n = MAX_DEPTH + 500
    text = "(p U " * n + "q" + ")" * n
    e = _err(text)
    # innermost U has depth 1; the one at depth MAX_DEPTH + 1 is the (MAX_DEPTH+1)-th from the inside
    k = n - (MAX_DEPTH + 1)
    assert e.column == 5 * k + 4 and text[e.column - 1] == "U"
    assert e.reason.startswith(f"formula nested too deeply: this `U` is at operator depth "
                               f"{MAX_DEPTH + 1}, the maximum is {MAX_DEPTH}")


@pytest.mark.slow
def test_long_right_assoc_chain_is_refused_cleanly():
    e = _err(" -> ".join(f"p{i}" for i in range(MAX_DEPTH + 2)))
    assert "nested too deeply" in e.reason


def test_deep_negation_is_refused():
    e = _err("!" * (MAX_DEPTH + 500) + "p")
    assert e.column == 500


@pytest.mark.slow
def test_one_megabyte_input_parses():
    # ~1 MB with ~46,000 operators (the densest 1 MB inputs are timed in the report, not here)
    text = " & ".join(f"station_{i:06d}_zone" for i in range(46_000))
    assert len(text) > 1_000_000
    f = parse(text)
    assert isinstance(f, And) and len(f.operands) == 46_000


def test_one_megabyte_quoted_atom_and_whitespace():
    assert parse('"' + "x" * 1_000_000 + '"') == Atom("x" * 1_000_000)
    e = _err(" " * 1_000_000)
    assert e.column == 1_000_001 and len(str(e)) < 400   # the echoed line is windowed


# ---------------------------------------------------------------------------
# the grammar is package data

def test_grammar_is_read_once_and_cached(monkeypatch):
    from ltlplan import _resources

    text = _resources.read_grammar("ltl.lark")
    assert parser_mod.grammar_text() == text
    assert "precedence" in text.lower() and "-> implies" in text
    calls = []
    real = _resources.read_grammar

    def spy(name):
        calls.append(name)
        return real(name)

    monkeypatch.setattr(parser_mod, "read_grammar", spy)
    parser_mod._lark.cache_clear()
    try:
        assert parse("F p U q") == Until(Eventually(p), q)
        assert calls == ["ltl.lark"]
        parse("G p")
        assert calls == ["ltl.lark"]          # built once, then cached
    finally:
        parser_mod._lark.cache_clear()


def test_grammar_found_from_a_checkout_without_the_package(monkeypatch):
    from ltlplan import _resources

    def no_package(name):
        raise ModuleNotFoundError(name)

    monkeypatch.setattr(_resources.importlib.resources, "files", no_package)
    # the module's own sibling folder in a checkout; the tests' checkout when ltlplan is installed
    from pathlib import Path

    monkeypatch.setattr(_resources, "_CHECKOUT_GRAMMARS", Path(__file__).resolve().parents[2] / "grammar")
    assert "?formula" in _resources.read_grammar("ltl.lark")
    assert "?power" in _resources.read_grammar("expr.lark")


def test_caret_keeps_tabs_aligned():
    e = _err("p\t&\t$")
    assert str(e).splitlines()[1:] == ["  p\t&\t$", "   \t \t^"]


@pytest.mark.parametrize("text, message", [
    ("GF p", "operators `GF` written together: did you mean `G F`?"),
    ("Fa", "operator `F` glued to atom `a`: did you mean `F a`?"),
    ("Fire", "atom `Fire` starts with an upper-case letter"),
    ("p & 12 q", "`12` is not an atom"),
    ("(Goal q)", "atom `Goal` starts with an upper-case letter"),
    ("Up", "atom `Up` starts with an upper-case letter"),
])
def test_upper_case_words(text, message):
    assert _err(text).reason.startswith(message)


def test_trailing_blank_lines_do_not_move_the_end_of_input():
    e = _err("p U\n  \n")
    assert (e.line, e.column) == (1, 4)


@pytest.mark.slow
def test_deep_formulas_pickle_and_deepcopy_without_recursion():
    import copy
    import pickle

    f = parse("!" * 5000 + "p")
    g = pickle.loads(pickle.dumps(f))
    assert g == f and hash(g) == hash(f) and g.span == f.span
    assert copy.deepcopy(f) == f
    h = parse("F(a & (b U \"x > 3\")) | (c <-> X d)")
    k = pickle.loads(pickle.dumps(h))
    assert k == h and k.operands[0].span == h.operands[0].span
