"""Büchi automata of LTL formulas over infinite words: :func:`translate_buchi`.

Any LTL formula (not only the co-safe and safe ones :func:`ltlplan.translate` accepts) is
translated to a nondeterministic Büchi automaton, by ltlplan's own code.

Construction
------------
A tableau with formulas as states (Couvreur's construction, as in Spot's ``ltl2tgba_fm``),
with symbolic guards (the decision diagrams of :mod:`ltlplan.automata.bdd`: no letter is
enumerated):

1. The formula is put in negation normal form and simplified.
2. A state is a set of formulas (read as their conjunction).  Its outgoing edges come from
   the *expansion* of each formula into terms ``guard & X(next) [promises]``, with
   ``a U b = b | (a & X(a U b) [promise b])``, ``F b = b | X F b [promise b]``,
   ``a R b = b & (a | X(a R b))``, ``G b = b & X G b``, ``a W b = b | (a & X(a W b))``,
   ``a M b = b & (a | X(a M b) [promise a M b])``; a conjunction multiplies the terms of its
   conjuncts, a disjunction unites them.
3. The next state of a term is simplified on the fly: a conjunct implied by another
   (syntactically: ``G F a`` implies ``F a``, ``G a`` implies ``a``, ``a U b`` implies
   ``F b``, ...) is dropped; contradictory conjuncts (one implies the negation of the other)
   drop the term.  Terms with the same next state and promises are merged (their guards
   OR-ed), and the letters of a term that a term with the same next state and fewer
   promises also reads are removed from it.
4. Acceptance (transition-based, generalized): one set per promised formula; an edge
   belongs to a set when its term does not carry that promise (the eventuality is not
   postponed).  A run is accepting when it takes edges of every set infinitely often.
5. Simplifications of the automaton: unreachable states and *dead* states (from which no
   accepting cycle can be reached) are removed; acceptance marks on edges between strongly
   connected components (which no cycle uses) are dropped; sets present on every edge
   of every cycle are removed and sets with equal edges merged; bisimilar states (same
   guarded edges to equivalent states with the same marks) are merged; states that
   simulate each other (direct simulation, marks included) are merged, and the letters of
   an edge that an edge to a simulating target with at least its marks also reads are
   removed from it (when states x edges <= 100,000).
6. State-based Büchi (``state_based=True``, the default, what ``ltl2tgba -B`` gives):
   the generalized automaton is degeneralized per strongly connected component (a counter
   over the sets that matter in the component; a component is entered at its accepting
   level), then simplified again (dead states, bisimulation and simulation with
   acceptance).

Conventions
-----------
- States are ``0 .. num_states - 1``; ``0`` is the only initial state; the others are
  numbered in breadth-first order.
- :attr:`BuchiAutomaton.atoms` are sorted in natural order (``p2`` before ``p10``); the
  atom at index ``i`` is HOA's AP ``i``.
- A letter is the set of true atoms; atoms not in :attr:`~BuchiAutomaton.atoms` are ignored.
- The automaton need not be complete: a letter without an edge ends the run (rejects).
- An automaton with an empty language has one state and no edge.

Examples
--------
>>> from ltlplan.automata.buchi import translate_buchi
>>> a = translate_buchi("G F p")
>>> a.num_states, a.num_sets, sorted(a.accepting)
(2, 1, [0])
>>> a.accepts_lasso([], [{"p"}, set()]), a.accepts_lasso([{"p"}], [set()])
(True, False)
>>> translate_buchi("G F p & G F q", state_based=False).num_states
1
"""

from __future__ import annotations

import json
from collections import deque
from dataclasses import dataclass, field
from typing import Iterable, Iterator, Sequence

from ..errors import AutomatonTooLargeError, HOAError, InvalidArgumentError
from ..logic.normal import atoms as _atoms_of
from ..logic.normal import nnf, simplify
from ..logic.syntax import (FALSE, TRUE, Always, And, Atom, Const, Eventually, Formula, Next, Not,
                            Or, Release, StrongRelease, Until, WeakUntil, and_, as_formula, depth,
                            fold, or_)
from ._minimize import natural_key
from .bdd import BDD
from .graphs import scc_numbers

__all__ = ["BuchiAutomaton", "translate_buchi", "DEFAULT_MAX_STATES", "HOA_MAX_STATES"]

#: default state limit of :func:`translate_buchi`
DEFAULT_MAX_STATES = 10_000
#: default state limit of :meth:`BuchiAutomaton.from_hoa` (checked before allocating)
HOA_MAX_STATES = 1_000_000
#: the translator recurses on the formula's nesting depth
_MAX_DEPTH = 400
#: the most edges one state may get (products of the conjuncts' expansions)
_MAX_TERMS = 20_000

Letter = Iterable[str]
#: one edge: (target, guard BDD node, acceptance marks)
_Edge = tuple[int, int, frozenset]


def _letter_set(letter, where: str) -> frozenset:
    if isinstance(letter, str):
        raise TypeError(f"{where} is a str; a letter is a set of atom names, e.g. {{{letter!r}}}")
    return frozenset(letter)


