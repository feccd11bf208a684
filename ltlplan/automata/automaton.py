"""The deterministic finite automaton of good (or bad) prefixes.

An :class:`Automaton` is immutable.  Its transition function is stored as a
*shared multi-terminal decision diagram*: every state has a root, every
internal node tests one atom, and the leaves are states.  Reading a letter is
a walk from the state's root down to a leaf (at most one test per atom), so
the automaton never enumerates the ``2**len(atoms)`` letters.  Edge guards
(Boolean formulas over the atoms) are derived from the diagram on demand and
kept small (an irredundant sum of products).

Conventions
-----------
- States are the integers ``0 .. num_states - 1``; the initial state is ``0``;
  the others are numbered in breadth-first order from it, the successors of a
  state taken in the order of the smallest letter leading to each (letters
  compared as bit strings over the atoms in natural order, ``p2`` before
  ``p10``, an absent atom before a present one).  The numbering depends only
  on the automaton, not on how the formula was written: ``F a & F b`` and
  ``F b & F a`` give equal automata.
- The automaton is *complete*: every state has a successor for every letter.
  The rejecting sink (the state from which nothing is accepted any more) is a
  state like any other and is **counted** in :attr:`num_states` when it
  exists; :attr:`rejecting_sink` names it.
- A letter is the set of atoms that are true; atoms not in :attr:`atoms` are
  ignored, missing atoms are false.

Examples
--------
>>> from ltlplan.logic.syntax import Atom, Eventually, and_
>>> from ltlplan.automata import translate
>>> a = translate(and_(Eventually(Atom("p1")), Eventually(Atom("p2"))))
>>> a.num_states, a.initial, a.atoms
(4, 0, ('p1', 'p2'))
>>> a.accepts([{"p1"}, {"p2", "other"}])
True
>>> a.step(0, {"p1", "p2"}) == a.sink
True
"""

from __future__ import annotations

import json
import json.encoder
from dataclasses import dataclass, field
from typing import Any, Iterable, Iterator, Sequence

from ..errors import InvalidArgumentError, LTLSyntaxError
from ..logic.parser import parse
from ..logic.printing import to_string
from ..logic.syntax import Atom, FALSE, Formula, Not, TRUE, and_, or_
from ._hoa import read_hoa
from ._minimize import canonical_diagram, intern_node, quotient, refine
from .bdd import BDD

__all__ = ["Automaton"]

Letter = Iterable[str]


def _letter(letter) -> set | frozenset:
    if isinstance(letter, (set, frozenset)):
        return letter
    if isinstance(letter, str):
        raise TypeError(f"a letter is a set of atom names, e.g. {{{letter!r}}}, not a str")
    return set(letter)


def _atom_text(name: str) -> str:
    if name and (name[0].islower() or name[0] == "_") and all(c.isalnum() or c == "_" for c in name) \
            and name not in ("true", "false", "xor") and not _is_operator_word(name):
        return name
    return json.dumps(name)


#: a str as a JSON (and DOT) string literal, non-ASCII kept (the C encoder of json)
_quote = json.encoder.encode_basestring


def _is_operator_word(name: str) -> bool:
    return name in ("X", "F", "G", "U", "R", "W", "M", "V")


