"""The automaton figure: Graphviz's dot when it is on PATH, else the built-in layout."""

from __future__ import annotations

import pytest

import os
import stat
import sys

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from ltlplan.automata import translate  # noqa: E402
from ltlplan.automata.families import coverage  # noqa: E402
from ltlplan.report import automaton_plot  # noqa: E402


@pytest.fixture
def fake_dot(tmp_path, monkeypatch):
    """A `dot` on PATH that records its input and answers with a small PNG."""
    png = tmp_path / "answer.png"
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1])
    fig.savefig(png, dpi=20)
    plt.close(fig)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    script = bin_dir / "dot"
    script.write_text(f"#!{sys.executable}\nimport sys, shutil\n"
                      f"open({str(tmp_path / 'input.dot')!r}, 'w').write(sys.stdin.read())\n"
                      f"sys.stdout.buffer.write(open({str(png)!r}, 'rb').read())\n")
    script.chmod(script.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
    return tmp_path / "input.dot"


def test_graphviz_draws_when_dot_is_on_path(fake_dot):
    a = translate("F p2 & (!p2 U p1)")
    fig, ax = plt.subplots()
    automaton_plot.draw_automaton(ax, a, [(0, 2), (2, 3)], {(0, 2), (2, 3)}, "title")
    dot = fake_dot.read_text()
    assert dot.startswith("digraph automaton") and "doublecircle" in dot
    assert '0 -> 2 [label="p1 & !p2  [1]", color="#d62728"' in dot
    assert ax.get_images() and "Graphviz" in ax.get_title()
    plt.close(fig)


def test_a_failing_dot_falls_back_to_the_builtin_layout(tmp_path, monkeypatch, caplog):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    script = bin_dir / "dot"
    script.write_text("#!/bin/sh\nexit 1\n")
    script.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
    fig, ax = plt.subplots()
    import logging

    with caplog.at_level(logging.INFO, logger="ltlplan.report"):
        automaton_plot.draw_automaton(ax, translate("F p"), [], set(), "title")
    assert not ax.get_images() and ax.patches  # arrows of the built-in layout
    assert any("dot failed" in r.getMessage() for r in caplog.records)
    plt.close(fig)


@pytest.mark.slow
def test_builtin_layout_of_16_states_labels_only_the_highlighted_edges(monkeypatch):
    monkeypatch.setenv("PATH", "")  # no Graphviz
    a = translate(coverage(4))
    assert a.num_states == 16
    fig, ax = plt.subplots()
    automaton_plot.draw_automaton(ax, a, [(0, 1)], {(0, 1), (1, 5)}, "coverage 4")
    texts = [t.get_text() for t in ax.texts]
    labelled = [t for t in texts if "&" in t or t.startswith("p") or t.startswith("!")]
    assert len(labelled) == 2 and any(t.endswith("[1]") for t in labelled)
    assert sorted(int(t) for t in texts if t.isdigit()) == list(range(16))
    assert "81 edges" in ax.get_title()
    plt.close(fig)


def test_builtin_layout_of_a_small_automaton_labels_every_edge(monkeypatch):
    monkeypatch.setenv("PATH", "")
    a = translate("F p2 & (!p2 U p1)")
    fig, ax = plt.subplots()
    automaton_plot.draw_automaton(ax, a, [], set(), "small")
    assert sum(1 for t in ax.texts if t.get_text() and t.get_text() not in {str(q) for q in a.states}) == a.num_edges
    plt.close(fig)