@dataclass(frozen=True, eq=False)
class BuchiAutomaton:
    """A (generalized) Büchi automaton with symbolic guards (immutable).

    Build one with :func:`translate_buchi` or :meth:`from_hoa`.  A run is accepting when it
    takes, infinitely often, an edge of every acceptance set ``0 .. num_sets - 1``
    (``num_sets == 0``: every infinite run is accepting).  With :attr:`state_based`, the
    marks belong to the states (every edge leaving a state carries the state's marks) and
    a run is accepting when it visits the :attr:`accepting` states infinitely often.

    Attributes
    ----------
    atoms : tuple of str
        The atomic propositions, in natural order (HOA's AP numbers).
    num_states : int
        Number of states (``0`` is initial).
    num_sets : int
        Number of acceptance sets (generalized Büchi ``Inf(0) & ... & Inf(num_sets-1)``).
    state_based : bool
        Whether the marks are on states (Büchi with accepting states).
    formula : Formula or None
        The translated formula (None when read from HOA without a formula as ``name:``).

    Examples
    --------
    >>> from ltlplan.logic.printing import to_string
    >>> a = translate_buchi("F G p")
    >>> [(s, t, to_string(g)) for s, t, g, m in a.edges()], sorted(a.accepting)
    ([(0, 1, 'p'), (0, 0, 'true'), (1, 1, 'p')], [1])
    """

    atoms: tuple[str, ...]
    num_states: int
    num_sets: int
    state_based: bool
    formula: Formula | None
    _bdd: BDD = field(repr=False)
    _edges: tuple[tuple[_Edge, ...], ...] = field(repr=False)
    #: marks of each state (state-based automata; empty sets otherwise)
    _state_marks: tuple[frozenset, ...] = field(repr=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    initial = 0

    def __repr__(self) -> str:
        return (f"BuchiAutomaton(num_states={self.num_states}, num_sets={self.num_sets}, "
                f"state_based={self.state_based}, atoms={self.atoms!r})")

    # -- queries --------------------------------------------------------------------------
    @property
    def states(self) -> range:
        """All states, ``range(num_states)``."""
        return range(self.num_states)

    @property
    def accepting(self) -> frozenset[int]:
        """The states that carry every acceptance set (state-based automata; for a
        transition-based one, the states whose every outgoing edge carries every set).

        Examples
        --------
        >>> sorted(translate_buchi("G (a -> F b)").accepting)
        [0]
        """
        full = frozenset(range(self.num_sets))
        if self.state_based:
            return frozenset(q for q in self.states if self._state_marks[q] >= full)
        return frozenset(q for q in self.states
                         if self._edges[q] and all(m >= full for _, _, m in self._edges[q]))

    @property
    def num_edges(self) -> int:
        """Number of edges (a pair of states with several mark sets counts once per set)."""
        return sum(len(e) for e in self._edges)

    def _check_state(self, q: int) -> None:
        if not (isinstance(q, int) and 0 <= q < self.num_states):
            raise InvalidArgumentError(f"no state {q!r}: states are 0..{self.num_states - 1}")

    def _holds(self, g: int, letter) -> bool:
        b, atoms = self._bdd, self.atoms
        while g > 1:
            g = b.hi[g] if atoms[b.level[g]] in letter else b.lo[g]
        return g == 1

    def successors(self, state: int, letter: Letter) -> list[tuple[int, frozenset[int]]]:
        """The ``(target, marks)`` of the edges of ``state`` that read ``letter``.

        Examples
        --------
        >>> a = translate_buchi("G F p", state_based=False)
        >>> a.successors(0, {"p"}), a.successors(0, set())
        ([(0, frozenset({0}))], [(0, frozenset())])
        """
        self._check_state(state)
        letter = _letter_set(letter, "the letter")
        return [(t, m) for t, g, m in self._edges[state] if self._holds(g, letter)]

    def guard(self, g: int) -> Formula:
        """The formula of a guard node (internal)."""
        cubes = self._bdd.isop(g)
        atoms = self.atoms
        return or_(*[and_(*[Atom(atoms[v]) if pos else Not(Atom(atoms[v])) for v, pos in cube])
                     for cube in cubes])

    def edges(self, state: int | None = None) -> Iterator[tuple[int, int, Formula, frozenset[int]]]:
        """The edges ``(source, target, guard, marks)``, of one state or of all.

        Examples
        --------
        >>> from ltlplan.logic.printing import to_string
        >>> a = translate_buchi("G F p", state_based=False)
        >>> [(s, t, to_string(g), sorted(m)) for s, t, g, m in a.edges()]
        [(0, 0, 'p', [0]), (0, 0, '!p', [])]
        """
        sources: Sequence[int] = self.states if state is None else (state,)
        for q in sources:
            self._check_state(q)
            for t, g, m in self._edges[q]:
                yield q, t, self.guard(g), m

    def accepts_lasso(self, prefix: Sequence[Letter], loop: Sequence[Letter]) -> bool:
        """Whether the infinite word ``prefix · loop^ω`` is accepted.

        The product of the automaton with the lasso's positions has a reachable cycle (in
        the loop part) whose edges carry every acceptance set.

        Examples
        --------
        >>> a = translate_buchi("F G p")
        >>> a.accepts_lasso([set()], [{"p"}]), a.accepts_lasso([], [{"p"}, set()])
        (True, False)
        """
        word = [_letter_set(x, f"prefix[{i}]") for i, x in enumerate(prefix)]
        word += [_letter_set(x, f"loop[{i}]") for i, x in enumerate(loop)]
        if not loop:
            raise InvalidArgumentError("the loop of a lasso word must be non-empty")
        n, start = len(word), len(prefix)
        index: dict[tuple[int, int], int] = {(0, 0): 0}
        nodes = [(0, 0)]
        succ: list[list[tuple[int, frozenset]]] = []
        k = 0
        while k < len(nodes):
            q, i = nodes[k]
            j = i + 1 if i + 1 < n else start
            out = []
            for t, g, m in self._edges[q]:
                if self._holds(g, word[i]):
                    key = (t, j)
                    v = index.get(key)
                    if v is None:
                        v = index[key] = len(nodes)
                        nodes.append(key)
                    out.append((v, m))
            succ.append(out)
            k += 1
        return _has_accepting_cycle(len(nodes), succ, self.num_sets)

    def is_empty(self) -> bool:
        """Whether no infinite word is accepted.

        Examples
        --------
        >>> translate_buchi("G p & F !p").is_empty(), translate_buchi("G F p").is_empty()
        (True, False)
        """
        hit = self._cache.get("empty")
        if hit is None:
            n = self.num_states
            succ = [[(t, m) for t, g, m in row if g != 0] for row in self._edges]
            comp, acc = _accepting_components(n, succ, self.num_sets)
            seen = {0}
            stack = [0]
            hit = True
            while stack:
                q = stack.pop()
                if comp[q] in acc:
                    hit = False
                    break
                for t, _ in succ[q]:
                    if t not in seen:
                        seen.add(t)
                        stack.append(t)
            self._cache["empty"] = hit
        return hit

    # -- conversions ----------------------------------------------------------------------
    def degeneralize(self) -> "BuchiAutomaton":
        """The equivalent state-based Büchi automaton (one acceptance set).

        Examples
        --------
        >>> g = translate_buchi("G F a & G F b", state_based=False)
        >>> g.num_states, g.num_sets, g.degeneralize().num_states
        (1, 2, 3)
        """
        if self.state_based and self.num_sets == 1:
            return self
        b = self._bdd
        edges = [list(e) for e in self._edges]
        n, edges, _ = _degeneralize(self.num_states, edges, self.num_sets)
        n, fedges, marks = _finish(b, n, edges, 1, state_based=True)
        return BuchiAutomaton(atoms=self.atoms, num_states=n, num_sets=1, state_based=True,
                              formula=self.formula, _bdd=b, _edges=edges, _state_marks=marks)

    def _cube_text(self, g: int) -> str:
        cubes = self._bdd.isop(g)
        if not cubes:
            return "f"
        if cubes == [()]:
            return "t"
        return " | ".join("&".join(("" if pos else "!") + str(v) for v, pos in cube)
                          for cube in cubes)

    def iter_hoa(self, name: str | None = None) -> Iterator[str]:
        """The text of :meth:`to_hoa` in pieces (header lines, then one state per piece)."""
        if name is None:
            name = self.formula_text()
        k = self.num_sets
        yield "HOA: v1"
        yield f"name: {json.dumps(name, ensure_ascii=False)}"
        yield f"States: {self.num_states}"
        yield "Start: 0"
        yield f"AP: {len(self.atoms)}" + "".join(" " + json.dumps(a, ensure_ascii=False)
                                                 for a in self.atoms)
        if k == 0:
            yield "acc-name: all"
            yield "Acceptance: 0 t"
        elif k == 1:
            yield "acc-name: Buchi"
            yield "Acceptance: 1 Inf(0)"
        else:
            yield f"acc-name: generalized-Buchi {k}"
            yield f"Acceptance: {k} " + "&".join(f"Inf({i})" for i in range(k))
        yield ("properties: trans-labels explicit-labels "
               + ("state-acc" if self.state_based else "trans-acc"))
        yield "--BODY--"

        def marks(m) -> str:
            return " {" + " ".join(map(str, sorted(m))) + "}" if m else ""

        for q in self.states:
            head = f"State: {q}" + (marks(self._state_marks[q]) if self.state_based else "")
            lines = [head]
            for t, g, m in self._edges[q]:
                lines.append(f"[{self._cube_text(g)}] {t}" + ("" if self.state_based else marks(m)))
            yield "\n".join(lines)
        yield "--END--"

    def to_hoa(self, name: str | None = None) -> str:
        """The automaton in the Hanoi Omega-Automata format (HOA v1).

        State-based: ``acc-name: Buchi``, ``Acceptance: 1 Inf(0)``, marks on the states
        (``State: 0 {0}``).  Transition-based: ``acc-name: generalized-Buchi k`` with
        ``Acceptance: k Inf(0)&...&Inf(k-1)`` (``Buchi`` for one set, ``all``/``0 t`` for
        none), marks on the edges (``[0&!1] 1 {0}``).  ``name:`` is the formula (Spot
        syntax, readable by :func:`ltlplan.logic.parse`) unless ``name`` is given.

        Examples
        --------
        >>> print(translate_buchi("G F p").to_hoa())
        HOA: v1
        name: "G F p"
        States: 2
        Start: 0
        AP: 1 "p"
        acc-name: Buchi
        Acceptance: 1 Inf(0)
        properties: trans-labels explicit-labels state-acc
        --BODY--
        State: 0 {0}
        [0] 0
        [!0] 1
        State: 1
        [0] 0
        [!0] 1
        --END--
        """
        return "\n".join(self.iter_hoa(name))

    def _guard_text(self, g: int) -> str:
        from .automaton import _atom_text

        cubes = self._bdd.isop(g)
        if not cubes:
            return "false"
        lits = [[("" if pos else "!") + _atom_text(self.atoms[v]) for v, pos in c] for c in cubes]
        if len(lits) == 1:
            return " & ".join(lits[0]) if lits[0] else "true"
        return " | ".join(f"({' & '.join(c)})" if len(c) > 1 else c[0] for c in lits)

    def summary(self) -> list[str]:
        """Three lines: the formula, the counts, the acceptance.

        Examples
        --------
        >>> print("\\n".join(translate_buchi("G F p").summary()))
        Büchi automaton of G F p (state-based)
        2 states, 4 edges, atoms: p
        initial state: 0; acceptance: Inf(0), accepting states: 0
        """
        kind = "state-based" if self.state_based else "transition-based"
        k = self.num_sets
        cond = "t (every run)" if k == 0 else "&".join(f"Inf({i})" for i in range(k))
        if self.state_based:
            acc = sorted(self.accepting)
            cond += ", accepting states: " + (", ".join(map(str, acc)) if acc else "none")
        return [f"Büchi automaton of {self.formula_text()} ({kind})",
                f"{self.num_states} states, {self.num_edges} edges, "
                f"atoms: {', '.join(self.atoms) if self.atoms else '(none)'}",
                f"initial state: 0; acceptance: {cond}"]

    def iter_text(self) -> Iterator[str]:
        """:meth:`summary`, then a table of the states: their marks and edges
        (``-> target [guard] {marks}``), one line per state.

        Examples
        --------
        >>> for line in translate_buchi("G F p & G F q", state_based=False).iter_text():
        ...     print(line)
        Büchi automaton of (G F p) & (G F q) (transition-based)
        1 states, 4 edges, atoms: p, q
        initial state: 0; acceptance: Inf(0)&Inf(1)
        state  marks  edges
        0      -      -> 0 [p & q] {0 1}   -> 0 [p & !q] {1}   -> 0 [!p & q] {0}   -> 0 [!p & !q]
        """
        yield from self.summary()
        yield "state  marks  edges"

        def marks(m) -> str:
            return "{" + " ".join(map(str, sorted(m))) + "}"

        for q in self.states:
            sm = marks(self._state_marks[q]) if self.state_based and self._state_marks[q] else "-"
            edges = "   ".join(
                f"-> {t} [{self._guard_text(g)}]" + ("" if self.state_based or not m
                                                    else " " + marks(m))
                for t, g, m in self._edges[q])
            yield f"{q:<6} {sm:<6} {edges}".rstrip()

    def iter_dot(self) -> Iterator[str]:
        """Graphviz DOT (accepting states double-circled; edge marks in the labels)."""
        from .automaton import _quote

        yield from ("digraph buchi {", "  rankdir=LR;", "  node [shape=circle];",
                    '  init [shape=point, label=""];', "  init -> 0;")
        acc = self.accepting if self.state_based else frozenset()
        for q in self.states:
            yield f'  {q} [label="{q}"' + (", shape=doublecircle" if q in acc else "") + "];"
        for q in self.states:
            for t, g, m in self._edges[q]:
                label = self._guard_text(g)
                if m and not self.state_based:
                    label += " {" + " ".join(map(str, sorted(m))) + "}"
                yield f"  {q} -> {t} [label={_quote(label)}];"
        yield "}"

    def to_dot(self) -> str:
        """The automaton in Graphviz DOT (see :meth:`iter_dot`).

        Examples
        --------
        >>> print(translate_buchi("F G p").to_dot())
        digraph buchi {
          rankdir=LR;
          node [shape=circle];
          init [shape=point, label=""];
          init -> 0;
          0 [label="0"];
          1 [label="1", shape=doublecircle];
          0 -> 1 [label="p"];
          0 -> 0 [label="true"];
          1 -> 1 [label="p"];
        }
        """
        return "\n".join(self.iter_dot())

    def formula_text(self) -> str:
        """The formula in Spot syntax, or a description when there is none."""
        if self.formula is None:
            return "a Büchi automaton read from HOA"
        from ..logic.printing import to_string

        return to_string(self.formula, style="spot")

    @classmethod
    def from_hoa(cls, text: str, *, max_states: int = HOA_MAX_STATES) -> "BuchiAutomaton":
        """Read a (generalized) Büchi automaton in HOA v1, nondeterministic or not.

        Acceptance conditions ``t`` (every run), ``f`` (none), ``Inf(i)`` and conjunctions
        of ``Inf`` sets are read; marks on states or on edges; explicit, implicit and state
        labels, aliases; several ``Start:`` lines (a fresh initial state with the union of
        their edges).  The reading is linear in the text; ``States:`` (or the largest state
        number) is checked against ``max_states`` before anything is allocated.

        Raises
        ------
        HOAError
            Not HOA v1, an acceptance condition that is not generalized Büchi, alternation,
            undeclared states, APs or sets, more states than ``max_states``; the message
            names the line and column.

        Examples
        --------
        >>> a = translate_buchi("G F a & F G b", state_based=False)
        >>> b = BuchiAutomaton.from_hoa(a.to_hoa())
        >>> b.to_hoa() == a.to_hoa(), b.accepts_lasso([], [{"a", "b"}])
        (True, True)
        """
        from ._hoa import _Parser

        if not isinstance(text, str):
            raise TypeError(f"from_hoa() expects the text of an HOA file, not {type(text).__name__}")
        doc = _Parser(text, deterministic=False, max_states=max_states).parse()
        return _from_doc(doc)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, BuchiAutomaton):
            return NotImplemented
        return self.to_hoa("") == other.to_hoa("")

    def __hash__(self) -> int:
        return hash((self.atoms, self.num_states, self.num_sets, self.state_based))