@dataclass(frozen=True, eq=False)
class Automaton:
    """A complete deterministic automaton of good or bad prefixes (immutable).

    Build one with :func:`ltlplan.translate` (or :meth:`from_json`); do not
    call the constructor yourself.  States are the integers ``0 .. n-1``,
    ``0`` is initial, the others in breadth-first order (deterministic; see the
    module's Conventions); the automaton is complete and the rejecting sink,
    when there is one, is counted in :attr:`num_states`.

    Attributes
    ----------
    atoms : tuple of str
        The atoms of the formula, sorted.
    num_states : int
        Number of states, the rejecting sink included when there is one.
    initial : int
        Always ``0``.
    accepting : frozenset of int
        The accepting states.  For a minimal good-prefix automaton this is a
        single accepting sink (or empty when no prefix is good).
    prefixes : {"good", "bad"}
        ``"good"``: accepts the good prefixes of a co-safe :attr:`formula`.
        ``"bad"``: accepts the bad prefixes of a safe :attr:`formula`.
    formula : Formula or None
        The source formula (as given, not normalised); None for an automaton read
        with :meth:`from_hoa` whose ``name:`` is not a formula.

    Examples
    --------
    >>> from ltlplan.logic.syntax import Atom, Always
    >>> from ltlplan.automata import translate
    >>> bad = translate(Always(Atom("p")), prefixes="bad")
    >>> bad.num_states, bad.accepts([{"p"}, set()]), bad.accepts([{"p"}])
    (2, True, False)
    """

    atoms: tuple[str, ...]
    num_states: int
    accepting: frozenset[int]
    prefixes: str
    formula: Formula | None
    #: atom of each diagram level (the diagram's variable order)
    _order: tuple[str, ...] = field(repr=False)
    #: internal diagram nodes ``(level, lo, hi)``; a reference ``r >= 0`` is a node,
    #: ``r < 0`` is the leaf state ``~r``
    _nodes: tuple[tuple[int, int, int], ...] = field(repr=False)
    #: root reference of each state
    _roots: tuple[int, ...] = field(repr=False)
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    initial = 0

    # -- basic queries ----------------------------------------------------------------------
    @property
    def states(self) -> range:
        """All states, ``range(num_states)``."""
        return range(self.num_states)

    def __repr__(self) -> str:
        return (f"Automaton(prefixes={self.prefixes!r}, num_states={self.num_states}, "
                f"atoms={self.atoms!r}, accepting={sorted(self.accepting)!r})")

    def _check_state(self, q: int) -> None:
        if not (isinstance(q, int) and 0 <= q < self.num_states):
            raise InvalidArgumentError(f"no state {q!r}: states are 0..{self.num_states - 1}")

    def step(self, state: int, letter: Letter) -> int:
        """The successor of ``state`` on ``letter`` (the set of true atoms).

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> a = translate(Eventually(Atom("p")))
        >>> a.step(0, []), a.step(0, ["p", "q"])
        (0, 1)
        """
        self._check_state(state)
        return self._step(state, _letter(letter))

    def _step(self, state: int, letter) -> int:
        nodes, order = self._nodes, self._order
        r = self._roots[state]
        while r >= 0:
            level, lo, hi = nodes[r]
            r = hi if order[level] in letter else lo
        return ~r

    def run(self, word: Iterable[Letter], state: int = 0) -> int:
        """The state reached from ``state`` after reading ``word``.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> translate(Eventually(Atom("p"))).run([set(), {"p"}])
        1
        """
        self._check_state(state)
        if isinstance(word, str):
            raise TypeError("a word is a sequence of letters (sets of atom names), not a str")
        for letter in word:
            state = self._step(state, _letter(letter))
        return state

    def accepts(self, word: Iterable[Letter]) -> bool:
        """Whether the finite ``word`` (a sequence of letters) is accepted.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> a = translate(Eventually(Atom("p")))
        >>> a.accepts([]), a.accepts([set(), {"p"}])
        (False, True)
        """
        return self.run(word) in self.accepting

    def successors(self, state: int) -> tuple[int, ...]:
        """The distinct successors of ``state``, in the numbering order.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> translate(Eventually(Atom("p"))).successors(0)
        (0, 1)
        """
        self._check_state(state)
        return tuple(t for t, _ in self._edges_of(state))

    def is_sink(self, state: int) -> bool:
        """Whether every letter leads from ``state`` back to itself.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> a = translate(Eventually(Atom("p")))
        >>> a.is_sink(0), a.is_sink(1)
        (False, True)
        """
        self._check_state(state)
        return self._roots[state] == ~state

    @property
    def sink(self) -> int | None:
        """The accepting sink (reached exactly by the accepted words), or None.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> translate(Eventually(Atom("p"))).sink
        1
        """
        for q in sorted(self.accepting):
            if self._roots[q] == ~q:
                return q
        return None

    accepting_sink = sink

    @property
    def rejecting_sink(self) -> int | None:
        """The rejecting sink (nothing is accepted from it any more), or None.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Until
        >>> from ltlplan.automata import translate
        >>> a = translate(Until(Atom("a"), Atom("b")))
        >>> a.num_states, a.rejecting_sink
        (3, 1)
        """
        for q in range(self.num_states):
            if q not in self.accepting and self._roots[q] == ~q:
                return q
        return None

    # -- guards -----------------------------------------------------------------------------
    # A guard is a list of cubes; a cube is a tuple of literal codes ``2 * level + positive``
    # in level order (the diagram's atom order, natural: p2 before p10).  The edges of a
    # state come from one walk of its diagram: a target reached by one path has that
    # path's cube as its guard (a cube is its own irredundant cover); a target reached by
    # several paths gets the irredundant cover of their union.  Nothing is enumerated
    # per letter, and the streaming writers keep nothing once a state is written.
    def _bdd(self) -> BDD:
        b = self._cache.get("bdd")
        if b is None:
            b = self._cache["bdd"] = BDD()
        return b

    def _compute_edges(self, state: int) -> list[tuple[int, list[tuple[int, ...]]]]:
        """``[(target, cubes)]`` of ``state`` in the numbering order (uncached)."""
        nodes = self._nodes
        groups: dict[int, list[tuple[int, ...]]] = {}
        lits: list[int] = []
        root = self._roots[state]
        if len(self._order) < 400:  # a path tests each atom at most once: recursion is safe
            def walk(r: int) -> None:
                if r < 0:
                    g = groups.get(~r)
                    if g is None:
                        groups[~r] = [tuple(lits)]
                    else:
                        g.append(tuple(lits))
                    return
                level, lo, hi = nodes[r]
                lits.append(2 * level)
                walk(lo)
                lits[-1] = 2 * level + 1
                walk(hi)
                lits.pop()

            walk(root)
        else:
            stack = [(root, 0, -1)]
            while stack:
                r, n, lit = stack.pop()
                del lits[n:]
                if lit >= 0:
                    lits.append(lit)
                if r < 0:
                    groups.setdefault(~r, []).append(tuple(lits))
                    continue
                level, lo, hi = nodes[r]
                k = len(lits)
                stack.append((hi, k, 2 * level + 1))
                stack.append((lo, k, 2 * level))
        return [(t, cubes if len(cubes) == 1 else self._merge(cubes))
                for t, cubes in groups.items()]

    def _paths(self, state: int, pieces: list[str]) -> dict[int, list[str]]:
        """Each target of ``state`` -> its paths in the diagram, each written as the
        concatenation of ``pieces[code]`` along the path (in the order of
        :meth:`_compute_edges`).  The writers use it to build a guard's text while walking,
        one string concatenation per diagram node, instead of joining literals per edge."""
        nodes = self._nodes
        groups: dict[int, list[str]] = {}
        root = self._roots[state]
        if root < 0:
            groups[~root] = [""]
        elif len(self._order) < 400:  # a path tests each atom at most once: recursion is safe
            get = groups.get

            def walk(r: int, text: str) -> None:  # leaves handled here: half as many calls
                level, lo, hi = nodes[r]
                low = text + pieces[2 * level]
                if lo >= 0:
                    walk(lo, low)
                else:
                    g = get(~lo)
                    if g is None:
                        groups[~lo] = [low]
                    else:
                        g.append(low)
                high = text + pieces[2 * level + 1]
                if hi >= 0:
                    walk(hi, high)
                else:
                    g = get(~hi)
                    if g is None:
                        groups[~hi] = [high]
                    else:
                        g.append(high)

            walk(root, "")
        else:
            stack = [(root, "")]
            while stack:
                r, text = stack.pop()
                if r < 0:
                    groups.setdefault(~r, []).append(text)
                    continue
                level, lo, hi = nodes[r]
                stack.append((hi, text + pieces[2 * level + 1]))
                stack.append((lo, text + pieces[2 * level]))
        return groups

    def _labels(self, state: int, style: str) -> Iterator[tuple[int, str]]:
        """``(target, guard text)`` of the edges of ``state`` in the order of
        :meth:`_compute_edges`; ``style`` ``"text"`` (``p & !q``, as :meth:`label`) or
        ``"hoa"`` (``0&!1``).  A target reached by one path gets the path's literals as
        the walk joined them; the others their merged cover."""
        key = ("pieces", style)
        pieces = self._cache.get(key)
        if pieces is None:
            sep = " & " if style == "text" else "&"
            pieces = self._cache[key] = [sep + x for x in self._literals(style)]
        cut, true = (3, "true") if style == "text" else (1, "t")
        edges = None
        for t, paths in self._paths(state, pieces).items():
            if len(paths) == 1:
                yield t, paths[0][cut:] if paths[0] else true
            else:
                if edges is None:
                    edges = dict(self._compute_edges(state))
                lits = self._literals(style)
                yield t, (self._text_of if style == "text" else self._hoa_of)(edges[t], lits)

    def _merge(self, cubes: list[tuple[int, ...]]) -> list[tuple[int, ...]]:
        """The irredundant cover of a union of disjoint path cubes, sorted."""
        b = self._bdd()
        g = 0
        for cube in cubes:
            c = 1
            for code in reversed(cube):
                c = b.mk(code >> 1, 0, c) if code & 1 else b.mk(code >> 1, c, 0)
            g = b.or_(g, c)
        cover = [tuple(2 * v + int(pos) for v, pos in cube) for cube in b.isop(g)]
        return sorted(cover, key=lambda c: (len(c), c))

    def _edges_of(self, state: int) -> list[tuple[int, list[tuple[int, ...]]]]:
        """Cached :meth:`_compute_edges` (for the query methods; writers do not cache)."""
        key = ("e", state)
        hit = self._cache.get(key)
        if hit is None:
            hit = self._cache[key] = self._compute_edges(state)
        return hit

    def _guard_of(self, source: int, target: int) -> list[tuple[int, ...]] | None:
        for t, cubes in self._edges_of(source):
            if t == target:
                return cubes
        return None

    def _literals(self, style: str) -> list[str]:
        """Text of each literal code: ``"text"`` (``p``, ``!p``) or ``"hoa"`` (``0``, ``!0``)."""
        key = ("lits", style)
        hit = self._cache.get(key)
        if hit is None:
            if style == "hoa":
                index = {a: i for i, a in enumerate(self.atoms)}
                names = [str(index[a]) for a in self._order]
            elif style == "json":
                names = list(self._order)
            else:
                names = [_atom_text(a) for a in self._order]
            hit = self._cache[key] = [x for name in names for x in ("!" + name, name)]
        return hit

    @staticmethod
    def _text_of(cubes: list[tuple[int, ...]], lits: list[str]) -> str:
        if not cubes:
            return "false"
        if len(cubes) == 1:
            cube = cubes[0]
            return " & ".join(map(lits.__getitem__, cube)) if cube else "true"
        return " | ".join([f"({' & '.join(map(lits.__getitem__, cube))})" if len(cube) > 1
                           else lits[cube[0]] for cube in cubes])

    @staticmethod
    def _hoa_of(cubes: list[tuple[int, ...]], lits: list[str]) -> str:
        if not cubes:
            return "f"
        if cubes == [()]:
            return "t"
        return " | ".join(["&".join(map(lits.__getitem__, cube)) for cube in cubes])

    def _formula_of(self, cubes: list[tuple[int, ...]]) -> Formula:
        order = self._order
        return or_(*[and_(*[Atom(order[c >> 1]) if c & 1 else Not(Atom(order[c >> 1]))
                            for c in cube]) for cube in cubes])

    def guard(self, source: int, target: int) -> Formula:
        """The letters leading from ``source`` to ``target``, as a formula over the atoms.

        ``FALSE`` when there is no such edge.  Guards of the edges leaving a
        state are pairwise disjoint and their disjunction is ``TRUE``.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> a = translate(Eventually(Atom("p")))
        >>> a.guard(0, 1), a.guard(0, 0), a.guard(1, 0)
        (Atom(name='p'), Not(operand=Atom(name='p')), Const(value=False))
        """
        self._check_state(source)
        self._check_state(target)
        cubes = self._guard_of(source, target)
        return FALSE if cubes is None else self._formula_of(cubes)

    def label(self, source: int, target: int) -> str:
        """The guard of ``source -> target`` as text (``"false"`` if no edge).

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> translate(Eventually(Atom("p"))).label(0, 0)
        '!p'
        """
        self._check_state(source)
        self._check_state(target)
        cubes = self._guard_of(source, target)
        return "false" if cubes is None else self._text_of(cubes, self._literals("text"))

    def edges(self, state: int | None = None) -> Iterator[tuple[int, int, Formula]]:
        """The edges ``(source, target, guard)``, of one state or of all, in order.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> [(s, t) for s, t, g in translate(Eventually(Atom("p"))).edges()]
        [(0, 0), (0, 1), (1, 1)]
        """
        sources: Sequence[int] = self.states if state is None else (state,)
        for q in sources:
            self._check_state(q)
            for s, cubes in self._edges_of(q):
                yield q, s, self._formula_of(cubes)

    @property
    def num_edges(self) -> int:
        """Number of edges (pairs of states joined by at least one letter)."""
        n = self._cache.get("num_edges")
        if n is None:
            n = 0
            nodes = self._nodes
            mark = [-1] * len(nodes)  # mark[r] == q: node r seen in state q's diagram
            for q in range(self.num_states):
                r0 = self._roots[q]
                if r0 < 0:
                    n += 1
                    continue
                seen: set[int] = set()
                stack = [r0]
                mark[r0] = q
                pop, push, add = stack.pop, stack.append, seen.add
                while stack:
                    _, lo, hi = nodes[pop()]
                    if lo < 0:
                        add(lo)
                    elif mark[lo] != q:
                        mark[lo] = q
                        push(lo)
                    if hi < 0:
                        add(hi)
                    elif mark[hi] != q:
                        mark[hi] = q
                        push(hi)
                n += len(seen)
            self._cache["num_edges"] = n
        return n

    # -- export -----------------------------------------------------------------------------
    def to_networkx(self):
        """A plain ``networkx.DiGraph`` of the automaton.

        Node attribute ``accepting`` (bool); edge attributes ``guard``
        (Formula) and ``label`` (str); graph attributes ``initial`` (int),
        ``atoms`` (tuple of str) and ``prefixes`` (str).

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> g = translate(Eventually(Atom("p"))).to_networkx()
        >>> g.graph["initial"], g.nodes[1]["accepting"], g.edges[0, 1]["label"]
        (0, True, 'p')
        """
        import networkx as nx

        g = nx.DiGraph(initial=self.initial, atoms=self.atoms, prefixes=self.prefixes)
        for q in self.states:
            g.add_node(q, accepting=q in self.accepting)
        lits = self._literals("text")
        for q in self.states:
            for s, cubes in self._compute_edges(q):
                g.add_edge(q, s, guard=self._formula_of(cubes), label=self._text_of(cubes, lits))
        return g

    def to_hoa(self, name: str | None = None) -> str:
        """The automaton in the Hanoi Omega-Automata format (HOA v1).

        - ``prefixes="good"``: a deterministic, complete, *terminal* Büchi
          automaton of the co-safe formula: the accepting sink carries the
          acceptance mark ``{0}`` (``Acceptance: 1 Inf(0)``).
        - ``prefixes="bad"``: a deterministic *monitor* of the safe formula
          (``Acceptance: 0 t``) over the states that are not bad: the bad
          sink is left out, so a missing edge means a bad prefix.

        State names ``"qN"`` are the automaton's state numbers.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> print(translate(Eventually(Atom("p"))).to_hoa())  # doctest: +NORMALIZE_WHITESPACE
        HOA: v1
        name: "good prefixes of F p"
        States: 2
        Start: 0
        AP: 1 "p"
        acc-name: Buchi
        Acceptance: 1 Inf(0)
        properties: trans-labels explicit-labels state-acc deterministic complete terminal
        --BODY--
        State: 0 "q0"
        [!0] 0
        [0] 1
        State: 1 "q1" {0}
        [t] 1
        --END--
        """
        return "".join(line + "\n" for line in self.iter_hoa(name))

    def iter_hoa(self, name: str | None = None) -> Iterator[str]:
        """The text of :meth:`to_hoa` in pieces (lines, or one state's lines), no newline at the end.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> list(translate(Eventually(Atom("p"))).iter_hoa())[-2:]
        ['State: 1 "q1" {0}\\n[t] 1', '--END--']
        """
        text = _formula_text(self.formula)
        if self.prefixes == "good":
            keep = list(self.states)
        else:
            keep = [q for q in self.states if q not in self.accepting]
        index = {q: i for i, q in enumerate(keep)}
        title = name if name is not None else (
            f"good prefixes of {text}" if self.prefixes == "good" else f"monitor of {text}")
        yield "HOA: v1"
        yield f"name: {json.dumps(title, ensure_ascii=False)}"
        yield f"States: {len(keep)}"
        if keep and 0 in index:
            yield "Start: 0"
        yield f"AP: {len(self.atoms)}" + "".join(" " + json.dumps(a, ensure_ascii=False)
                                                 for a in self.atoms)
        if self.prefixes == "good":
            yield "acc-name: Buchi"
            yield "Acceptance: 1 Inf(0)"
            yield "properties: trans-labels explicit-labels state-acc deterministic complete terminal"
        else:
            complete = len(keep) == self.num_states
            yield "acc-name: all"
            yield "Acceptance: 0 t"
            yield ("properties: trans-labels explicit-labels state-acc deterministic"
                   + (" complete" if complete else ""))
        yield "--BODY--"
        labels = self._labels
        for q in keep:
            mark = " {0}" if (self.prefixes == "good" and q in self.accepting) else ""
            block = [f'State: {index[q]} "q{q}"{mark}']
            if len(keep) == self.num_states:  # every state kept, numbers unchanged
                block += [f"[{g}] {s}" for s, g in labels(q, "hoa")]
            else:
                block += [f"[{g}] {index[s]}" for s, g in labels(q, "hoa") if s in index]
            yield "\n".join(block)  # one state per piece: fewer, larger writes
        yield "--END--"

    def to_dot(self) -> str:
        """The automaton in Graphviz DOT (accepting states double-circled).

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> print(translate(Eventually(Atom("p"))).to_dot())
        digraph automaton {
          rankdir=LR;
          node [shape=circle];
          init [shape=point, label=""];
          init -> 0;
          0 [label="0"];
          1 [label="1", shape=doublecircle];
          0 -> 0 [label="!p"];
          0 -> 1 [label="p"];
          1 -> 1 [label="true"];
        }
        """
        return "\n".join(self.iter_dot())

    def iter_dot(self) -> Iterator[str]:
        """The text of :meth:`to_dot` in pieces (lines, or the edges of one state)."""
        yield from ("digraph automaton {", "  rankdir=LR;", "  node [shape=circle];",
                    '  init [shape=point, label=""];', "  init -> 0;")
        for q in self.states:
            extra = ", shape=doublecircle" if q in self.accepting else ""
            yield f'  {q} [label="{q}"{extra}];'
        labels = self._labels
        quote = _quote
        for q in self.states:
            yield "\n".join([f"  {q} -> {s} [label={quote(g)}];" for s, g in labels(q, "text")])
        yield "}"

    def _state_dict(self, q: int, edges, text_lits: list[str], json_lits: list[str]) -> dict:
        text_of = self._text_of
        return {"id": q, "accepting": q in self.accepting,
                "edges": [{"to": s, "guard": text_of(cubes, text_lits),
                           "cubes": [[json_lits[c] for c in cube] for cube in cubes]}
                          for s, cubes in edges]}

    def _header_dict(self) -> dict[str, Any]:
        return {"format": "ltlplan-automaton", "version": 1, "prefixes": self.prefixes,
                "formula": None if self.formula is None else _formula_text(self.formula),
                "atoms": list(self.atoms),
                "initial": self.initial, "num_states": self.num_states,
                "order": list(self._order)}

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready description (see :meth:`to_json`)."""
        tl, jl = self._literals("text"), self._literals("json")
        states = [self._state_dict(q, self._compute_edges(q), tl, jl) for q in self.states]
        return {**self._header_dict(), "states": states}

    def to_json(self, indent: int | None = None) -> str:
        """The automaton as JSON text; :meth:`from_json` reads it back.

        Each edge carries its guard as text and as a list of cubes (each a
        list of literals ``"p"`` / ``"!p"``); ``from_json`` uses the cubes.

        Examples
        --------
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import Automaton, translate
        >>> a = translate(Eventually(Atom("p")))
        >>> b = Automaton.from_json(a.to_json())
        >>> b == a, b.accepts([{"p"}])
        (True, True)
        """
        return json.dumps(self.to_dict(), indent=indent, ensure_ascii=False)

    def iter_json(self) -> Iterator[str]:
        """The JSON document of :meth:`to_json` as lines, one state per line.

        The same document (``json.loads`` gives what :meth:`to_dict` gives),
        written without holding it in memory: the header indented, each state
        on one compact line.

        Examples
        --------
        >>> import json
        >>> from ltlplan.logic.syntax import Atom, Eventually
        >>> from ltlplan.automata import translate
        >>> a = translate(Eventually(Atom("p")))
        >>> json.loads("\\n".join(a.iter_json())) == a.to_dict()
        True
        """
        head = json.dumps(self._header_dict(), indent=2, ensure_ascii=False)
        yield head[:-2] + ","  # drop the closing "\n}"
        yield '  "states": ['
        tl = self._literals("text")
        jl = [_quote(x) for x in self._literals("json")]
        text_of, quote, accepting = self._text_of, _quote, self.accepting
        # atoms written as themselves in a guard and in JSON (identifiers: every parsed
        # formula's): a path's cube is written as its JSON list while the diagram is walked,
        # and its guard text is that list with `", "` read as ` & `
        plain = all(_atom_text(x) == x for x in self._order)
        pieces = [", " + x for x in jl]
        last = self.num_states - 1

        def record(s: int, cubes: list[tuple[int, ...]]) -> str:
            return (f'{{"to": {s}, "guard": {quote(text_of(cubes, tl))}, "cubes": ['
                    + ", ".join(["[" + ", ".join(map(jl.__getitem__, cube)) + "]" for cube in cubes])
                    + "]}")

        for q in self.states:
            if not plain:
                records = [record(s, cubes) for s, cubes in self._compute_edges(q)]
            else:
                records = []
                merged = None
                for s, paths in self._paths(q, pieces).items():
                    if len(paths) == 1:
                        p = paths[0]
                        guard = p[3:-1].replace('", "', " & ") if p else "true"
                        records.append(f'{{"to": {s}, "guard": "{guard}", "cubes": [[{p[2:]}]]}}')
                    else:
                        if merged is None:
                            merged = dict(self._compute_edges(q))
                        records.append(record(s, merged[s]))
            line = (f'    {{"id": {q}, "accepting": {"true" if q in accepting else "false"}, '
                    f'"edges": [{", ".join(records)}]}}')
            yield line if q == last else line + ","
        yield "  ]"
        yield "}"

    @classmethod
    def from_json(cls, text: str) -> "Automaton":
        """Read an automaton written by :meth:`to_json`.

        The formula is parsed back with :func:`ltlplan.logic.parser.parse`.  The document is
        checked first: its format and version, ``initial`` 0 (every automaton of ltlplan
        starts in state 0), ``num_states`` states numbered 0, 1, ..., edges to existing
        states, literals over ``atoms``, ``prefixes`` good or bad.

        Raises
        ------
        InvalidArgumentError
            The text is not such a document (not JSON, a missing or wrong field); the
            message names the field.
        """
        data = _checked_json(text)

        order = tuple(data.get("order") or data["atoms"])
        level_of = {a: i for i, a in enumerate(order)}
        b = BDD()
        n = int(data["num_states"])
        tables: list[dict[int, int]] = []
        for st in data["states"]:
            table: dict[int, int] = {}
            for e in st["edges"]:
                g = 0
                for cube in e["cubes"]:
                    c = 1
                    for lit in cube:
                        neg = lit.startswith("!")
                        c = b.and_(c, b.var_node(level_of[lit[1:] if neg else lit], not neg))
                    g = b.or_(g, c)
                table[int(e["to"])] = g
            tables.append(table)
        nodes, roots = _diagram_from_guards(b, tables)
        return cls(atoms=tuple(sorted(data["atoms"])), num_states=n,
                   accepting=frozenset(st["id"] for st in data["states"] if st["accepting"]),
                   prefixes=data["prefixes"],
                   formula=parse(data["formula"]) if data.get("formula") is not None and
                   data["formula"] != _formula_text(None) else None,
                   _order=order, _nodes=nodes, _roots=roots)

    @classmethod
    def from_hoa(cls, text: str, *, prefixes: str = "good") -> "Automaton":
        """The DFA of the good (or bad) prefixes of a deterministic HOA automaton.

        Reads what Spot and Owl write for deterministic automata (HOA v1): state- or
        transition-based acceptance marks, any ``Inf``/``Fin`` acceptance condition
        (negated sets ``Inf(!k)``, ``Fin(!k)`` too), explicit or implicit labels, state
        labels, aliases ``@a``, comments, missing edges (rejecting).  A finite word is accepted (``prefixes="good"``) when every
        infinite continuation is accepted by the HOA automaton; with ``prefixes="bad"``
        when none is.  The result is complete and minimal, numbered like
        :func:`ltlplan.translate`'s; :attr:`formula` is the HOA ``name:`` when it parses
        as a formula, else None.  See :mod:`ltlplan.automata._hoa` for the details.

        Raises
        ------
        HOAError
            The text is not HOA v1, or the automaton is not deterministic (several
            initial states, two edges on one letter, alternation); the message names
            the line and column.

        Examples
        --------
        >>> hoa = '''HOA: v1
        ... States: 2
        ... Start: 0
        ... AP: 1 "p"
        ... Acceptance: 1 Inf(0)
        ... --BODY--
        ... State: 0
        ... [!0] 0
        ... [0] 1
        ... State: 1 {0}
        ... [t] 1
        ... --END--'''
        >>> a = Automaton.from_hoa(hoa)
        >>> a.num_states, a.accepts([set(), {"p"}]), a.accepts([set()])
        (2, True, False)
        >>> from ltlplan.automata import translate
        >>> a == translate("F p")
        True
        """
        data = read_hoa(text, prefixes)
        b = data["bdd"]
        nodes, roots = _diagram_from_guards(b, data["tables"])
        acc = data["accepting"]
        block = refine(list(nodes), list(roots), [int(a) for a in acc])
        n, qnodes, qroots, accepting = quotient(list(nodes), list(roots), block, acc)
        formula = None
        if data["name"]:
            try:
                formula = parse(data["name"])
            except LTLSyntaxError:
                formula = None
        return cls(atoms=tuple(sorted(data["aps"])), num_states=n, accepting=accepting,
                   prefixes=prefixes, formula=formula,
                   _order=tuple(data["order"]), _nodes=qnodes, _roots=qroots)

    # -- comparison -------------------------------------------------------------------------
    def _canonical_tables(self) -> tuple:
        """Per state, ``((target, guard), ...)`` with guards as BDDs over the sorted atoms.

        Independent of the diagram's internal variable order, so that two
        automata with the same numbering and transitions compare equal.
        """
        hit = self._cache.get("canon")
        if hit is not None:
            return hit
        b = BDD()
        level = {a: i for i, a in enumerate(self.atoms)}
        lit = [level[a] for a in self._order]
        nodes = self._nodes
        memo: dict[int, dict[int, int]] = {}

        def visit(r: int) -> dict[int, int]:
            if r < 0:
                return {~r: 1}
            m = memo.get(r)
            if m is None:
                lv, lo, hi = nodes[r]
                x = b.var_node(lit[lv])
                dl, dh = visit(lo), visit(hi)
                m = {}
                for t in dl.keys() | dh.keys():
                    m[t] = b.ite(x, dh.get(t, 0), dl.get(t, 0))
                memo[r] = m
            return m

        tables = tuple(tuple(sorted(visit(root).items())) for root in self._roots)
        # the BDD node numbers depend on construction order: replace them by their cubes
        out = tuple(tuple((t, tuple(b.isop(g))) for t, g in tab) for tab in tables)
        self._cache["canon"] = out
        return out

    def __eq__(self, other: object) -> bool:
        """Equal numbering, acceptance and transitions (whatever the internal variable order)."""
        if not isinstance(other, Automaton):
            return NotImplemented
        head = (self.atoms, self.num_states, self.accepting, self.prefixes)
        if head != (other.atoms, other.num_states, other.accepting, other.prefixes):
            return False
        if self._order == other._order:
            return (self._nodes, self._roots) == (other._nodes, other._roots)
        return self._canonical_tables() == other._canonical_tables()

    def __hash__(self) -> int:
        return hash((self.atoms, self.num_states, self.accepting, self.prefixes))


#: most states :meth:`Automaton.from_json` reads
MAX_JSON_STATES = 1_000_000


def _checked_json(text: Any) -> dict:
    """The document of :meth:`Automaton.from_json`, checked field by field (see there)."""
    def bad(what: str) -> InvalidArgumentError:
        return InvalidArgumentError(f"not an ltlplan automaton JSON document: {what}")

    if not isinstance(text, (str, bytes, bytearray)):
        raise bad(f"expected JSON text, got {type(text).__name__}")
    try:
        data = json.loads(text)
    except ValueError as exc:  # JSONDecodeError, or bytes that are not UTF-8
        where = f" (line {exc.lineno}, column {exc.colno})" if isinstance(exc, json.JSONDecodeError) else ""
        raise bad(f"not JSON{where}: {getattr(exc, 'msg', exc)}") from None
    if not isinstance(data, dict) or data.get("format") != "ltlplan-automaton":
        raise bad('no "format": "ltlplan-automaton"')
    if data.get("version", 1) != 1:
        raise bad(f"version {data.get('version')!r} (this ltlplan reads version 1)")
    if data.get("prefixes") not in ("good", "bad"):
        raise bad(f'"prefixes" is {data.get("prefixes")!r}, not "good" or "bad"')
    atoms = data.get("atoms")
    if not isinstance(atoms, list) or not all(isinstance(a, str) and a for a in atoms) \
            or len(set(atoms)) != len(atoms):
        raise bad('"atoms" is not a list of distinct names')
    order = data.get("order") or atoms
    if not isinstance(order, list) or sorted(order) != sorted(atoms):
        raise bad('"order" is not an order of "atoms"')
    n = data.get("num_states")
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_JSON_STATES:
        raise bad(f'"num_states" is {n!r}, not a whole number from 1 to {MAX_JSON_STATES}')
    if data.get("initial", 0) != 0 or isinstance(data.get("initial", 0), bool):
        raise bad(f'"initial" is {data.get("initial")!r}; an ltlplan automaton starts in state 0')
    states = data.get("states")
    if not isinstance(states, list) or len(states) != n:
        raise bad(f'"states" is not a list of the {n} states')
    known = set(atoms)
    for i, st in enumerate(states):
        if not isinstance(st, dict) or st.get("id") != i or not isinstance(st.get("accepting"), bool) \
                or not isinstance(st.get("edges"), list):
            raise bad(f"state {i}: not an object with id {i}, accepting (true/false) and edges")
        for e in st["edges"]:
            to = e.get("to") if isinstance(e, dict) else None
            if isinstance(to, bool) or not isinstance(to, int) or not 0 <= to < n:
                raise bad(f"state {i}: an edge to {to!r}, not a state (0..{n - 1})")
            cubes = e.get("cubes")
            if not isinstance(cubes, list) or not all(isinstance(c, list) for c in cubes):
                raise bad(f"state {i}: the edge to {to} has no list of cubes")
            for cube in cubes:
                for lit in cube:
                    if not isinstance(lit, str) or (lit[1:] if lit.startswith("!") else lit) not in known:
                        raise bad(f"state {i}: the edge to {to} has the literal {lit!r}, not over the atoms")
    return data


def _diagram_from_guards(b: BDD, tables: list[dict[int, int]]):
    """Shared multi-terminal diagram from per-state ``{target: guard BDD}`` tables."""
    unique: dict[tuple[int, int, int], int] = {}
    nodes: list[tuple[int, int, int]] = []
    memo: dict[tuple, int] = {}

    def build(pairs: tuple[tuple[int, int], ...]) -> int:
        # pairs: (target, guard) with guards partitioning the remaining letters
        live = tuple((t, g) for t, g in pairs if g != 0)
        hit = memo.get(live)
        if hit is not None:
            return hit
        if not live:
            raise ValueError("incomplete automaton in JSON (a letter has no successor)")
        if len(live) == 1:
            if live[0][1] != 1:
                raise ValueError("incomplete automaton in JSON (a letter has no successor)")
            return ~live[0][0]
        level = min(b.level[g] for _, g in live)
        lo = build(tuple((t, b.cofactors(g, level)[0]) for t, g in live))
        hi = build(tuple((t, b.cofactors(g, level)[1]) for t, g in live))
        r = intern_node(level, lo, hi, unique, nodes)
        memo[live] = r
        return r

    roots = [build(tuple(sorted(t.items()))) for t in tables]
    return canonical_diagram(nodes, roots)


def _formula_text(f: Formula | None) -> str:
    if f is None:
        return "an automaton read from HOA"

    return to_string(f)
