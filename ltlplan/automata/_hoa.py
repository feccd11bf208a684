"""Read deterministic automata in the Hanoi Omega-Automata format (HOA v1).

What Spot (``ltl2tgba -D``, ``autfilt -D``) and Owl write for deterministic
automata is accepted: state- or transition-based acceptance marks, explicit
labels (``[0 & !1]``), implicit labels (one unlabelled edge per letter, the
letters counted in binary with AP 0 as the least significant bit), state labels
(every edge of the state has the state's label), aliases (``Alias: @a 0 & 1``),
comments (``/* ... */``), any Emerson-Lei acceptance condition over ``Inf``,
``Fin``, ``t``, ``f``, ``&``, ``|`` (Büchi, co-Büchi, generalised Büchi, Rabin,
Streett, parity...) including negated sets (``Inf(!0)``: infinitely many transitions
*outside* set 0; ``Fin(!0)``: finitely many), missing edges (an implicit rejecting sink) and headers we
do not use (``tool:``, ``acc-name:``, ``properties:`` ...).  Refused with a
:class:`~ltlplan.errors.HOAError` naming the line and column: several initial
states, alternation (``&`` between targets or initial states), two edges of one
state on the same letter (not deterministic), undeclared states, APs, aliases or
acceptance sets.

From the omega-automaton the DFA of its **good prefixes** is built (a finite word
is good when every infinite continuation is accepted): a state is accepting when
its language is everything, i.e. when no rejecting cycle and no missing edge can
be reached from it.  For each clause of the acceptance condition in conjunctive
normal form (``Inf(a) | Fin(c) | ...``) a rejecting cycle avoids the clause's
``Inf`` sets and visits all its ``Fin`` sets; it exists exactly when a strongly
connected component of the graph without the ``Inf`` edges contains an edge of
every ``Fin`` set (one cycle in a component can use all of its edges).  A negated
set ``!k`` is the complement of set ``k`` among the transitions (state marks moved
to the state's outgoing transitions first, as the specification defines it): it is
read as one more set, holding every transition that is not in ``k``.  The
**bad prefixes** (``prefixes="bad"``: no continuation is accepted) use the dual
test on the disjunctive normal form.
"""

from __future__ import annotations

import re
from typing import Any

from ..errors import HOAError
from ._minimize import natural_key
from .bdd import BDD
from .graphs import sccs

__all__ = ["read_hoa", "MAX_STATES", "MAX_LABEL_DEPTH"]

#: most states a deterministic HOA automaton may declare or use (checked before anything is
#: allocated for them)
MAX_STATES = 100_000

#: deepest nesting of ``!`` and parentheses in a label
MAX_LABEL_DEPTH = 200

_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<comment>/\*)
  | (?P<header>[A-Za-z_][A-Za-z0-9_-]*:)
  | (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<int>\d+)
  | (?P<marker>--BODY--|--END--|--ABORT--)
  | (?P<alias>@[A-Za-z0-9_-]+)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_-]*)
  | (?P<punct>[\[\]{}()!&|])