def marks_of_states(n: int, edges) -> list[frozenset]:
    """Per state, the marks of its outgoing edges (they agree in a state-based automaton)."""
    return [edges[q][0][2] if edges[q] else frozenset() for q in range(n)]


# -- reading HOA ------------------------------------------------------------------------------
def _from_doc(doc: dict) -> BuchiAutomaton:
    acc = doc["acceptance"]
    line, col = doc.get("acceptance_at") or (None, None)
    used: list[int] = []

    def collect(a: tuple) -> bool:
        if a[0] == "t":
            return True
        if a[0] == "Inf" and a[1] >= 0:
            if a[1] not in used:
                used.append(a[1])
            return True
        if a[0] == "&":
            return all(collect(p) for p in a[1])
        return False

    empty = acc[0] == "f"
    if not empty and not collect(acc):
        raise HOAError("only generalized Büchi acceptance (t, f, Inf(i) and their conjunctions) "
                       "is read as a Büchi automaton; use Automaton.from_hoa for deterministic "
                       "automata with other conditions", line=line, column=col)
    renum = {s: i for i, s in enumerate(sorted(used))}
    n, start, states, b = doc["n"], doc["starts"], doc["states"], doc["bdd"]
    if not start:
        raise HOAError("the automaton has no initial state (no Start: line)", line=1, column=1)
    bad = [q for q in start if not 0 <= q < n]
    if bad:
        raise HOAError(f"the initial state {bad[0]} is out of range (States: {n})", line=1,
                       column=1)
    aps = doc["aps"]
    order = sorted(range(len(aps)), key=lambda i: doc["level_of_ap"][i])
    atoms = tuple(aps[i] for i in order)
    props = doc.get("properties", set())
    state_based = "trans-acc" not in props and (
        "state-acc" in props
        or all(m == states[q]["marks"] for q in range(n) for _, _, m in states[q]["edges"]))
    edges: list[list[_Edge]] = []
    smarks: list[frozenset] = []
    for q in range(n):
        edges.append([(t, g, frozenset(renum[k] for k in m if k in renum))
                      for t, g, m in states[q]["edges"]])
        smarks.append(frozenset(renum[k] for k in states[q]["marks"] if k in renum))
    if len(start) == 1 and start[0] == 0:
        perm = list(range(n))
    elif len(start) == 1:
        perm = [start[0]] + [q for q in range(n) if q != start[0]]
    else:  # a fresh initial state with the edges of every initial state
        edges.append([e for s in start for e in edges[s]])
        smarks.append(frozenset())
        perm = [n] + list(range(n))
        n += 1
    new = {q: i for i, q in enumerate(perm)}
    edges = [[(new[t], g, m) for t, g, m in edges[q]] for q in perm]
    smarks = [smarks[q] for q in perm]
    if state_based:
        edges = [[(t, g, smarks[q]) for t, g, _ in edges[q]] for q in range(n)]
    if empty:
        edges = [[] for _ in range(n)]
    name = doc.get("name")
    formula = None
    if name:
        from ..errors import LTLSyntaxError
        from ..logic.parser import parse

        try:
            formula = parse(name)
        except LTLSyntaxError:
            formula = None
    return BuchiAutomaton(atoms=atoms, num_states=n, num_sets=len(used), state_based=state_based,
                          formula=formula, _bdd=b, _edges=tuple(tuple(e) for e in edges),
                          _state_marks=tuple(smarks) if state_based else (frozenset(),) * n)


