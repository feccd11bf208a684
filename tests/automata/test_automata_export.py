"""Exports: a small HOA v1 reader parses every family back to an equivalent automaton;
JSON round trips; networkx and DOT carry what they document."""

from __future__ import annotations

import json
import re
from itertools import combinations

import pytest

from ltlplan.automata import Automaton, translate
from ltlplan.automata.families import (left_until as _left, ordered as _ordered,
                                       right_until as _right, sequenced as _sequenced,
                                       strict as _strict, xchain as _xchain)

GOOD = ([(" & ".join(f"F p{i}" for i in range(1, n + 1))) for n in range(1, 5)]
        + [_sequenced(n) for n in range(1, 5)] + [_right(n) for n in range(2, 5)]
        + [_left(n) for n in range(2, 5)] + [_xchain(n) for n in range(1, 5)]
        + [_ordered(n) for n in range(1, 5)] + [_strict(n) for n in range(1, 5)]
        + ["F p2 & (!p2 U p1)", "F(!p & (X q | X !q))", "true", "false", "F(p & !p)"])
BAD = ["G p", "G(p -> X q)", "G !d & G(a -> X(b W c))", "p W q", "false", "true"]


# ------------------------------------------------------------------------------------------
# a small HOA v1 reader (enough for deterministic, state-based, explicitly labelled automata)
# ------------------------------------------------------------------------------------------
class Hoa:
    def __init__(self, text: str):
        head, body = text.split("--BODY--\n")
        assert text.startswith("HOA: v1\n") and body.rstrip().endswith("--END--")
        self.headers = {}
        for line in head.strip().splitlines():
            key, _, value = line.partition(": ")
            assert key not in self.headers, f"repeated header {key}"
            self.headers[key] = value
        self.n = int(self.headers["States"])
        self.start = int(self.headers["Start"]) if "Start" in self.headers else None
        ap = re.findall(r'"((?:[^"\\]|\\.)*)"', self.headers["AP"])
        assert int(self.headers["AP"].split()[0]) == len(ap)
        self.ap = ap
        self.acc, self.names, self.edges = set(), {}, {}
        cur = None
        for line in body.strip().splitlines()[:-1]:
            if line.startswith("State: "):
                m = re.fullmatch(r'State: (\d+)(?: "([^"]*)")?(?: \{(\d+(?: \d+)*)\})?', line)
                assert m, line
                cur = int(m.group(1))
                assert 0 <= cur < self.n and cur not in self.edges
                self.names[cur] = m.group(2)
                if m.group(3) is not None:
                    assert m.group(3) == "0"
                    self.acc.add(cur)
                self.edges[cur] = []
            else:
                m = re.fullmatch(r"\[([^\]]*)\] (\d+)", line)
                assert m and cur is not None, line
                dst = int(m.group(2))
                assert 0 <= dst < self.n
                self.edges[cur].append((_Label(m.group(1)).parse(), dst))
        assert sorted(self.edges) == list(range(self.n))

    def step(self, q: int, letter) -> int | None:
        vals = [a in letter for a in self.ap]
        hits = [d for lab, d in self.edges[q] if lab(vals)]
        assert len(hits) <= 1, "not deterministic"
        return hits[0] if hits else None


class _Label:
    """Recursive descent for HOA label expressions: t, f, ints, !, &, |, parentheses."""

    def __init__(self, text: str):
        self.toks = re.findall(r"\d+|[tf!&|()]", text)
        assert "".join(self.toks) == text.replace(" ", ""), text
        self.i = 0

    def parse(self):
        e = self._or()
        assert self.i == len(self.toks)
        return e

    def _peek(self):
        return self.toks[self.i] if self.i < len(self.toks) else None

    def _or(self):
        parts = [self._and()]
        while self._peek() == "|":
            self.i += 1
            parts.append(self._and())
        return lambda v: any(p(v) for p in parts)

    def _and(self):
        parts = [self._not()]
        while self._peek() == "&":
            self.i += 1
            parts.append(self._not())
        return lambda v: all(p(v) for p in parts)

    def _not(self):
        if self._peek() == "!":
            self.i += 1
            inner = self._not()
            return lambda v: not inner(v)
        tok = self.toks[self.i]
        self.i += 1
        if tok == "(":
            e = self._or()
            assert self.toks[self.i] == ")"
            self.i += 1
            return e
        if tok == "t":
            return lambda v: True
        if tok == "f":
            return lambda v: False
        k = int(tok)
        return lambda v: v[k]


