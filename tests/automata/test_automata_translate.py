"""ltlplan/automata/translate.py: known automaton sizes (docs/planning/automata.md), errors, the
state limit and the CLI."""

from __future__ import annotations

import json

import pytest

import ltlplan
from ltlplan.automata import Automaton, translate
from ltlplan.automata.families import (coverage, left_until, ordered, right_until, sequenced,
                                       strict, xchain)
from ltlplan.cli import main
from ltlplan.errors import AutomatonTooLargeError, FormulaClassError, LTLSyntaxError
from ltlplan.logic.parser import parse
from ltlplan.logic.syntax import Always, Atom, Eventually, Next, Not, Or, and_, or_


def no_recurrence(n):
    """Ordered visit plus 'p_i does not recur before p_(i+1)', written as a conjunction."""
    parts = [f"({ordered(n)})"]
    for i in range(1, n):
        # after the first p_i (and nothing later than p_i before or with it), p_i stays false
        # until p_(i+1)
        parts.append(f"(!p{i} U (p{i} & X(!p{i} U p{i + 1})))")
        # no p_j (j > i) before or together with the first p_i
        for j in range(i + 1, n + 1):
            parts.append(f"(!p{j} U (p{i} & !p{j}))")
    return " & ".join(parts)


@pytest.mark.parametrize("n", range(1, 7))
def test_size_table(n):
    # docs/planning/automata.md, rejecting sink counted when it exists
    assert translate(coverage(n)).num_states == 2 ** n
    assert translate(sequenced(n)).num_states == n + 1
    if n >= 2:
        assert translate(right_until(n)).num_states == n + 1
        assert translate(left_until(n)).num_states == 2 ** (n - 1) + 1
    else:  # the formula is the atom p1: initial, accepting sink, rejecting sink
        assert translate(right_until(1)).num_states == 3
        assert translate(left_until(1)).num_states == 3


def test_paper_example():
    a = translate("F p2 & (!p2 U p1)")
    assert a.num_states == 4
    assert a.accepts([{"p1"}, {"p2"}]) and a.accepts([{"p1", "p2"}])
    assert not a.accepts([{"p2"}]) and not a.accepts([{"p1"}])
    assert a.rejecting_sink is not None and a.rejecting_sink not in a.accepting


def test_good_prefixes_differ_from_ltlf():
    a = translate("F(!p & (X q | X !q))")
    assert a.num_states == 2
    assert a.accepts([set()])
    assert not a.accepts([{"p"}]) and not a.accepts([])


def test_safety_sizes():
    g = translate("G p", prefixes="bad")
    assert g.num_states == 2 and g.prefixes == "bad"
    assert g.accepts([{"p"}, set()]) and not g.accepts([{"p"}, {"p"}])
    h = translate("G(p -> X q)", prefixes="bad")
    assert h.num_states == 3
    assert h.accepts([{"p"}, set()]) and not h.accepts([{"p"}, {"q"}, set()])


def test_xchain_and_other_sizes():
    assert [translate(xchain(n)).num_states for n in range(1, 6)] == [2, 3, 5, 9, 17]
    assert [translate(ordered(n)).num_states for n in range(1, 5)] == [2, 4, 5, 6]


@pytest.mark.parametrize("n", range(1, 6))
def test_strict_ordering_is_ordered_visit_plus_no_recurrence(n):
    # the bench family is a nested chain; it must mean the documented conjunction
    assert translate(strict(n)) == translate(no_recurrence(n))


def test_atoms_ignored_and_missing():
    a = translate("F p & F q")
    assert a.atoms == ("p", "q")
    assert a.accepts([{"p", "zzz"}, ["q"]])
    assert a.step(0, ()) == 0


def test_numbering_independent_of_writing():
    assert translate("F a & F b & F c") == translate("F c & (F b & F a)")
    assert translate("F p10 & F p2").atoms == ("p10", "p2")


def test_formula_object_and_lazy_export():
    f = and_(Eventually(Atom("a")), Or((Atom("b"), Next(Atom("c")))))
    a = ltlplan.translate(f)
    assert isinstance(a, ltlplan.Automaton) and a.formula == f
    assert a.accepts([{"a", "b"}]) and a.accepts([{"a"}, {"c"}]) and not a.accepts([{"a"}, set()])


def test_class_errors_name_the_subformula():
    with pytest.raises(FormulaClassError) as e:
        translate("F p & G q")
    assert e.value.subformula == Always(Atom("q"))
    assert "G q" in str(e.value)
    with pytest.raises(FormulaClassError) as e:
        translate("G p & F q", prefixes="bad")
    assert e.value.subformula == Eventually(Atom("q"))
    with pytest.raises(FormulaClassError):
        translate("!(p U q)")  # = !p R !q
    with pytest.raises(FormulaClassError):
        translate("(F p) <-> q")  # needs both polarities of F
    with pytest.raises(ValueError, match="prefixes"):
        translate("F p", prefixes="ugly")


def test_syntax_error_from_string():
    with pytest.raises(LTLSyntaxError):
        translate("F (")


@pytest.mark.slow
def test_state_limit_fails_cleanly():
    with pytest.raises(AutomatonTooLargeError) as e:
        translate(coverage(30), max_states=1000)
    assert e.value.limit == 1000 and e.value.reached >= 1
    assert "1,000" in str(e.value)
    with pytest.raises(AutomatonTooLargeError) as e:
        translate(coverage(8), max_states=100)  # 256 states
    assert e.value.reached == 101 and e.value.limit == 100