# -- graph algorithms ------------------------------------------------------------------------
def _accepting_components(n: int, succ: list[list[tuple[int, frozenset]]], num_sets: int):
    """``(comp, accepting component numbers)``: components with an internal edge whose
    internal edges carry every set."""
    comp = scc_numbers(n, [[t for t, _ in out] for out in succ])
    seen: dict[int, set] = {}
    for v in range(n):
        c = comp[v]
        for t, m in succ[v]:
            if comp[t] == c:
                seen.setdefault(c, set()).update(m)
    full = set(range(num_sets))
    return comp, {c for c, m in seen.items() if full <= m}


def _has_accepting_cycle(n: int, succ: list[list[tuple[int, frozenset]]], num_sets: int) -> bool:
    return bool(_accepting_components(n, succ, num_sets)[1])


# -- the translator -----------------------------------------------------------------------------
_Term = tuple[int, frozenset, frozenset]  # (guard, next conjuncts, promises)


def _conjuncts(f: Formula) -> frozenset | None:
    """The conjuncts of ``f`` (None: false)."""
    if isinstance(f, Const):
        return frozenset() if f.value else None
    if isinstance(f, And):
        return frozenset(f.operands)
    return frozenset((f,))


class _Translator:
    def __init__(self, atoms: tuple[str, ...], max_states: int) -> None:
        self.b = BDD()
        self.level = {a: i for i, a in enumerate(atoms)}
        self.max_states = max_states
        self._terms: dict[Formula, list[_Term]] = {}
        self._impl: dict[tuple[Formula, Formula], bool] = {}
        self._neg: dict[Formula, Formula] = {}
        self._reduced: dict[frozenset, frozenset | None] = {}
        self._keys: dict[Formula, tuple] = {}
        self._unions: dict[tuple[frozenset, frozenset], frozenset | None] = {}

    # terms ------------------------------------------------------------------------------
    def compact(self, terms: list[_Term]) -> list[_Term]:
        """Terms with the same (next, promises) merged."""
        groups: dict[tuple[frozenset, frozenset], int] = {}
        b = self.b
        for g, nxt, prom in terms:
            key = (nxt, prom)
            groups[key] = b.or_(groups.get(key, 0), g)
        return [(g, nxt, prom) for (nxt, prom), g in groups.items() if g != 0]

    def product(self, xs: list[_Term], ys: list[_Term]) -> list[_Term]:
        b = self.b
        out = []
        if len(xs) * len(ys) > _MAX_TERMS:
            raise AutomatonTooLargeError(
                f"Büchi translation stopped: a state would have more than {_MAX_TERMS:,} "
                f"edges ({len(xs):,} x {len(ys):,} combinations of its conjuncts); the "
                f"automaton would be too large. Simplify the formula or split it into "
                f"parts", limit=_MAX_TERMS, reached=len(xs) * len(ys))
        union = self.union
        for g1, n1, p1 in xs:
            for g2, n2, p2 in ys:
                g = b.and_(g1, g2)
                if g != 0:
                    nxt = union(n1, n2)
                    if nxt is not None:
                        out.append((g, nxt, p1 | p2))
        return self.compact(out)

    def terms(self, f: Formula) -> list[_Term]:
        hit = self._terms.get(f)
        if hit is not None:
            return hit
        b, E = self.b, frozenset[Formula]()
        me = [(1, frozenset((f,)), E)]
        if isinstance(f, Const):
            r: list[_Term] = [(1, E, E)] if f.value else []
        elif isinstance(f, Atom):
            r = [(b.var_node(self.level[f.name]), E, E)]
        elif isinstance(f, Not):
            r = [(b.var_node(self.level[f.operand.name], False), E, E)]  # type: ignore[attr-defined]
        elif isinstance(f, And):
            r = [(1, E, E)]
            for op in f.operands:
                r = self.product(r, self.terms(op))
        elif isinstance(f, Or):
            r = self.compact([t for op in f.operands for t in self.terms(op)])
        elif isinstance(f, Next):
            c = _conjuncts(f.operand)
            c = None if c is None else self.reduce(c)
            r = [] if c is None else [(1, c, E)]
        elif isinstance(f, Eventually):
            r = self.compact(self.terms(f.operand) + [(1, frozenset((f,)), frozenset((f.operand,)))])
        elif isinstance(f, Always):
            r = self.product(self.terms(f.operand), me)
        elif isinstance(f, Until):
            r = self.compact(self.terms(f.right) + self.product(
                self.terms(f.left), [(1, frozenset((f,)), frozenset((f.right,)))]))
        elif isinstance(f, WeakUntil):
            r = self.compact(self.terms(f.right) + self.product(self.terms(f.left), me))
        elif isinstance(f, Release):
            r = self.product(self.terms(f.right), self.compact(self.terms(f.left) + me))
        elif isinstance(f, StrongRelease):
            r = self.product(self.terms(f.right), self.compact(
                self.terms(f.left) + [(1, frozenset((f,)), frozenset((f,)))]))
        else:  # pragma: no cover - nnf leaves no other node
            raise TypeError(f"unexpected node {type(f).__name__} in negation normal form")
        self._terms[f] = r
        return r

    # syntactic implication ---------------------------------------------------------------
    def key(self, f: Formula):
        """A deterministic sort key of a formula (cached)."""
        hit = self._keys.get(f)
        if hit is None:
            hit = self._keys[f] = _formula_key(f)
        return hit

    def negation(self, f: Formula) -> Formula:
        hit = self._neg.get(f)
        if hit is None:
            hit = self._neg[f] = simplify(nnf(Not(f)))
        return hit

    def implies(self, f: Formula, g: Formula) -> bool:
        """A sound, incomplete test of ``f -> g`` (over infinite words)."""
        if f == g:
            return True
        key = (f, g)
        hit = self._impl.get(key)
        if hit is None:
            self._impl[key] = False  # cycles of the rules (none expected) answer no
            hit = self._impl[key] = self._implies(f, g)
        return hit

    def _implies(self, f: Formula, g: Formula) -> bool:
        imp = self.implies
        if isinstance(g, Const) and g.value or isinstance(f, Const) and not f.value:
            return True
        if isinstance(g, And):
            return all(imp(f, x) for x in g.operands)
        if isinstance(f, Or):
            return all(imp(x, g) for x in f.operands)
        if isinstance(f, And) and any(imp(x, g) for x in f.operands):
            return True
        if isinstance(g, Or) and any(imp(f, x) for x in g.operands):
            return True
        # f's own consequences
        if isinstance(f, Always):
            x = f.operand
            if imp(x, g):
                return True
            if isinstance(g, (Always, Next, Eventually)) and imp(x, g.operand):
                return True
            if isinstance(g, (Release, WeakUntil)) and imp(x, g.right if isinstance(g, Release)
                                                            else g.left):
                return True
        if isinstance(f, (Until, WeakUntil)) and imp(f.left, g) and imp(f.right, g):
            return True
        if isinstance(f, (Release, StrongRelease)) and imp(f.right, g):
            return True
        if isinstance(f, Eventually) and isinstance(g, Eventually) and imp(f.operand, g.operand):
            return True
        if isinstance(f, Until) and isinstance(g, Eventually) and imp(f.right, g.operand):
            return True
        if isinstance(f, StrongRelease) and isinstance(g, Eventually) and imp(f.left, g.operand):
            return True
        if isinstance(f, Next) and isinstance(g, Next) and imp(f.operand, g.operand):
            return True
        # g's sufficient conditions
        if isinstance(g, Eventually) and imp(f, g.operand):
            return True
        if isinstance(g, (Until, WeakUntil)):
            if imp(f, g.right):
                return True
            if isinstance(f, type(g)) and imp(f.left, g.left) and imp(f.right, g.right):
                return True
            if isinstance(g, WeakUntil) and isinstance(f, Until) and imp(f.left, g.left) \
                    and imp(f.right, g.right):
                return True
        if isinstance(g, (Release, StrongRelease)):
            if imp(f, g.left) and imp(f, g.right):
                return True
            if isinstance(f, type(g)) and imp(f.left, g.left) and imp(f.right, g.right):
                return True
            if isinstance(g, Release) and isinstance(f, StrongRelease) and imp(f.left, g.left) \
                    and imp(f.right, g.right):
                return True
        if isinstance(g, Always) and isinstance(f, Always):
            return imp(f.operand, g.operand)
        return False

    def reduce(self, conj: frozenset) -> frozenset | None:
        """The next state of a term: implied conjuncts dropped; None when contradictory."""
        hit = self._reduced.get(conj, 0)
        if hit != 0:
            return hit  # type: ignore[return-value]
        items = sorted(conj, key=self.key)
        kept = list(items)
        for c in items:
            if any(d is not c and self.implies(d, c) for d in kept if d != c):
                kept.remove(c)
        out: frozenset | None = frozenset(kept)
        for i, c in enumerate(kept):
            nc = self.negation(c)
            if any(self.implies(d, nc) for d in kept[i + 1:]) or self.implies(c, self.negation(c)):
                out = None
                break
        self._reduced[conj] = out
        return out

    def union(self, n1: frozenset, n2: frozenset) -> frozenset | None:
        """The reduced conjunction of two reduced next states (only the pairs across the two
        are tested); None when contradictory."""
        if not n1 or n1 == n2:
            return n2
        if not n2:
            return n1
        key = (n1, n2)
        hit = self._unions.get(key, 0)
        if hit != 0:
            return hit  # type: ignore[return-value]
        imp, neg = self.implies, self.negation
        only1 = sorted((c for c in n1 if c not in n2), key=self.key)
        only2 = sorted((d for d in n2 if d not in n1), key=self.key)
        drop: set = set()
        for c in only1:
            for d in only2:
                if d in drop:
                    continue
                if imp(d, c):
                    drop.add(c)
                    break
                if imp(c, d):
                    drop.add(d)
        out: frozenset | None = (n1 | n2) - drop
        for c in only1:
            if c in drop:
                continue
            nc = neg(c)
            if any(d not in drop and (imp(d, nc) or imp(c, neg(d))) for d in only2):
                out = None
                break
        self._unions[key] = out
        return out

    # the automaton ----------------------------------------------------------------------
    def build(self, f: Formula):
        """``(n, edges, num_sets)``: the generalized automaton (state 0 initial)."""
        init = _conjuncts(f)
        if init is None:
            return 1, [[]], 0
        init = self.reduce(init)
        if init is None:
            return 1, [[]], 0
        index: dict[frozenset, int] = {init: 0}
        queue = [init]
        raw: list[list[tuple[int, int, frozenset]]] = []
        promised: dict[Formula, int] = {}
        b = self.b
        k = 0
        while k < len(queue):
            state = queue[k]
            k += 1
            terms: list[_Term] = [(1, frozenset(), frozenset())]
            for c in sorted(state, key=self.key):
                terms = self.product(terms, self.terms(c))  # reduced and merged
            # letters a term with the same next state and fewer promises reads are removed
            by_next: dict[frozenset, list[tuple[frozenset, int]]] = {}
            for g, r, prom in terms:
                by_next.setdefault(r, []).append((prom, g))
            out = []
            for r, lst in by_next.items():
                lst.sort(key=lambda pg: len(pg[0]))
                dominate = len(lst) <= 64  # quadratic: only for small groups (not needed for
                for i, (p1, g1) in enumerate(lst):  # the language, it helps merging states)
                    n1 = len(p1)
                    for p2, g2 in lst if dominate else ():
                        if len(p2) >= n1:
                            break
                        if p2 < p1:
                            g1 = b.and_(g1, b.not_(g2))
                    if g1 == 0:
                        continue
                    t = index.get(r)
                    if t is None:
                        if len(queue) >= self.max_states:
                            raise AutomatonTooLargeError(
                                f"Büchi translation stopped at {len(queue):,} states "
                                f"(max_states={self.max_states:,}); raise max_states or "
                                f"simplify the formula", limit=self.max_states,
                                reached=len(queue))
                        t = index[r] = len(queue)
                        queue.append(r)
                    for p in p1:
                        promised.setdefault(p, len(promised))
                    out.append((t, g1, p1))
            raw.append(out)
        num_sets = len(promised)
        full = frozenset(range(num_sets))
        edges = [[(t, g, full - frozenset(promised[p] for p in prom)) for t, g, prom in out]
                 for out in raw]
        return len(queue), edges, num_sets


