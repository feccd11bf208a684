"""``ltlplan translate``: --buchi, -F FILE / - (several automata in one stream, as Spot's tools
write them), errors with the file and line."""

from __future__ import annotations

import io
import sys

import pytest

from ltlplan.automata import BuchiAutomaton, translate, translate_buchi
from ltlplan.cli import main


def _hoa_documents(text: str) -> list[str]:
    docs = [d for d in text.split("--END--") if d.strip()]
    return [d.strip() + "\n--END--\n" for d in docs]


def test_buchi_hoa_of_any_formula_reads_back(capsys):
    assert main(["translate", "G F a & G F b", "--buchi", "--format", "hoa"]) == 0
    out = capsys.readouterr().out
    assert "acc-name: Buchi" in out and "Acceptance: 1 Inf(0)" in out
    a = BuchiAutomaton.from_hoa(out)
    ref = translate_buchi("G F a & G F b")
    assert a.num_states == ref.num_states == 3
    for prefix, loop, want in [([], [{"a"}, {"b"}], True), ([], [{"a"}], False), ([{"a", "b"}], [set()], False)]:
        assert a.accepts_lasso(prefix, loop) is want
    # transition-based generalized: one state, two sets
    assert main(["translate", "G F a & G F b", "--buchi", "--tgba", "--format", "hoa"]) == 0
    out = capsys.readouterr().out
    assert "acc-name: generalized-Buchi 2" in out and "States: 1" in out


def test_formula_file_gives_one_automaton_per_line_in_one_stream(tmp_path, capsys):
    f = tmp_path / "formulas.ltl"
    f.write_text("# patterns\nG F a\n\nF p & X q\nG (a -> F b)\n")
    assert main(["translate", "-F", str(f), "--buchi", "--format", "hoa"]) == 0
    docs = _hoa_documents(capsys.readouterr().out)
    assert len(docs) == 3 and all(d.startswith("HOA: v1") for d in docs)
    names = [BuchiAutomaton.from_hoa(d).num_states for d in docs]
    assert names == [translate_buchi(x).num_states for x in ("G F a", "F p & X q", "G (a -> F b)")]
    # without --buchi: the DFAs (co-safe formulas only)
    f.write_text("F a\nF (a & F b)\n")
    assert main(["translate", "-F", str(f), "--format", "hoa"]) == 0
    docs = _hoa_documents(capsys.readouterr().out)
    assert [d.count("State:") for d in docs] == [translate("F a").num_states, translate("F (a & F b)").num_states]


def test_standard_input_and_errors_name_the_line(monkeypatch, capsys):
    monkeypatch.setattr(sys, "stdin", io.StringIO("F p\nG (a U\n"))
    assert main(["translate", "-F", "-"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # every formula parses before anything is written
    assert "<stdin>: missing right operand for `U`" in captured.err and "(line 2, column 7)" in captured.err
    monkeypatch.setattr(sys, "stdin", io.StringIO("F p\nF q\n"))
    assert main(["translate", "-F", "-", "--summary"]) == 0
    assert capsys.readouterr().out.count("good prefixes of") == 2


@pytest.mark.parametrize("argv, words", [
    (["translate"], "no formula"),
    (["translate", "G F a"], "add --buchi for a Büchi automaton"),
    (["translate", "G F a", "--buchi", "--safe"], "--safe and --buchi cannot be used together"),
    (["translate", "G F a", "--tgba"], "--tgba goes with --buchi"),
    (["translate", "G F a", "--buchi", "--format", "json"], "--format json writes one DFA"),
    (["translate", "-F", "/dev/zero"], "not a regular file"),
])
def test_bad_uses_are_exit_2_with_the_reason(argv, words, capsys):
    assert main(argv) == 2
    assert words in capsys.readouterr().err