""", re.VERBOSE)


class _Tok:
    __slots__ = ("kind", "text", "line", "col")

    def __init__(self, kind: str, text: str, line: int, col: int) -> None:
        self.kind, self.text, self.line, self.col = kind, text, line, col

    def __repr__(self) -> str:  # pragma: no cover - debugging aid
        return f"{self.kind}:{self.text}@{self.line}:{self.col}"


def _tokens(text: str) -> list[_Tok]:
    out: list[_Tok] = []
    pos, line, line_start = 0, 1, 0
    n = len(text)
    while pos < n:
        m = _TOKEN.match(text, pos)
        if m is None:
            raise HOAError(f"unexpected character {text[pos]!r}", line=line,
                           column=pos - line_start + 1)
        kind = m.lastgroup or ""
        if kind == "comment":  # comments nest
            depth, i = 1, m.end()
            while depth and i < n:
                if text.startswith("/*", i):
                    depth, i = depth + 1, i + 2
                elif text.startswith("*/", i):
                    depth, i = depth - 1, i + 2
                else:
                    i += 1
            if depth:
                raise HOAError("unterminated comment `/*`", line=line,
                               column=pos - line_start + 1)
            end = i
        else:
            end = m.end()
            if kind != "ws":
                out.append(_Tok(kind, m.group(), line, pos - line_start + 1))
        chunk = text[pos:end]
        k = chunk.count("\n")
        if k:
            line += k
            line_start = pos + chunk.rfind("\n") + 1
        pos = end
    out.append(_Tok("eof", "", line, pos - line_start + 1))
    return out


def _unquote(s: str) -> str:
    return re.sub(r"\\(.)", r"\1", s[1:-1])


class _Parser:
    """``deterministic=False`` (Büchi automata): several ``Start:`` lines and overlapping
    edges are allowed; ``max_states``: more states (declared, or numbered) is an error
    raised before anything is allocated for them."""

    def __init__(self, text: str, *, deterministic: bool = True,
                 max_states: int | None = None) -> None:
        self.deterministic = deterministic
        self.max_states = max_states
        self.toks = _tokens(text)
        self.i = 0
        self.bdd = BDD()
        self.aps: list[str] = []
        self.level_of_ap: list[int] = []
        self.aliases: dict[str, Any] = {}
        self.num_sets = 0

    # -- helpers
    def check_count(self, n: int, tok: _Tok) -> None:
        if self.max_states is not None and n > self.max_states:
            raise self.fail(f"{n:,} states exceed the limit of {self.max_states:,} "
                            f"(max_states)", tok)

    @property
    def tok(self) -> _Tok:
        return self.toks[self.i]

    def fail(self, msg: str, tok: _Tok | None = None) -> HOAError:
        tok = tok or self.tok
        return HOAError(msg, line=tok.line, column=tok.col)

    def take(self, kind: str, text: str | None = None) -> _Tok:
        tok = self.tok
        if tok.kind != kind or (text is not None and tok.text != text):
            want = repr(text) if text is not None else kind
            got = repr(tok.text) if tok.text else "end of input"
            raise self.fail(f"expected {want}, found {got}")
        self.i += 1
        return tok

    def int_(self, what: str) -> int:
        tok = self.tok
        if tok.kind != "int":
            raise self.fail(f"expected {what} (an integer), found {tok.text!r}")
        self.i += 1
        return int(tok.text)

    # -- labels
    def label(self, depth: int = 0) -> int:
        if depth > MAX_LABEL_DEPTH:
            raise self.fail(f"label nested too deeply (more than {MAX_LABEL_DEPTH} levels of ! and ())")
        b = self.bdd
        r = self.conj(depth)
        while self.tok.kind == "punct" and self.tok.text == "|":
            self.i += 1
            r = b.or_(r, self.conj(depth))
        return r

    def conj(self, depth: int) -> int:
        b = self.bdd
        r = self.lit(depth)
        while self.tok.kind == "punct" and self.tok.text == "&":
            self.i += 1
            r = b.and_(r, self.lit(depth))
        return r

    def lit(self, depth: int) -> int:
        tok = self.tok
        b = self.bdd
        if depth > MAX_LABEL_DEPTH:
            raise self.fail(f"label nested too deeply (more than {MAX_LABEL_DEPTH} levels of ! and ())")
        if tok.kind == "punct" and tok.text == "!":
            self.i += 1
            return b.not_(self.lit(depth + 1))
        if tok.kind == "punct" and tok.text == "(":
            self.i += 1
            r = self.label(depth + 1)
            self.take("punct", ")")
            return r
        if tok.kind == "ident" and tok.text in ("t", "f"):
            self.i += 1
            return 1 if tok.text == "t" else 0
        if tok.kind == "int":
            self.i += 1
            k = int(tok.text)
            if k >= len(self.aps):
                raise self.fail(f"AP {k} is not declared (AP: declares {len(self.aps)})", tok)
            return b.var_node(self.level_of_ap[k])
        if tok.kind == "alias":
            self.i += 1
            if tok.text not in self.aliases:
                raise self.fail(f"alias {tok.text} is not declared", tok)
            return self.aliases[tok.text]
        raise self.fail(f"expected a label (t, f, an AP number, @alias, !, (), found "
                        f"{tok.text or 'end of input'!r}")

    # -- acceptance condition: a formula tree (op, children) / ("Inf"|"Fin", set) / ("t"|"f",)
    def acc(self) -> tuple:
        parts = [self.acc_conj()]
        while self.tok.kind == "punct" and self.tok.text == "|":
            self.i += 1
            parts.append(self.acc_conj())
        return parts[0] if len(parts) == 1 else ("|", parts)

    def acc_conj(self) -> tuple:
        parts = [self.acc_atom()]
        while self.tok.kind == "punct" and self.tok.text == "&":
            self.i += 1
            parts.append(self.acc_atom())
        return parts[0] if len(parts) == 1 else ("&", parts)

    def acc_atom(self) -> tuple:
        tok = self.tok
        if tok.kind == "punct" and tok.text == "(":
            self.i += 1
            r = self.acc()
            self.take("punct", ")")
            return r
        if tok.kind == "ident" and tok.text in ("t", "f"):
            self.i += 1
            return (tok.text,)
        if tok.kind == "ident" and tok.text in ("Inf", "Fin"):
            self.i += 1
            self.take("punct", "(")
            negated = self.tok.kind == "punct" and self.tok.text == "!"
            if negated:
                self.i += 1
            k = self.int_("an acceptance set")
            if k >= self.num_sets:
                raise self.fail(f"acceptance set {k} is not declared (Acceptance: declares "
                                f"{self.num_sets})")
            self.take("punct", ")")
            return (tok.text, ~k if negated else k)  # ~k: the complement of set k
        raise self.fail(f"expected Inf(..), Fin(..), t, f or ( in the acceptance condition, found "
                        f"{tok.text or 'end of input'!r}")

    def marks(self) -> frozenset[int]:
        if not (self.tok.kind == "punct" and self.tok.text == "{"):
            return frozenset()
        self.i += 1
        out = set()
        while not (self.tok.kind == "punct" and self.tok.text == "}"):
            tok = self.tok
            k = self.int_("an acceptance set")
            if k >= self.num_sets:
                raise self.fail(f"acceptance set {k} is not declared (Acceptance: declares "
                                f"{self.num_sets})", tok)
            out.add(k)
        self.i += 1
        return frozenset(out)

    # -- the document
    def parse(self) -> dict:
        first = self.take("header", "HOA:")
        version = self.take("ident")
        if version.text != "v1":
            raise self.fail(f"HOA version {version.text!r} is not supported (v1 is)", version)
        del first
        n_states: int | None = None
        start: list[int] = []
        acceptance: tuple | None = None
        acceptance_at = None
        properties: set[str] = set()
        name = None
        aps_done = False
        while self.tok.kind == "header":
            h = self.tok
            self.i += 1
            if h.text == "States:":
                n_tok = self.tok
                n_states = self.int_("the number of states")
                self.check_count(n_states, n_tok)
            elif h.text == "Start:":
                start.append(self.int_("the initial state"))
                if self.tok.kind == "punct" and self.tok.text == "&":
                    raise self.fail("alternating automata (Start: with &) are not supported")
                if len(start) > 1 and self.deterministic:
                    raise self.fail("several initial states: the automaton is not deterministic",
                                    h)
            elif h.text == "AP:":
                if aps_done:
                    raise self.fail("AP: given twice", h)
                aps_done = True
                k = self.int_("the number of atomic propositions")
                while self.tok.kind == "string":
                    ap_tok = self.take("string")
                    ap = _unquote(ap_tok.text)
                    bad = next((c for c in ap if ord(c) < 32 or ord(c) == 127), None)
                    if bad is not None:
                        raise self.fail(f"AP name {ap!r} holds the control character {bad!r}", ap_tok)
                    self.aps.append(ap)
                if len(self.aps) != k:
                    raise self.fail(f"AP: declares {k} propositions but names {len(self.aps)}", h)
                if len(set(self.aps)) != k:
                    raise self.fail("AP: names a proposition twice", h)
                order = sorted(range(k), key=lambda i: natural_key(self.aps[i]))
                self.level_of_ap = [0] * k
                for level, i in enumerate(order):
                    self.level_of_ap[i] = level
            elif h.text == "Alias:":
                a = self.take("alias")
                self.aliases[a.text] = self.label()
            elif h.text == "Acceptance:":
                acceptance_at = (h.line, h.col)
                self.num_sets = self.int_("the number of acceptance sets")
                acceptance = self.acc()
            elif h.text == "name:":
                name = _unquote(self.take("string").text)
            else:  # tool:, acc-name:, properties:, controllable-AP:, ... : skipped
                while self.tok.kind not in ("header", "marker", "eof"):
                    if h.text == "properties:":
                        properties.add(self.tok.text)
                    self.i += 1
        if self.tok.kind == "marker" and self.tok.text != "--BODY--" or self.tok.kind != "marker":
            raise self.fail(f"expected a header or --BODY--, found {self.tok.text or 'end of input'!r}")
        self.i += 1
        if acceptance is None:
            raise self.fail("the header has no Acceptance: line")
        states: dict[int, dict] = {}
        b = self.bdd
        while self.tok.kind == "header" and self.tok.text == "State:":
            h = self.tok
            self.i += 1
            state_label = None
            if self.tok.kind == "punct" and self.tok.text == "[":
                self.i += 1
                state_label = self.label()
                self.take("punct", "]")
            q_tok = self.tok
            q = self.int_("a state number")
            self.check_count(q + 1, q_tok)
            if n_states is not None and q >= n_states:
                raise self.fail(f"state {q} is out of range (States: {n_states})", q_tok)
            if q in states:
                raise self.fail(f"state {q} is defined twice", q_tok)
            if self.tok.kind == "string":
                self.i += 1
            state_marks = self.marks()
            edges: list[tuple[int, int, frozenset[int]]] = []
            implicit = 0
            covered = 0
            while not (self.tok.kind in ("header", "marker", "eof")):
                e_tok = self.tok
                if self.tok.kind == "punct" and self.tok.text == "[":
                    if state_label is not None:
                        raise self.fail("an edge label on a state that has a state label")
                    self.i += 1
                    g = self.label()
                    self.take("punct", "]")
                elif state_label is not None:
                    g = state_label
                else:  # implicit labels: the letters in binary, AP 0 least significant
                    if implicit >= 1 << len(self.aps):
                        raise self.fail(f"more implicitly labelled edges than the "
                                        f"{1 << len(self.aps)} letters", e_tok)
                    g = 1
                    for k, level in enumerate(self.level_of_ap):
                        g = b.and_(g, b.var_node(level, bool(implicit >> k & 1)))
                    implicit += 1
                t_tok = self.tok
                t = self.int_("a target state")
                self.check_count(t + 1, t_tok)
                if self.tok.kind == "punct" and self.tok.text == "&":
                    raise self.fail("alternating automata (& between targets) are not supported")
                if n_states is not None and t >= n_states:
                    raise self.fail(f"target state {t} is out of range (States: {n_states})",
                                    t_tok)
                m = self.marks() | state_marks
                if self.deterministic and b.and_(covered, g) != 0:
                    raise self.fail(f"state {q} has two edges on the same letter: the automaton "
                                    f"is not deterministic", e_tok)
                covered = b.or_(covered, g)
                if g != 0:
                    edges.append((t, g, m))
            states[q] = {"edges": edges, "line": h.line, "marks": state_marks}
        self.take("marker", "--END--")
        n = n_states if n_states is not None else (max(
            [q for q in states] + [t for s in states.values() for t, _, _ in s["edges"]]
            + start, default=-1) + 1)
        for q in range(n):
            states.setdefault(q, {"edges": [], "line": None, "marks": frozenset()})
        return {"starts": start, "acceptance_at": acceptance_at, "properties": properties, "aps": list(self.aps), "level_of_ap": list(self.level_of_ap), "n": n,
                "start": start[0] if start else None, "acceptance": acceptance,
                "states": states, "bdd": b, "name": name}


def _cnf(acc: tuple) -> list[tuple[frozenset[int], frozenset[int]]] | None:
    """Clauses ``(Inf sets, Fin sets)`` (a disjunction each) of the condition; None: false."""
    kind = acc[0]
    if kind == "t":
        return []
    if kind == "f":
        return [(frozenset(), frozenset())]  # the empty clause: nothing is accepted
    if kind == "Inf":
        return [(frozenset({acc[1]}), frozenset())]
    if kind == "Fin":
        return [(frozenset(), frozenset({acc[1]}))]
    parts = [_cnf(p) for p in acc[1]]
    if kind == "&":
        return [c for p in parts for c in p]  # type: ignore[union-attr]
    out: list[tuple[frozenset[int], frozenset[int]]] = [(frozenset(), frozenset())]
    for p in parts:  # (a & b) | (c & d) = (a | c) & (a | d) & (b | c) & (b | d)
        if p == []:
            return []  # true
        out = [(i1 | i2, f1 | f2) for i1, f1 in out for i2, f2 in p]  # type: ignore[union-attr]
        if len(out) > 4096:
            raise HOAError("the acceptance condition is too large to normalise")
    return out


def _negated_sets(acc: tuple) -> set[int]:
    """The sets ``k`` that the condition uses negated (``Inf(!k)``, ``Fin(!k)``)."""
    kind = acc[0]
    if kind in ("Inf", "Fin"):
        return {~acc[1]} if acc[1] < 0 else set()
    if kind in ("&", "|"):
        return set().union(*(_negated_sets(p) for p in acc[1]))
    return set()


def _dual(acc: tuple) -> tuple:
    """The negated condition (``Inf`` <-> ``Fin``, ``&`` <-> ``|``)."""
    kind = acc[0]
    if kind in ("t", "f"):
        return ("f",) if kind == "t" else ("t",)
    if kind in ("Inf", "Fin"):
        return ("Fin" if kind == "Inf" else "Inf", acc[1])
    return ("|" if kind == "&" else "&", [_dual(p) for p in acc[1]])


def _cycle_states(n: int, edges: list[tuple[int, int, frozenset[int]]], avoid: frozenset[int],
                  visit: frozenset[int]) -> set[int]:
    """States on a cycle that uses no edge marked in ``avoid`` and edges of every ``visit`` set."""
    usable = [(s, t, m) for s, t, m in edges if not (m & avoid)]
    succ: list[list[int]] = [[] for _ in range(n)]
    for s, t, _ in usable:
        succ[s].append(t)
    comp_of = [0] * n
    comps = sccs(n, succ)
    for k, comp in enumerate(comps):
        for v in comp:
            comp_of[v] = k
    seen: dict[int, set[int]] = {}
    inner: set[int] = set()
    for s, t, m in usable:
        if comp_of[s] == comp_of[t]:
            inner.add(comp_of[s])
            seen.setdefault(comp_of[s], set()).update(m)
    out: set[int] = set()
    for k in inner:
        if visit <= seen.get(k, set()):
            out.update(comps[k])
    return out


def read_hoa(text: str, prefixes: str = "good") -> dict:
    """Parse ``text`` and build the DFA of its good (or bad) prefixes.

    Returns a dict: ``aps`` (names in AP order), ``order`` (the atoms in diagram order),
    ``bdd``, ``tables`` (per DFA state ``{target: guard BDD}``, the initial state first),
    ``accepting`` (list of bool), ``name``.
    """
    if not isinstance(text, str):
        raise TypeError(f"from_hoa() expects the text of an HOA file, not {type(text).__name__}")
    if prefixes not in ("good", "bad"):
        raise ValueError(f"prefixes must be 'good' or 'bad', not {prefixes!r}")
    doc = _Parser(text, max_states=MAX_STATES).parse()
    n, start, b = doc["n"], doc["start"], doc["bdd"]
    if start is None:
        raise HOAError("the automaton has no initial state (no Start: line)", line=1, column=1)
    if not 0 <= start < n:
        raise HOAError(f"the initial state {start} is out of range (States: {n})", line=1, column=1)
    sink = n  # the implicit rejecting sink (missing edges)
    edges: list[tuple[int, int, frozenset[int]]] = []
    tables: list[dict[int, int]] = []
    for q in range(n):
        table: dict[int, int] = {}
        covered = 0
        for t, g, m in doc["states"][q]["edges"]:
            edges.append((q, t, m))
            table[t] = b.or_(table.get(t, 0), g)
            covered = b.or_(covered, g)
        rest = b.not_(covered)
        if rest != 0:
            edges.append((q, sink, frozenset()))
            table[sink] = b.or_(table.get(sink, 0), rest)
        tables.append(table)
    tables.append({sink: 1})
    edges.append((sink, sink, frozenset()))
    N = n + 1
    acc = doc["acceptance"]
    negated = _negated_sets(acc)
    if negated:  # the complement of set k is the set ~k (a negative index)
        edges = [(s, t, m | {~k for k in negated if k not in m}) for s, t, m in edges]
    if prefixes == "good":
        # not good: the sink, or a cycle that violates a clause of the condition, is reachable
        marked = {sink}
        for inf, fin in _cnf(acc) or []:
            marked |= _cycle_states(N, edges, avoid=inf, visit=fin)
    else:
        # not bad: an accepting cycle (one that violates a clause of the negated condition)
        # is reachable; the sink's loop is no such cycle (a missing edge rejects)
        marked = set()
        real = [e for e in edges if e[0] != sink]
        for inf, fin in _cnf(_dual(acc)) or []:
            marked |= _cycle_states(N, real, avoid=inf, visit=fin)
    pred: list[list[int]] = [[] for _ in range(N)]
    for s, t, _ in edges:
        pred[t].append(s)
    reach = set(marked)
    stack = list(marked)
    while stack:
        v = stack.pop()
        for u in pred[v]:
            if u not in reach:
                reach.add(u)
                stack.append(u)
    accepting = [q not in reach for q in range(N)]
    # the initial state first (the numbering starts there)
    perm = [start] + [q for q in range(N) if q != start]
    new = {q: i for i, q in enumerate(perm)}
    tables = [{new[t]: g for t, g in tables[q].items()} for q in perm]
    accepting = [accepting[q] for q in perm]
    order = sorted(doc["aps"], key=lambda a: doc["level_of_ap"][doc["aps"].index(a)])
    return {"aps": doc["aps"], "order": order, "bdd": b, "tables": tables,
            "accepting": accepting, "name": doc["name"]}