# -- rewriting of recurrence and persistence (before the translation) -------------------------
def _is_suspendable(f: Formula, memo: dict) -> bool:
    """``G F x``, ``F G x`` and what is built from them with ``& | X F G``: formulas whose
    truth does not depend on any finite prefix (``s = X s = F s = G s``)."""
    hit = memo.get(f)
    if hit is None:
        if isinstance(f, (Always, Eventually)) and isinstance(f.operand, (Always, Eventually)) \
                and type(f.operand) is not type(f):
            hit = True
        elif isinstance(f, (And, Or)):
            hit = all(_is_suspendable(x, memo) for x in f.operands)
        elif isinstance(f, (Next, Always, Eventually)):
            hit = _is_suspendable(f.operand, memo)
        else:
            hit = False
        memo[f] = hit
    return hit


def _rewrite_suspendable(f: Formula) -> Formula:
    """Equivalent rewrites (infinite words) that give smaller automata, bottom-up on a
    formula in negation normal form (``s`` suspendable, see :func:`_is_suspendable`):

    - ``X s = F s = G s = s``;
    - under ``G``, a conjunct ``X F y`` is ``F y`` (``G(a & X F y) = G a & G F y``);
      under ``F``, a disjunct ``X G y`` is ``G y``;
    - ``G F (a & F y) = G F (a & X F y) = G F a & G F y``, ``G F (a & s) = G F a & s``,
      ``G F X y = G F y``; dually ``F G (a | G y) = F G a | F G y``, ``F G X y = F G y``;
    - ``F a | F b | s = F (a | b | s)`` (one eventuality instead of several);
      ``F G a & F G b = F G (a & b)``;
    - ``G a | (a U b) = a W b`` and ``F a & (a R b) = a M b``.
    """
    memo: dict = {}

    def susp(x):
        return _is_suspendable(x, memo)

    def strip_xf(ops, inner):  # X F y -> F y (under G), X G y -> G y (under F)
        return [x.operand if isinstance(x, Next) and isinstance(x.operand, inner) else x
                for x in ops]

    def gf(y: Formula) -> Formula:
        """G F y, with y's eventual conjuncts split out."""
        while isinstance(y, Next):
            y = y.operand
        ops = list(y.operands) if isinstance(y, And) else [y]
        out, rest = [], []
        for x in ops:
            if isinstance(x, Next) and isinstance(x.operand, Eventually):
                x = x.operand
            if isinstance(x, Eventually):
                out.append(gf(x.operand))
            elif susp(x):
                out.append(x)
            else:
                rest.append(x)
        if rest:
            out.append(Always(Eventually(and_(*rest))))
        return and_(*out)

    def fg(y: Formula) -> Formula:
        """F G y, with y's universal disjuncts split out."""
        while isinstance(y, Next):
            y = y.operand
        ops = list(y.operands) if isinstance(y, Or) else [y]
        out, rest = [], []
        for x in ops:
            if isinstance(x, Next) and isinstance(x.operand, Always):
                x = x.operand
            if isinstance(x, Always):
                out.append(fg(x.operand))
            elif susp(x):
                out.append(x)
            else:
                rest.append(x)
        if rest:
            out.append(Eventually(Always(or_(*rest))))
        return or_(*out)

    def build(g: Formula, kids: list) -> Formula:
        if not kids:
            return g
        if isinstance(g, Next):
            x = kids[0]
            return x if susp(x) else Next(x)
        if isinstance(g, Always):
            x = kids[0]
            if susp(x):
                return x
            if isinstance(x, Eventually):
                return gf(x.operand)
            if isinstance(x, Next) and isinstance(x.operand, Eventually):
                return gf(x.operand.operand)
            if isinstance(x, And):  # G (a & F y) = G a & G F y
                ops = strip_xf(x.operands, Eventually)
                ev = [gf(y.operand) for y in ops if isinstance(y, Eventually)]
                rest = [y for y in ops if not isinstance(y, Eventually)]
                return and_(*ev, Always(and_(*rest))) if ev else Always(and_(*ops))
            return Always(x)
        if isinstance(g, Eventually):
            x = kids[0]
            if susp(x):
                return x
            if isinstance(x, Always):
                return fg(x.operand)
            if isinstance(x, Next) and isinstance(x.operand, Always):
                return fg(x.operand.operand)
            if isinstance(x, Or):  # F (a | G y) = F a | F G y
                ops = strip_xf(x.operands, Always)
                un = [fg(y.operand) for y in ops if isinstance(y, Always)]
                rest = [y for y in ops if not isinstance(y, Always)]
                return or_(*un, Eventually(or_(*rest))) if un else Eventually(or_(*ops))
            return Eventually(x)
        if isinstance(g, Or):
            # G a | (a U b) = a W b
            alw = {x.operand: x for x in kids if isinstance(x, Always)}
            if alw:
                for x in kids:
                    if isinstance(x, Until) and x.left in alw:
                        kids = [y for y in kids if y is not x and y is not alw[x.left]]
                        kids.append(WeakUntil(x.left, x.right))
                        return build(g, kids)
            evs = [x for x in kids if isinstance(x, Eventually)]
            more = [x for x in kids if susp(x) and not isinstance(x, Eventually)]
            if evs and len(evs) + len(more) >= 2:
                rest = [x for x in kids if x not in evs and x not in more]
                inner = [x.operand for x in evs] + more
                return or_(Eventually(or_(*inner)), *rest)
            return or_(*kids)
        if isinstance(g, And):
            # F a & (a R b) = a M b
            evn = {x.operand: x for x in kids if isinstance(x, Eventually)}
            if evn:
                for x in kids:
                    if isinstance(x, Release) and x.left in evn:
                        kids = [y for y in kids if y is not x and y is not evn[x.left]]
                        kids.append(StrongRelease(x.left, x.right))
                        return build(g, kids)
            pers = [x for x in kids if isinstance(x, Eventually) and isinstance(x.operand, Always)]
            if len(pers) >= 2:
                rest = [x for x in kids if x not in pers]
                inner = [x.operand.operand for x in pers]  # type: ignore[attr-defined]
                return and_(Eventually(Always(and_(*inner))), *rest)
            return and_(*kids)
        if isinstance(g, Not):
            return g
        return type(g)(*kids)

    return simplify(fold(f, build))


