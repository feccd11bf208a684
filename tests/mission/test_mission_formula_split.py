"""specification: {formula: ...} is split into its co-safe and safe conjuncts."""

from __future__ import annotations

import pytest

import ltlplan
from ltlplan.errors import MissionError
from ltlplan.logic.parser import parse

@pytest.fixture
def load(two_targets_mission):
    """``load(spec)``: the two-target mission with ``specification: spec``, loaded."""
    return lambda spec: ltlplan.load_mission(two_targets_mission("split", spec))


def test_formula_is_split_into_cosafe_and_safe(load):
    m = load('{formula: "F(pa & F pb) & G inside"}')
    s = m.specification
    assert s.cosafe == parse("F(pa & F pb)") and s.safe == parse("G inside")
    ref = load('{cosafe: "F(pa & F pb)", safe: "G inside"}')
    assert ltlplan.plan(m).stages and [st.goal for st in ltlplan.plan(m).stages] == \
        [st.goal for st in ltlplan.plan(ref).stages]


def test_several_conjuncts_of_each_kind_and_propositional_ones(load):
    s = load('{formula: "G inside & F pa & !pb & F pb & G(pa -> X inside)"}').specification
    assert s.cosafe == parse("F pa & !pb & F pb")
    assert s.safe == parse("G inside & G(pa -> X inside)")


def test_a_safe_only_formula_has_a_true_cosafe_part(load):
    s = load('{formula: "G inside"}').specification
    assert s.cosafe == parse("true") and s.safe == parse("G inside")


def test_a_conjunct_of_neither_class_is_refused_with_the_split(load):
    with pytest.raises(MissionError) as e:
        load('{formula: "F(pa & F pb) & G F inside"}')
    msg = str(e.value)
    assert "`G F inside` is neither co-safe nor safe" in msg
    assert "co-safe `F (pa & (F pb))`" in msg and e.value.key == "specification.formula"
    assert e.value.line == 13


def test_a_cosafe_formula_with_a_safe_conjunct_gets_the_split_as_a_hint(load):
    with pytest.raises(MissionError) as e:
        load('{cosafe: "F(pa & F pb) & G !inside"}')
    assert "G is a safety operator" in str(e.value)
    assert "splits into co-safe `F (pa & (F pb))`, safe `G !inside`" in e.value.hint
    assert "specification: {formula: ...}" in e.value.hint


@pytest.mark.parametrize("spec, what", [
    ('{formula: "F pa", cosafe: "F pb"}', "give one of `cosafe`"),
    ('{formula: "F pa", safe: "G inside"}', "`safe` goes with `cosafe`"),
    ('{safe: "G inside"}', "missing key `cosafe`"),
    ('{formula: "F nosuch"}', "`nosuch`"),
    ('{formula: "F (pa"}', "syntax error"),
])
def test_bad_specifications(load, spec, what):
    with pytest.raises(MissionError, match=what):
        load(spec)


HOA_SEQ = """HOA: v1
name: "F(pa & F pb)"
States: 3
Start: 0
AP: 2 "pa" "pb"
acc-name: Buchi
Acceptance: 1 Inf(0)
properties: trans-labels explicit-labels state-acc deterministic complete
--BODY--
State: 0
[!0] 0
[0 & !1] 1
[0 & 1] 2
State: 1
[!1] 1
[1] 2
State: 2 {0}
[t] 2
--END--
"""


def test_cosafe_hoa_plans_like_the_formula(load, tmp_path):
    (tmp_path / "seq.hoa").write_text(HOA_SEQ, encoding="utf-8")
    m = load('{cosafe_hoa: seq.hoa, safe: "G inside"}')
    ref = load('{cosafe: "F(pa & F pb)", safe: "G inside"}')
    assert m.specification.cosafe_automaton == ltlplan.translate("F(pa & F pb)")
    p, q = ltlplan.plan(m), ltlplan.plan(ref)
    assert p.cosafe == q.cosafe
    assert [(s.source, s.target, s.goal) for s in p.stages] == \
        [(s.source, s.target, s.goal) for s in q.stages]
    assert "HOA seq.hoa (3 states)" in m.specification.cosafe_text


@pytest.mark.parametrize("hoa, what", [
    (HOA_SEQ.replace('"pb"', '"nosuch"'), "nosuch are not predicates"),
    (HOA_SEQ.replace("[0 & 1] 2", "[0] 2"), r"not deterministic \(line 13, column 1\)"),
    (None, "cannot read the HOA file"),
])
def test_cosafe_hoa_errors(load, tmp_path, hoa, what):
    if hoa is not None:
        (tmp_path / "seq.hoa").write_text(hoa, encoding="utf-8")
    with pytest.raises(MissionError, match=what) as e:
        load('{cosafe_hoa: seq.hoa}')
    assert e.value.key == "specification.cosafe_hoa" and e.value.line == 13