def test_guards_and_helpers():
    a = translate("F p2 & (!p2 U p1)")
    assert a.initial == 0 and list(a.states) == [0, 1, 2, 3]
    sink = a.sink
    assert a.accepting == frozenset({sink}) and a.is_sink(sink)
    assert a.guard(sink, sink) == parse("true")
    rej = a.rejecting_sink
    assert a.guard(0, rej) == and_(Not(Atom("p1")), Atom("p2"))
    assert a.guard(rej, 0) == parse("false")
    assert a.guard(0, sink) == and_(Atom("p1"), Atom("p2"))
    assert a.label(0, sink) == "p1 & p2"
    assert a.num_edges == 8 and a.successors(0) == (0, 1, 2, 3)
    with pytest.raises(ValueError):
        a.step(7, set())


def test_guards_are_small():
    # p | q to the sink: one edge with a two-cube guard, not four minterms
    a = translate("F(p | q)")
    assert a.guard(0, 1) in (or_(Atom("p"), Atom("q")), or_(Atom("q"), Atom("p")))
    assert a.label(0, 0) == "!p & !q"


def test_empty_and_trivial_languages():
    assert translate("false").num_states == 1 and translate("false").accepting == frozenset()
    t = translate("true")
    assert t.num_states == 1 and t.accepts([])
    assert translate("F(p & !p)").num_states == 1


def test_json_roundtrip_and_networkx():
    a = translate("F p2 & (!p2 U p1)")
    b = Automaton.from_json(a.to_json())
    assert b == a and b.formula == a.formula
    data = json.loads(a.to_json())
    assert data["num_states"] == 4 and data["initial"] == 0
    g = a.to_networkx()
    assert g.graph["initial"] == 0 and g.graph["atoms"] == ("p1", "p2")
    assert {q for q, d in g.nodes(data=True) if d["accepting"]} == set(a.accepting)
    assert g.edges[0, a.sink]["guard"] == a.guard(0, a.sink)
    assert g.edges[0, a.sink]["label"] == "p1 & p2"
    assert g.number_of_edges() == a.num_edges
    dot = a.to_dot()
    assert dot.startswith("digraph") and "doublecircle" in dot


def test_cli(capsys):
    assert main(["translate", "F p2 & (!p2 U p1)"]) == 0
    out = capsys.readouterr().out
    assert "4 states" in out and "rejecting sink 1 counted" in out
    assert main(["translate", "G p", "--safe", "--format", "hoa"]) == 0
    assert "Acceptance: 0 t" in capsys.readouterr().out
    assert main(["translate", "F p", "--format", "json"]) == 0
    assert json.loads(capsys.readouterr().out)["num_states"] == 2
    assert main(["translate", "F p", "--format", "dot"]) == 0
    assert "digraph" in capsys.readouterr().out
    assert main(["translate", "G p"]) == 2
    err = capsys.readouterr().err
    assert "co-safe" in err and "add --safe" in err
    assert main(["translate", "F p", "--safe"]) == 2
    assert "drop --safe" in capsys.readouterr().err
    assert main(["translate", "G F p"]) == 2     # neither class: the Büchi automaton is the way
    assert "hint: the formula is neither co-safe nor safe: add --buchi" in capsys.readouterr().err
    assert main(["translate", "F ("]) == 2
    assert main(["translate", coverage(10), "--max-states", "50"]) == 2
    err = capsys.readouterr().err
    assert "ltlplan: error:" in err and "Traceback" not in err


def test_letters_must_be_sets_not_strings():
    a = translate("F p1")
    with pytest.raises(TypeError):
        a.step(0, "p1")
    with pytest.raises(TypeError):
        a.accepts(["p1"])
    assert a.accepts([("p1",)])


@pytest.mark.slow
def test_many_atoms_small_automata():
    big_and = " & ".join(f"p{i}" for i in range(1, 25))
    big_or = " | ".join(f"q{i}" for i in range(1, 25))
    a = translate(f"F({big_and})")
    assert a.num_states == 2 and len(a.atoms) == 24
    assert a.accepts([{f"p{i}" for i in range(1, 25)}])
    assert not a.accepts([{f"p{i}" for i in range(1, 24)}])
    b = translate(f"({big_or}) U r")
    assert b.num_states == 3
    assert b.accepts([{"q17"}, {"q3"}, {"r"}]) and not b.accepts([{"q17"}, set(), {"r"}])
    assert len(b.to_hoa().splitlines()) < 40  # guards stay small: one cube per literal
    # the strict-ordering family of the benchmark at 64 atoms
    assert translate(strict(64)).num_states == 66


@pytest.mark.slow
def test_a_sequenced_visit_of_1000_waypoints_translates():
    # F(p1 & F(p2 & ... F p1000)): depth 1,999; bench/translate.py has the timing
    a = translate(sequenced(1000))
    assert a.num_states == 1001 and len(a.atoms) == 1000
    word = [{f"p{i}"} for i in range(1, 1001)]
    assert a.accepts(word)
    assert not a.accepts(word[:-1]) and not a.accepts(word[:500] + word[501:])
    assert a.run(word[:500]) != a.run(word[:499])