def _formula_key(f: Formula):
    from ..logic.printing import to_string

    return (depth(f), to_string(f))


# -- simplification of automata -------------------------------------------------------------------
def _trim(n: int, edges: list[list[_Edge]], num_sets: int, init: int = 0, *, strip: bool = True):
    """Keep the states reachable from ``init`` that can reach an accepting cycle, renumbered
    breadth-first from ``init`` (which becomes 0); with ``strip``, marks on edges between
    components (which no cycle uses) dropped.  Returns ``(n, edges)``; an empty language gives one state without edges."""
    # reachable
    seen = {init}
    order = [init]
    for q in order:
        for t, _, _ in edges[q]:
            if t not in seen:
                seen.add(t)
                order.append(t)
    local = {q: i for i, q in enumerate(order)}
    m = len(order)
    succ = [[(local[t], mk) for t, _, mk in edges[q]] for q in order]
    comp, acc = _accepting_components(m, succ, num_sets)
    # live: can reach a state of an accepting component
    pred: list[list[int]] = [[] for _ in range(m)]
    for v in range(m):
        for t, _ in succ[v]:
            pred[t].append(v)
    live = [comp[v] in acc for v in range(m)]
    stack = [v for v in range(m) if live[v]]
    while stack:
        v = stack.pop()
        for u in pred[v]:
            if not live[u]:
                live[u] = True
                stack.append(u)
    if not live[0]:
        return 1, [[]]
    # breadth-first renumbering over live states
    new = {0: 0}
    bfs = [0]
    for v in bfs:
        for t, _ in succ[v]:
            if live[t] and t not in new:
                new[t] = len(bfs)
                bfs.append(t)
    out: list[list[_Edge]] = []
    empty: frozenset = frozenset()
    for v in bfs:
        q = order[v]
        row = []
        for (t, g, mk), (lt, _) in zip(edges[q], succ[v]):
            if live[lt]:
                row.append((new[lt], g, mk if not strip or comp[lt] == comp[v] else empty))
        out.append(row)
    return len(bfs), out