def letters(atoms):
    return [frozenset(c) for k in range(len(atoms) + 1) for c in combinations(atoms, k)]


@pytest.mark.parametrize("text", GOOD)
def test_hoa_good_prefixes_roundtrip(text):
    a = translate(text)
    h = Hoa(a.to_hoa())
    assert h.headers["Acceptance"] == "1 Inf(0)" and h.headers["acc-name"] == "Buchi"
    assert "terminal" in h.headers["properties"] and "complete" in h.headers["properties"]
    assert h.n == a.num_states and h.start == 0 and tuple(h.ap) == a.atoms
    mapping = {i: int(name[1:]) for i, name in h.names.items()}
    assert sorted(mapping.values()) == list(a.states)
    assert {mapping[i] for i in h.acc} == set(a.accepting)
    for i in range(h.n):
        for x in letters(a.atoms):
            j = h.step(i, x)
            assert j is not None, "complete"
            assert mapping[j] == a.step(mapping[i], x)
    # the accepting mark sits on a sink only (terminal acceptance)
    for i in h.acc:
        assert all(d == i for _, d in h.edges[i])


@pytest.mark.parametrize("text", BAD)
def test_hoa_monitor_roundtrip(text):
    a = translate(text, prefixes="bad")
    h = Hoa(a.to_hoa())
    assert h.headers["Acceptance"] == "0 t"
    keep = [q for q in a.states if q not in a.accepting]
    assert h.n == len(keep)
    mapping = {i: int(name[1:]) for i, name in h.names.items()}
    assert sorted(mapping.values()) == keep
    if keep:
        assert h.start is not None and mapping[h.start] == 0
    for i in range(h.n):
        for x in letters(a.atoms):
            j = h.step(i, x)
            s = a.step(mapping[i], x)
            if j is None:
                assert s in a.accepting  # a missing edge is a bad prefix
            else:
                assert mapping[j] == s and s not in a.accepting


@pytest.mark.parametrize("text", GOOD[:12] + ["F(\"x > 3\" & F(p | q))"])
def test_json_roundtrip(text):
    a = translate(text)
    b = Automaton.from_json(a.to_json())
    assert b == a
    assert all(a.step(q, x) == b.step(q, x) for q in a.states for x in letters(a.atoms))


def test_json_bad_prefixes_and_rejects_garbage():
    a = translate("G(p -> X q)", prefixes="bad")
    assert Automaton.from_json(a.to_json(indent=2)) == a
    with pytest.raises(ValueError):
        Automaton.from_json('{"format": "something else"}')


def test_networkx_and_dot_quote_odd_atoms():
    a = translate('F "x > 3"')
    g = a.to_networkx()
    assert g.edges[0, 1]["label"] == '"x > 3"'
    assert g.graph["atoms"] == ("x > 3",)
    assert '"x > 3"' in a.to_hoa()
    assert "digraph" in a.to_dot()


@pytest.mark.parametrize("text", ["F p1 & F p2 & F p10 & (p3 U \"x > 3\")",
                                  "F(p1 & X(p2 | \"é \\\\\\\" q\")) & F p11"])
def test_streamed_writers_equal_the_documents(text):
    import json as _json

    from ltlplan.cli.translate import format_text, iter_text

    a = translate(text)
    assert _json.loads("\n".join(a.iter_json())) == a.to_dict() == _json.loads(a.to_json())
    assert Automaton.from_json("\n".join(a.iter_json())) == a
    assert "\n".join(a.iter_hoa()) + "\n" == a.to_hoa()
    assert "\n".join(iter_text(a)) == format_text(a)
    dot = a.to_dot()
    for q, s, g in a.edges():
        assert a.label(q, s) in (g_text := _json.loads(
            next(line for line in dot.splitlines() if line.startswith(f"  {q} -> {s} "))
            .split("label=", 1)[1][:-2])) and g_text == a.label(q, s)
    # every edge's guard is the set of letters that lead there
    letters = [frozenset(x for i, x in enumerate(a.atoms) if k >> i & 1)
               for k in range(2 ** len(a.atoms))]
    from ltlplan.logic.semantics import holds_ltlf
    for q in a.states:
        for s in a.successors(q):
            g = a.guard(q, s)
            for letter in letters:
                assert holds_ltlf(g, [letter]) == (a.step(q, letter) == s)