def _simplify_sets(n: int, edges: list[list[_Edge]], num_sets: int):
    """Remove sets on every edge of every cycle, merge sets with the same edges."""
    comp = scc_numbers(n, [[t for t, _, _ in row] for row in edges])
    internal = [(q, i) for q in range(n) for i, (t, _, _) in enumerate(edges[q])
                if comp[t] == comp[q]]
    members = [frozenset(e for e in internal if k in edges[e[0]][e[1]][2]) for k in range(num_sets)]
    everywhere = frozenset(internal)
    keep: dict[frozenset, int] = {}
    mapping: dict[int, int] = {}
    for k in range(num_sets):
        if members[k] == everywhere:
            continue
        if members[k] not in keep:
            keep[members[k]] = len(keep)
        mapping[k] = keep[members[k]]
    if len(keep) == num_sets:
        return edges, num_sets
    out = [[(t, g, frozenset(mapping[k] for k in mk if k in mapping)) for t, g, mk in row]
           for row in edges]
    return out, len(keep)


def _merge_bisimilar(b: BDD, n: int, edges: list[list[_Edge]], state_marks=None):
    """Quotient by bisimulation (guards merged per (class of target, marks)).
    Returns ``(n, edges)`` with the initial state's class first, breadth-first."""
    block = [0] * n if state_marks is None else None
    if block is None:
        ids: dict = {}
        block = [ids.setdefault(state_marks[q], len(ids)) for q in range(n)]
    nblocks = len(set(block))
    while True:
        sigs: dict = {}
        new = []
        for q in range(n):
            grouped: dict[tuple[int, frozenset], int] = {}
            for t, g, mk in edges[q]:
                key = (block[t], mk)
                grouped[key] = b.or_(grouped.get(key, 0), g)
            sig = (block[q], frozenset(grouped.items()))
            new.append(sigs.setdefault(sig, len(sigs)))
        block = new
        if len(sigs) == nblocks:
            break
        nblocks = len(sigs)
    # quotient, numbered breadth-first from the initial state's block
    rep: dict[int, int] = {}
    for q in range(n):
        rep.setdefault(block[q], q)
    num = {block[0]: 0}
    bfs = [block[0]]
    rows: list[list[_Edge]] = []
    for c in bfs:
        q = rep[c]
        grouped2: dict[tuple[int, frozenset], int] = {}
        for t, g, mk in edges[q]:
            key = (block[t], mk)
            grouped2[key] = b.or_(grouped2.get(key, 0), g)
        row = []
        for (tc, mk), g in grouped2.items():
            if tc not in num:
                num[tc] = len(bfs)
                bfs.append(tc)
            row.append((num[tc], g, mk))
        rows.append(row)
    return len(bfs), rows


def _degeneralize(n: int, edges: list[list[_Edge]], num_sets: int):
    """Per-component counter degeneralization to state-based Büchi (a component is
    entered at the level of an existing copy of the state when there is one).
    Returns ``(n, edges, init)`` with marks ``{0}`` on the edges leaving accepting states."""
    comp = scc_numbers(n, [[t for t, _, _ in row] for row in edges])
    internal: dict[int, list[frozenset]] = {}
    for q in range(n):
        for t, _, mk in edges[q]:
            if comp[t] == comp[q]:
                internal.setdefault(comp[q], []).append(mk)
    full = frozenset(range(num_sets))
    relevant: dict[int, list[int]] = {}
    for c, marks in internal.items():
        union = frozenset().union(*marks)
        if union >= full:  # accepting component: the sets not on all of its internal edges
            relevant[c] = [k for k in range(num_sets) if not all(k in mk for mk in marks)]

    index: dict[tuple[int, int], int] = {}
    states: list[tuple[int, int]] = []
    first_level: dict[int, int] = {}

    def entry(q: int) -> int:
        # entering a component: any level is right (only the limit counts); reuse the
        # level of a copy of q that exists already, else start at the accepting level
        hit = first_level.get(q)
        if hit is not None:
            return hit
        r = relevant.get(comp[q])
        return len(r) if r is not None else 0

    def get(q: int, level: int) -> int:
        key = (q, level)
        v = index.get(key)
        if v is None:
            v = index[key] = len(states)
            states.append(key)
            first_level.setdefault(q, level)
        return v

    get(0, entry(0))
    rows: list[list[tuple[int, int]]] = []  # (target, guard); marks added below
    k = 0
    while k < len(states):
        q, level = states[k]
        k += 1
        c = comp[q]
        rel = relevant.get(c)
        row = []
        for t, g, mk in edges[q]:
            if comp[t] != c:
                row.append((get(t, entry(t)), g))
            elif rel is None:
                row.append((get(t, 0), g))
            else:
                r = len(rel)
                lv = 0 if level == r else level
                while lv < r and rel[lv] in mk:
                    lv += 1
                row.append((get(t, lv), g))
        rows.append(row)
    acc = [relevant.get(comp[q]) is not None and level == len(relevant[comp[q]])
           for q, level in states]
    one, none = frozenset((0,)), frozenset[int]()
    out = [[(t, g, one if acc[v] else none) for t, g in rows[v]] for v in range(len(states))]
    return len(states), out, 0


#: direct simulation is computed when states x edges is at most this (its cost grows with
#: the pairs of states times their edges)
_SIMULATION_BUDGET = 100_000


def _direct_simulation(b: BDD, n: int, edges: list[list[_Edge]]) -> list[set[int]]:
    """``sim[q]``: the states ``r`` that directly simulate ``q`` (every edge
    ``q -a,m-> q'`` is matched by an edge ``r -a,m'-> r'`` with ``m <= m'`` and ``r'``
    simulating ``q'``); the greatest such relation, by refinement."""
    enabled = [0] * n
    for q in range(n):
        for _, g, _ in edges[q]:
            enabled[q] = b.or_(enabled[q], g)
    # r can simulate q only if r reads every letter q reads
    sim = [{r for r in range(n) if b.and_(enabled[q], b.not_(enabled[r])) == 0}
           for q in range(n)]
    changed = True
    while changed:
        changed = False
        for q in range(n):
            out_q = edges[q]
            for r in list(sim[q]):
                if r == q:
                    continue
                out_r = edges[r]
                for t, g, m in out_q:
                    cover = 0
                    st = sim[t]
                    for t2, g2, m2 in out_r:
                        if t2 in st and m <= m2:
                            cover = b.or_(cover, g2)
                    if b.and_(g, b.not_(cover)) != 0:
                        sim[q].discard(r)
                        changed = True
                        break
    return sim


def _reduce_by_simulation(b: BDD, n: int, edges: list[list[_Edge]]):
    """Merge the states that simulate each other (direct simulation), then remove the
    letters of an edge that an edge to a state simulating its target, with at least its
    marks, also reads ("little brothers").  Both preserve the language."""
    if n < 2 or n * sum(map(len, edges)) > _SIMULATION_BUDGET:
        return n, edges
    sim = _direct_simulation(b, n, edges)
    cls = list(range(n))
    for q in range(n):
        for r in sim[q]:
            if r < cls[q] and q in sim[r]:
                cls[q] = r
    ids = {c: i for i, c in enumerate(sorted(set(cls)))}
    k = len(ids)
    rep = [0] * k
    for q in range(n - 1, -1, -1):
        rep[ids[cls[q]]] = q
    csim = [{ids[cls[r]] for r in sim[rep[c]]} for c in range(k)]
    out: list[list[_Edge]] = []
    for c in range(k):
        grouped: dict[tuple[int, frozenset], int] = {}
        for q in range(n):
            if ids[cls[q]] != c:
                continue
            for t, g, m in edges[q]:
                key = (ids[cls[t]], m)
                grouped[key] = b.or_(grouped.get(key, 0), g)
        row = list(grouped.items())
        pruned = []
        for (t1, m1), g1 in row:
            for (t2, m2), g2 in row:
                if (t2, m2) != (t1, m1) and m1 <= m2 and t2 in csim[t1]:
                    g1 = b.and_(g1, b.not_(g2))
            if g1 != 0:
                pruned.append((t1, g1, m1))
        out.append(pruned)
    # the initial state's class first
    c0 = ids[cls[0]]
    if c0 != 0:
        perm = [c0] + [c for c in range(k) if c != c0]
        new = {c: i for i, c in enumerate(perm)}
        out = [[(new[t], g, m) for t, g, m in out[c]] for c in perm]
    return k, out


def _finish(b: BDD, n: int, edges: list[list[_Edge]], num_sets: int, *, state_based: bool):
    """Trim, merge bisimilar states, reduce by direct simulation, trim again."""
    strip = not state_based
    n, edges = _trim(n, edges, num_sets, strip=strip)
    for _ in range(3):
        before = (n, sum(map(len, edges)))
        if state_based:
            n, edges = _merge_bisimilar(b, n, edges, marks_of_states(n, edges))
        else:
            n, edges = _merge_bisimilar(b, n, edges)
        n, edges = _reduce_by_simulation(b, n, edges)
        n, edges = _trim(n, edges, num_sets, strip=strip)
        if (n, sum(map(len, edges))) == before:
            break
    marks = marks_of_states(n, edges) if state_based else [frozenset()] * n
    return n, tuple(tuple(r) for r in edges), tuple(marks)


def translate_buchi(formula: Formula | str, *, state_based: bool = True,
                    max_states: int = DEFAULT_MAX_STATES) -> BuchiAutomaton:
    """A Büchi automaton of ``formula`` (any LTL formula, infinite words).

    Parameters
    ----------
    formula : Formula or str
        The formula (text in Spot syntax is parsed with :func:`ltlplan.logic.parse`).
    state_based : bool
        True (default): a state-based Büchi automaton (one acceptance set, accepting
        states; what ``ltl2tgba -B`` gives).  False: a transition-based generalized Büchi
        automaton (one set per eventuality that matters; smaller).
    max_states : int
        Stop with :class:`~ltlplan.errors.AutomatonTooLargeError` when the construction
        needs more states than this.

    Returns
    -------
    BuchiAutomaton

    Raises
    ------
    AutomatonTooLargeError
        More than ``max_states`` states.
    InvalidArgumentError
        A formula nested deeper than 400 operators.

    Examples
    --------
    >>> [translate_buchi(f).num_states for f in ("G F a", "F G a", "G (a -> F b)")]
    [2, 2, 2]
    >>> a = translate_buchi("G F a & G F b", state_based=False)
    >>> a.num_states, a.num_sets
    (1, 2)
    >>> translate_buchi("a U b").accepts_lasso([{"a"}, {"b"}], [set()])
    True
    """
    f = as_formula(formula, "translate_buchi")
    if not isinstance(max_states, int) or isinstance(max_states, bool) or max_states < 1:
        raise InvalidArgumentError(f"max_states must be a positive integer, got {max_states!r}")
    d = depth(f)
    if d > _MAX_DEPTH:
        raise InvalidArgumentError(f"the formula is nested {d} operators deep; the Büchi "
                                   f"translator handles up to {_MAX_DEPTH}")
    atoms = tuple(sorted(_atoms_of(f), key=natural_key))
    g = _rewrite_suspendable(simplify(nnf(f)))
    tr = _Translator(atoms, max_states)
    n, edges, num_sets = tr.build(g)
    b = tr.b
    n, edges = _trim(n, edges, num_sets)
    edges, num_sets = _simplify_sets(n, edges, num_sets)
    n, edges = _merge_bisimilar(b, n, edges)
    n, edges = _reduce_by_simulation(b, n, edges)
    n, edges = _trim(n, edges, num_sets)
    edges, num_sets = _simplify_sets(n, edges, num_sets)
    if state_based:
        n, edges, _ = _degeneralize(n, edges, num_sets)
        n, fedges, marks = _finish(b, n, edges, 1, state_based=True)
        num_sets = 1
    else:
        n, fedges, marks = _finish(b, n, edges, num_sets, state_based=False)
    return BuchiAutomaton(atoms=atoms, num_states=n, num_sets=num_sets, state_based=state_based,
                          formula=f, _bdd=b, _edges=fedges, _state_marks=marks)