@pytest.mark.parametrize("text", ["F (a & b) & F(c | d)", "(a | b) U (c & !d)",
                                  "F p1 & F p2 & F p10 & (p3 U \"x > 3\")", "F(p1 & X(p2 | \"a b\"))"])
def test_streamed_guards_are_the_edge_covers(text):
    """The writers build single-path guards while walking the diagram and merge the others:
    every format's guard of every edge is the text of the edge's cover, computed per edge."""
    import json as _json

    from ltlplan.cli.translate import iter_text

    a = translate(text)  # the first two have targets reached by several paths (merged covers)
    tl, hl = a._literals("text"), a._literals("hoa")
    want = {(q, s): cubes for q in a.states for s, cubes in a._compute_edges(q)}
    # json: guard text and cubes
    doc = _json.loads("\n".join(a.iter_json()))
    got = {(st["id"], e["to"]): e for st in doc["states"] for e in st["edges"]}
    assert set(got) == set(want)
    for (q, s), cubes in want.items():
        assert got[q, s]["guard"] == a._text_of(cubes, tl) == a.label(q, s)
        assert got[q, s]["cubes"] == [[a._literals("json")[c] for c in cube] for cube in cubes]
    # hoa: "[guard] target" lines under each state
    hoa_edges, q = {}, None
    for line in "\n".join(a.iter_hoa()).splitlines():
        if line.startswith("State: "):
            q = int(line.split()[1])
        elif line.startswith("[") and q is not None:
            guard, target = line[1:].rsplit("] ", 1)
            hoa_edges[q, int(target)] = guard
    assert hoa_edges == {k: a._hoa_of(c, hl) for k, c in want.items()}
    # text table: "-> s [guard]" after each state number
    rows = list(iter_text(a))
    for q in a.states:
        row = next(r for r in rows if r.split(" ", 1)[0] == str(q) and "->" in r)
        edges = dict((int(t), g) for t, g in re.findall(r"-> (\d+) \[(.*?)\](?=   ->|$)", row))
        assert edges == {s: a._text_of(c, tl) for (p, s), c in want.items() if p == q}


def _mutated(doc: dict, **changes) -> str:
    return json.dumps({**doc, **changes})


def test_from_json_refuses_what_is_not_an_automaton_document_by_field():
    # main: from_json("garbage") raised JSONDecodeError, and "initial": 99 was accepted silently
    from ltlplan.errors import InvalidArgumentError

    a = translate("F a & (b U c)")
    doc = json.loads(a.to_json())
    state0 = doc["states"][0]
    bad_edge = {**state0, "edges": [{**state0["edges"][0], "to": 99}]}
    bad_lit = {**state0, "edges": [{**state0["edges"][0], "cubes": [["nosuch"]]}]}
    cases = [
        ("garbage", "not JSON (line 1, column 1)"),
        ('{"format": "ltlplan-automaton"', "not JSON (line 1, column 31)"),
        (_mutated(doc, initial=99), '"initial" is 99'),
        (_mutated(doc, num_states=10**12), '"num_states" is 1000000000000'),
        (_mutated(doc, num_states=2), 'not a list of the 2 states'),
        (_mutated(doc, prefixes="ugly"), '"prefixes" is \'ugly\''),
        (_mutated(doc, version=7), "version 7"),
        (_mutated(doc, atoms=["a", "a"]), "distinct names"),
        (_mutated(doc, states=[bad_edge] + doc["states"][1:]), "state 0: an edge to 99, not a state (0..4)"),
        (_mutated(doc, states=[bad_lit] + doc["states"][1:]), "the literal 'nosuch', not over the atoms"),
    ]
    for text, words in cases:
        with pytest.raises(InvalidArgumentError, match=re.escape(words)):
            Automaton.from_json(text)
    assert Automaton.from_json(a.to_json()) == a
