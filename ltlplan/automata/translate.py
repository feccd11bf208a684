"""Translate a co-safe (or safe) LTL formula into the minimal DFA of its good (bad) prefixes.

The construction, in four steps:

1. **Normalise.** The formula is checked for its class (co-safe for good
   prefixes, safe for bad prefixes) and put in negation normal form (for bad
   prefixes, the NNF of the negation).  What remains uses only literals,
   ``&``, ``|``, ``X``, ``F``, ``U`` and ``M``.
2. **Progression with symbolic successors.**  A state is a Boolean
   combination of *obligations* (literals, ``X g``, ``F g``, ``g U h``,
   ``g M h``, each a BDD variable), stored as a canonical ROBDD, so states are
   identified up to propositional equivalence, and also up to the syntactic
   implications known between obligations (``F(a & F b) -> F b``,
   ``b -> a U b``; see :class:`_Progression`).  The successors of a state
   come from one BDD: substitute every obligation by its one-step unfolding
   (``F g = g | X F g``, ``g U h = h | (g & X(g U h))``,
   ``g M h = h & (g | X(g M h))``) over the atoms (top of the variable order)
   and the next obligations; each path through the atom part ends in a
   successor state.  No letter is ever enumerated.
3. **Exact good-prefix acceptance.**  A state is accepting iff every infinite
   path from it reaches the ``true`` state: the least fixpoint of "all
   successors accepting", computed by counting on the finite graph.
4. **Minimisation.**  Moore partition refinement on the shared decision
   diagram of the transition function (a state's signature is its diagram
   with leaves replaced by blocks, hash-consed, so no letter is enumerated),
   started from a partition that is already close to the final one: states
   are grouped by an exact algebraic fingerprint of their language (the
   weighted count of accepted words of each length, evaluated modulo a prime
   with random weights; equivalent states always get the same fingerprint,
   so refining from it is exact, whatever the random numbers).

Examples
--------
>>> from ltlplan.logic.syntax import Atom, Eventually, Until, Not, and_
>>> p1, p2 = Atom("p1"), Atom("p2")
>>> translate(and_(Eventually(p2), Until(Not(p2), p1))).num_states
4
"""

from __future__ import annotations

import re
import sys
from typing import Iterable

import numpy as np

from ..errors import AutomatonTooLargeError, FormulaClassError, InvalidArgumentError
from ..logic.classes import require_cosafe, require_safe
from ..logic.parser import parse
from ..logic.printing import to_string
from ..logic.syntax import (Always, And, Atom, Const, Equiv, Eventually, FALSE, Formula, Implies,
                            Next, Not, Or, Release, StrongRelease, TRUE, Until, WeakUntil, Xor,
                            and_, iter_subformulas, or_)
from ._minimize import natural_key as _natural_key, quotient as _quotient, refine as _refine
from .automaton import Automaton
from .bdd import BDD

__all__ = ["translate"]

_PREFIXES = ("good", "bad")


# =========================================================================================
# normalisation
# =========================================================================================
def _text(f: Formula) -> str:
    return to_string(f)


# Interned negation normal form.  Formula dataclasses hash and compare by recursive
# structure (costly for deep formulas), so the translator works on a private table of
# hash-consed nodes identified by small integers.
CONST, LIT, AND, OR, NEXT, EV, ALW, UNTIL, REL, WUNTIL, SREL = range(11)
_KIND_SYMBOL = {NEXT: "X", EV: "F", ALW: "G", UNTIL: "U", REL: "R", WUNTIL: "W", SREL: "M"}
_SAFETY_KINDS = (ALW, REL, WUNTIL)
_TRUE_ID, _FALSE_ID = 1, 0


class _Table:
    """Hash-consed NNF nodes: ``node[i]`` is ``(kind, a, b)``.

    ``CONST``: a is the bool; ``LIT``: a is the atom, b the polarity;
    ``AND``/``OR``: a is the sorted tuple of operand ids; unary: a is the
    operand; binary: a, b the operands.  ``0`` is false and ``1`` is true.
    """

    def __init__(self) -> None:
        self.node: list[tuple] = [(CONST, False, None), (CONST, True, None)]
        self._index: dict[tuple, int] = {self.node[0]: 0, self.node[1]: 1}

    def _get(self, key: tuple) -> int:
        i = self._index.get(key)
        if i is None:
            i = self._index[key] = len(self.node)
            self.node.append(key)
        return i

    def lit(self, name: str, positive: bool) -> int:
        return self._get((LIT, name, positive))

    def junction(self, kind: int, ops) -> int:
        absorb, neutral = (_FALSE_ID, _TRUE_ID) if kind == AND else (_TRUE_ID, _FALSE_ID)
        out: set[int] = set()
        node = self.node
        for g in ops:
            for h in (node[g][1] if node[g][0] == kind else (g,)):
                if h == absorb:
                    return absorb
                if h != neutral:
                    out.add(h)
        if not out:
            return neutral
        if len(out) == 1:
            return next(iter(out))
        return self._get((kind, tuple(sorted(out)), None))

    def unary(self, kind: int, g: int) -> int:
        if g <= 1:  # X/F/G of a constant
            return g
        if kind != NEXT and self.node[g][0] == kind:  # F F g = F g, G G g = G g
            return g
        return self._get((kind, g, None))

    def binary(self, kind: int, a: int, b: int) -> int:
        T, F = _TRUE_ID, _FALSE_ID
        if kind == UNTIL:  # a U b
            if b <= 1 or a == F:
                return b
            if a == T:
                return self.unary(EV, b)
        elif kind == REL:  # a R b
            if b <= 1 or a == T:
                return b
            if a == F:
                return self.unary(ALW, b)
        elif kind == WUNTIL:  # a W b
            if b == T or a == F:
                return b
            if a == T:
                return T
            if b == F:
                return self.unary(ALW, a)
        elif kind == SREL:  # a M b
            if b == F or a == T:
                return b
            if a == F:
                return F
            if b == T:
                return self.unary(EV, a)
        if a == b:
            return a
        return self._get((kind, a, b))

    def nnf(self, f: Formula, neg: bool = False) -> int:
        """Negation normal form of ``f`` (or of ``!f``) with constant folding (no recursion)."""
        memo: dict[tuple[int, bool], int] = {}
        keep: list[Formula] = []  # keeps the nodes alive while their ids are memo keys

        def tasks(g: Formula, n: bool) -> tuple[tuple[Formula, bool], ...]:
            """The (subformula, negated) pairs whose NNF the NNF of ``(g, n)`` is built from."""
            if isinstance(g, (Const, Atom)):
                return ()
            if isinstance(g, Not):
                return ((g.operand, not n),)
            if isinstance(g, (And, Or)):
                return tuple((h, n) for h in g.operands)
            if isinstance(g, Implies):
                return ((g.left, not n), (g.right, n))
            if isinstance(g, (Equiv, Xor)):
                return ((g.left, False), (g.right, False), (g.left, True), (g.right, True))
            if isinstance(g, (Next, Eventually, Always)):
                return ((g.operand, n),)
            if isinstance(g, (Until, Release, WeakUntil, StrongRelease)):
                return ((g.left, n), (g.right, n))
            raise TypeError(f"not a formula: {type(g).__name__}")

        def build(g: Formula, n: bool, r: list[int]) -> int:
            if isinstance(g, Const):
                return int(g.value != n)
            if isinstance(g, Atom):
                return self.lit(g.name, not n)
            if isinstance(g, Not):
                return r[0]
            if isinstance(g, (And, Or)):
                conj = isinstance(g, And) != n
                return self.junction(AND if conj else OR, r)
            if isinstance(g, Implies):  # a -> b = !a | b; !(a -> b) = a & !b
                return self.junction(AND if n else OR, r)
            if isinstance(g, (Equiv, Xor)):
                pa, pb, na, nb = r
                if isinstance(g, Equiv) != n:  # both equal
                    return self.junction(OR, [self.junction(AND, [pa, pb]),
                                              self.junction(AND, [na, nb])])
                return self.junction(OR, [self.junction(AND, [pa, nb]),
                                          self.junction(AND, [na, pb])])
            if isinstance(g, Next):
                return self.unary(NEXT, r[0])
            if isinstance(g, Eventually):
                return self.unary(ALW if n else EV, r[0])
            if isinstance(g, Always):
                return self.unary(EV if n else ALW, r[0])
            kinds: dict[type, int] = {Until: UNTIL, Release: REL, WeakUntil: WUNTIL,
                                      StrongRelease: SREL}
            kind = kinds[type(g)]
            if n:
                kind = {UNTIL: REL, REL: UNTIL, WUNTIL: SREL, SREL: WUNTIL}[kind]
            return self.binary(kind, r[0], r[1])

        stack: list[tuple[Formula, bool, bool]] = [(f, neg, False)]
        while stack:
            g, n, ready = stack.pop()
            key = (id(g), n)
            if key in memo:
                continue
            kids = tasks(g, n)
            if ready:
                memo[key] = build(g, n, [memo[(id(h), m)] for h, m in kids])
                keep.append(g)
                continue
            stack.append((g, n, True))
            stack.extend((h, m, False) for h, m in reversed(kids) if (id(h), m) not in memo)
        return memo[(id(f), neg)]

    def to_formula(self, i: int) -> Formula:
        """The node ``i`` as a Formula (for messages)."""
        kind, a, b = self.node[i]
        if kind == CONST:
            return TRUE if a else FALSE
        if kind == LIT:
            return Atom(a) if b else Not(Atom(a))
        if kind in (AND, OR):
            return (and_ if kind == AND else or_)(*[self.to_formula(g) for g in a])
        cls = {NEXT: Next, EV: Eventually, ALW: Always, UNTIL: Until, REL: Release,
               WUNTIL: WeakUntil, SREL: StrongRelease}[kind]
        if kind in (NEXT, EV, ALW):
            return cls(self.to_formula(a))
        return cls(self.to_formula(a), self.to_formula(b))

    def first_safety_node(self, root: int) -> int | None:
        """The first node (pre-order) with a G, R or W operator, or None."""
        stack, seen = [root], set()
        node = self.node
        while stack:
            i = stack.pop()
            if i in seen:
                continue
            seen.add(i)
            kind, a, b = node[i]
            if kind in _SAFETY_KINDS:
                return i
            if kind in (AND, OR):
                stack.extend(reversed(a))
            elif kind in (NEXT, EV):
                stack.append(a)
            elif kind in (UNTIL, SREL):
                stack.append(b)
                stack.append(a)
        return None


def _first_offender(f: Formula, prefixes: str, atoms: set | None = None) -> Formula | None:
    """First subformula whose operator, at its polarity, is outside the required class.

    Decided on the formula as written (before any constant folding), like
    :mod:`ltlplan.logic.classes`: a co-safe formula must not use ``G``, ``R``,
    ``W`` in its negation normal form, a safe one must not use ``F``, ``U``, ``M``.
    """
    want_guarantee_only = prefixes == "good"
    stack: list[tuple[Formula, int]] = [(f, 1)]  # polarity bits: 1 positive, 2 negative
    while stack:
        g, pol = stack.pop()
        if isinstance(g, Atom):
            if atoms is not None:
                atoms.add(g.name)
            continue
        if isinstance(g, Const):
            continue
        if isinstance(g, Not):
            stack.append((g.operand, ((pol & 1) << 1) | ((pol & 2) >> 1)))
            continue
        if isinstance(g, (And, Or)):
            stack.extend((h, pol) for h in reversed(g.operands))
            continue
        if isinstance(g, Implies):
            stack.append((g.right, pol))
            stack.append((g.left, ((pol & 1) << 1) | ((pol & 2) >> 1)))
            continue
        if isinstance(g, (Equiv, Xor)):
            stack.append((g.right, 3))
            stack.append((g.left, 3))
            continue
        if isinstance(g, Next):
            stack.append((g.operand, pol))
            continue
        guarantee_pos = isinstance(g, (Eventually, Until, StrongRelease))
        # the operator is a guarantee operator at positive polarity, a safety one negated
        kinds = set()
        if pol & 1:
            kinds.add("guarantee" if guarantee_pos else "safety")
        if pol & 2:
            kinds.add("safety" if guarantee_pos else "guarantee")
        if ("safety" if want_guarantee_only else "guarantee") in kinds:
            return g
        stack.extend((h, pol) for h in reversed(g.children))
    return None


def _class_error(f: Formula, bad: Formula, prefixes: str) -> FormulaClassError:
    try:  # the logic stage's check gives the best messages (with columns)
        (require_cosafe if prefixes == "good" else require_safe)(f)
    except FormulaClassError as exc:
        return exc
    if prefixes == "good":
        msg = (f"`{_text(bad)}` is not allowed in the co-safe part: it uses a safety operator "
               f"(co-safe formulas in negation normal form use only X, F, U, M); "
               f"use prefixes='bad' for safety formulas")
    else:
        msg = (f"`{_text(bad)}` is not allowed in the safe part: it uses a guarantee operator "
               f"(safe formulas in negation normal form use only X, G, R, W); "
               f"use prefixes='good' for co-safe formulas")
    return FormulaClassError(msg, subformula=bad, operator=bad.symbol)


def _prepare(formula: Formula | str, prefixes: str,
             atoms: set | None = None) -> tuple[Formula, _Table, int]:
    """(source formula, node table, root of the guarantee NNF whose good prefixes are wanted).

    The names of the atoms of the formula are added to ``atoms`` when given.
    """
    if prefixes not in _PREFIXES:
        raise InvalidArgumentError(f"prefixes must be one of {_PREFIXES!r}, not {prefixes!r}")
    if isinstance(formula, str):
        formula = parse(formula)
    if not isinstance(formula, Formula):
        raise TypeError(f"formula must be a Formula or a string, not {type(formula).__name__}")
    bad = _first_offender(formula, prefixes, atoms)
    if bad is not None:
        raise _class_error(formula, bad, prefixes)
    table = _Table()
    root = table.nnf(formula, neg=(prefixes == "bad"))
    left = table.first_safety_node(root)
    if left is not None:  # pragma: no cover - excluded by _first_offender
        raise _class_error(formula, table.to_formula(left), prefixes)
    return formula, table, root


# =========================================================================================
# progression
# =========================================================================================
class _Implications:
    """Sufficient syntactic implication between NNF nodes (after Somenzi and Bloem, 2000).

    ``implies(a, b)`` True means ``a -> b`` is valid; False means "not known".
    """

    def __init__(self, table: _Table, budget: int | None = None) -> None:
        self.node = table.node
        self._memo: dict[tuple[int, int], bool] = {}
        #: with a budget, each :meth:`query` makes at most this many steps and answers
        #: False ("not known", always sound) when it runs out
        self.budget = budget
        self._left = 0

    def query(self, a: int, b: int) -> bool:
        """``implies(a, b)`` within the budget."""
        if self.budget is not None:
            self._left = self.budget
        return self.implies(a, b)

    def implies(self, a: int, b: int) -> bool:
        if a == b or b == _TRUE_ID or a == _FALSE_ID:
            return True
        if a == _TRUE_ID or b == _FALSE_ID:
            return False
        if self.budget is not None:
            self._left -= 1
            if self._left < 0:
                return False
        key = (a, b)
        hit = self._memo.get(key)
        if hit is not None:
            return hit
        self._memo[key] = False  # cycles cannot occur on a DAG, but be safe
        r = self._implies(a, b)
        self._memo[key] = r
        return r

    def _implies(self, a: int, b: int) -> bool:
        node, imp = self.node, self.implies
        ka, a1, a2 = node[a]
        kb, b1, b2 = node[b]
        if ka == OR:
            return all(imp(x, b) for x in a1)
        if kb == AND:
            return all(imp(a, y) for y in b1)
        if ka == AND and any(imp(x, b) for x in a1):
            return True
        if kb == OR and any(imp(a, y) for y in b1):
            return True
        if ka == UNTIL and imp(a1, b) and imp(a2, b):  # a1 U a2 holds now: a1 or a2 does
            return True
        if ka == SREL and imp(a2, b):  # a1 M a2: a2 holds now
            return True
        if kb == EV:
            if imp(a, b1):
                return True
            if ka == EV and imp(a1, b):  # F a1 -> F F b1
                return True
            if ka == UNTIL and imp(a2, b):  # a1 U a2 -> F a2 -> F b1
                return True
            if ka == SREL and imp(a2, b):
                return True
            if ka == NEXT and imp(a1, b):  # X a1 -> X F b1 -> F b1
                return True
        if kb == UNTIL:
            if imp(a, b2):
                return True
            if ka == UNTIL and imp(a1, b1) and imp(a2, b2):
                return True
        if kb == SREL:
            if imp(a, b1) and imp(a, b2):  # b1 & b2 now
                return True
            if ka == SREL and imp(a1, b1) and imp(a2, b2):
                return True
        if kb == NEXT and ka == NEXT:
            return imp(a1, b1)
        return False


class _Progression:
    """Symbolic formula progression; states are ROBDDs over obligation variables.

    States are kept canonical up to propositional equivalence *and* the known
    implications between temporal obligations (``F(p1 & F p2) -> F p2``,
    ``b -> a U b``, ...): every next obligation ``y`` is written as its
    closure ``cl(y) = y | x1 | x2 | ...`` over the obligations ``xi`` known to
    imply it.  A state ``f`` is then stored as ``f o cl``, which is equal for
    two states exactly when they agree on every valuation consistent with the
    implications.  Without this, ``p1 U (p2 U ... U pn)`` has ``2**n``
    propositionally distinct successors (one disjunction per subset of the
    true atoms) although they are equivalent to ``n``.
    """

    def __init__(self, table: _Table, root: int, order: list[str], bdd: BDD) -> None:
        self.t = table
        self.b = bdd
        self.m = len(order)
        self.atom_level = {a: i for i, a in enumerate(order)}
        self.var_of: dict[int, int] = {}
        self.formula_of: list[int] = []
        self.monotone: list[bool] = []
        self.expansion: dict[int, int] = {}
        self._obl: dict[int, int] = {}
        self._exp: dict[int, int] = {}
        self._comp: dict[int, int] = {}
        self._closure: dict[int, int] = {}
        declared = self._collect(root)
        self._implied_by, direct = self._implication_closure()
        for i in self._variable_order(declared, direct):
            self.var(i)
        for y, xs in self._implied_by.items():
            xs.sort(key=self.var_of.__getitem__)

    def _collect(self, root: int) -> list[int]:
        """The obligations (positive literals and temporal nodes) in depth-first order."""
        node = self.t.node
        stack, seen = [root], set()
        self.temporal_nodes: list[int] = []
        declared: list[int] = []
        while stack:
            i = stack.pop()
            if i in seen:
                continue
            seen.add(i)
            kind, a, c = node[i]
            if kind == LIT:
                declared.append(self.t.lit(a, True))
            elif kind in (AND, OR):
                stack.extend(reversed(a))
            elif kind in (NEXT, EV):
                self.temporal_nodes.append(i)
                declared.append(i)
                stack.append(a)
            elif kind in (UNTIL, SREL):
                self.temporal_nodes.append(i)
                declared.append(i)
                stack.append(c)
                stack.append(a)
        return declared

    def _variable_order(self, declared: list[int], direct: dict[int, list[int]]) -> list[int]:
        """Depth-first order, with every obligation above those known to imply it.

        The closure of an obligation is then a chain that shares its tail with the
        closures of the obligations it implies (``F(p1 & F(p2 & ...))``: ``cl(F(p2 & ...))``
        contains ``F(p1 & ...)``; ``a U (b U c)``: ``cl(a U (b U c))`` contains ``b U c``).
        """
        if not direct:
            return declared
        import heapq

        rank = {i: k for k, i in enumerate(declared)}
        temporal = [i for i in declared if i in direct]
        indegree = {i: 0 for i in temporal}
        for y in temporal:
            for x in direct[y]:
                indegree[x] += 1
        heap = [rank[i] for i in temporal if indegree[i] == 0]
        heapq.heapify(heap)
        order: list[int] = []
        while heap:
            y = declared[heapq.heappop(heap)]
            order.append(y)
            for x in direct[y]:
                indegree[x] -= 1
                if indegree[x] == 0:
                    heapq.heappush(heap, rank[x])
        placed = set(order)
        order += [i for i in temporal if i not in placed]  # equivalent obligations (cycles)
        it = iter(order)
        return [next(it) if i in direct else i for i in declared]

    #: up to this many temporal obligations every pair is tested for an implication;
    #: above it only the pairs of a node and its nearest temporal descendants are (the
    #: transitive closure then finds the chains, and the cost stays linear in the formula)
    PAIRWISE_LIMIT = 256

    def _implication_closure(self) -> tuple[dict[int, list[int]], dict[int, list[int]]]:
        """For each temporal obligation, the others known to imply it: (closed, direct).

        Only an optimisation: the implications found make equivalent states equal before
        minimisation, and minimisation is exact whichever are found.
        """
        temporal = self.temporal_nodes
        if len(temporal) < 2:
            return {}, {}
        small = len(temporal) <= self.PAIRWISE_LIMIT
        imp = _Implications(self.t, budget=None if small else 64)
        direct: dict[int, list[int]] = {y: [] for y in temporal}
        if small:
            atoms = {i: self._atoms(i) for i in temporal}
            pairs: Iterable[tuple[int, int]] = (
                (x, y) for y in temporal for x in temporal
                # a syntactic implication bottoms out in a shared subformula
                if x != y and not atoms[y].isdisjoint(atoms[x]))
        else:
            near = self._nearest_temporal()
            pairs = [pair for x in temporal for y in near[x] for pair in ((x, y), (y, x))]
        for x, y in pairs:
            if imp.query(x, y):
                direct[y].append(x)
        closed: dict[int, list[int]] = {}
        for y in temporal:
            seen = {y}
            stack = list(direct[y])
            while stack:
                x = stack.pop()
                if x not in seen:
                    seen.add(x)
                    stack.extend(direct[x])
            seen.discard(y)
            closed[y] = list(seen)
        return closed, direct

    def _nearest_temporal(self) -> dict[int, set[int]]:
        """For each temporal node, the temporal nodes below it with no temporal node between."""
        node = self.t.node
        out: dict[int, set[int]] = {}
        for x in self.temporal_nodes:
            kind, a, c = node[x]
            stack = [a, c] if kind in (UNTIL, SREL) else [a]
            found: set[int] = set()
            seen: set[int] = set()
            while stack:
                i = stack.pop()
                if i in seen:
                    continue
                seen.add(i)
                k, a2, c2 = node[i]
                if k in (NEXT, EV, UNTIL, SREL):
                    found.add(i)
                elif k in (AND, OR):
                    stack.extend(a2)
            out[x] = found
        return out

    def _atoms(self, i: int, _memo: dict | None = None) -> frozenset:
        memo = self.__dict__.setdefault("_atom_memo", {})
        hit = memo.get(i)
        if hit is not None:
            return hit
        kind, a, c = self.t.node[i]
        r: frozenset
        if kind == CONST:
            r = frozenset()
        elif kind == LIT:
            r = frozenset((a,))
        elif kind in (AND, OR):
            r = frozenset().union(*(self._atoms(g) for g in a))
        elif kind in (NEXT, EV, ALW):
            r = self._atoms(a)
        else:
            r = self._atoms(a) | self._atoms(c)
        memo[i] = r
        return r

    def var(self, f: int) -> int:
        """The BDD of the obligation variable ``f`` (a positive literal or a temporal node)."""
        lv = self.var_of.get(f)
        if lv is None:
            lv = self.var_of[f] = self.m + len(self.formula_of)
            self.formula_of.append(f)
            self.monotone.append(self.t.node[f][0] != LIT)
        return self.b.mk(lv, 0, 1)

    def closure(self, f: int) -> int:
        """``cl(f)``: the obligation ``f`` or any obligation known to imply it."""
        r = self._closure.get(f)
        if r is None:
            b = self.b
            self.var(f)
            levels = sorted({self.var_of[f], *(self.var_of[x] for x in self._implied_by.get(f, ()))},
                            reverse=True)
            r = 0
            for lv in levels:  # a disjunction of variables, built from the bottom up
                r = b.mk(lv, r, 1)
            self._closure[f] = r
        return r

    def obl(self, f: int) -> int:
        """``f`` as a Boolean function of obligation closures (holding now)."""
        r = self._obl.get(f)
        if r is not None:
            return r
        b = self.b
        kind, a, c = self.t.node[f]
        if kind == CONST:
            r = 1 if a else 0
        elif kind == LIT:
            v = self.var(self.t.lit(a, True))
            r = v if c else b.not_(v)
        elif kind == AND:
            r = 1
            for g in a:
                r = b.and_(r, self.obl(g))
        elif kind == OR:
            r = 0
            for g in a:
                r = b.or_(r, self.obl(g))
        else:
            r = self.closure(f)
        self._obl[f] = r
        return r

    def exp(self, f: int) -> int:
        """One-step unfolding of ``f``: a function of the current atoms and next obligations."""
        r = self._exp.get(f)
        if r is not None:
            return r
        b = self.b
        kind, a, c = self.t.node[f]
        if kind == CONST:
            r = 1 if a else 0
        elif kind == LIT:
            lv = self.atom_level[a]
            r = b.mk(lv, 0, 1) if c else b.mk(lv, 1, 0)
        elif kind == AND:
            r = 1
            for g in a:
                r = b.and_(r, self.exp(g))
        elif kind == OR:
            r = 0
            for g in a:
                r = b.or_(r, self.exp(g))
        elif kind == NEXT:
            r = self.obl(a)
        elif kind == EV:
            r = b.or_(self.exp(a), self.closure(f))
        elif kind == UNTIL:
            r = b.or_(self.exp(c), b.and_(self.exp(a), self.closure(f)))
        elif kind == SREL:
            r = b.and_(self.exp(c), b.or_(self.exp(a), self.closure(f)))
        else:  # pragma: no cover - excluded by the class check
            raise AssertionError(f"unexpected operator {kind}")
        self._exp[f] = r
        return r

    def successor_diagram(self, state: int) -> int:
        """Substitute every obligation of ``state`` by its unfolding (simultaneously)."""
        if state < 2:
            return state
        comp = self._comp
        hit = comp.get(state)
        if hit is not None:
            return hit
        b = self.b
        lv = b.level[state]
        k = lv - self.m
        e = self.expansion.get(lv)
        if e is None:
            e = self.expansion[lv] = self.exp(self.formula_of[k])
        hi = self.successor_diagram(b.hi[state])
        lo = self.successor_diagram(b.lo[state])
        if self.monotone[k]:  # lo implies hi: ite(e, hi, lo) = lo | (e & hi)
            r = b.or_(lo, b.and_(e, hi))
        else:
            r = b.ite(e, hi, lo)
        comp[state] = r
        return r


class _Graph:
    """The unminimised automaton: states, successor diagrams and acceptance."""

    __slots__ = ("bdd", "m", "states", "roots", "true_state")

    bdd: BDD
    m: int
    states: list[int]
    roots: list[int]
    true_state: int | None


def _explore(table: _Table, root: int, order: list[str], max_states: int) -> _Graph:
    """Breadth-first progression from the formula; each atom-part node is visited once."""
    node_limit = 10 * max_states + 100_000
    b = BDD(node_limit=node_limit)
    b.limit_hint = max_states
    prog = _Progression(table, root, order, b)
    m = prog.m
    init = prog.obl(root)
    index = {init: 0}
    states = [init]
    roots: list[int] = []
    level, lo_, hi_ = b.level, b.lo, b.hi
    explored: set[int] = set()  # atom-part nodes whose leaves are known states
    i = 0
    while i < len(states):
        b.states_hint = len(states)
        root = prog.successor_diagram(states[i])
        roots.append(root)
        stack = [root]
        while stack:
            n = stack.pop()
            if level[n] < m:
                if n not in explored:
                    explored.add(n)
                    stack.append(hi_[n])
                    stack.append(lo_[n])
            elif n not in index:
                j = index[n] = len(states)
                states.append(n)
                if j >= max_states:
                    raise AutomatonTooLargeError(
                        f"translation stopped: more than {max_states:,} states were built "
                        f"(limit max_states={max_states:,}); the automaton is too large for "
                        f"this limit. Raise max_states or simplify the formula.",
                        limit=max_states, reached=j + 1)
        i += 1
    graph = _Graph()
    graph.bdd, graph.m, graph.states, graph.roots = b, m, states, roots
    graph.true_state = index.get(1)
    return graph


def _accepting(nodes, roots, true_state: int | None) -> list[bool]:
    """Least fixpoint on the shared diagram: a state is accepting iff all its successors are.

    Starting from the ``true`` state, a diagram node becomes accepting when both
    of its children are, and a state when its root is; linear in the diagram.
    """
    S, N = len(roots), len(nodes)
    acc = [False] * S
    if true_state is None:
        return acc
    node_parents: list[list[int]] = [[] for _ in range(N)]
    state_parents: list[list[int]] = [[] for _ in range(S)]
    node_roots: list[list[int]] = [[] for _ in range(N)]
    state_roots: list[list[int]] = [[] for _ in range(S)]
    for k, (_, lo, hi) in enumerate(nodes):
        for c in (lo, hi):
            (state_parents[~c] if c < 0 else node_parents[c]).append(k)
    for q, r in enumerate(roots):
        (state_roots[~r] if r < 0 else node_roots[r]).append(q)
    pending = [2] * N
    todo_states = [true_state]
    acc[true_state] = True
    while todo_states:
        s = todo_states.pop()
        todo_nodes = []
        for k in state_parents[s]:
            pending[k] -= 1
            if pending[k] == 0:
                todo_nodes.append(k)
        for q in state_roots[s]:
            if not acc[q]:
                acc[q] = True
                todo_states.append(q)
        while todo_nodes:
            k = todo_nodes.pop()
            for k2 in node_parents[k]:
                pending[k2] -= 1
                if pending[k2] == 0:
                    todo_nodes.append(k2)
            for q in node_roots[k]:
                if not acc[q]:
                    acc[q] = True
                    todo_states.append(q)
    return acc


# =========================================================================================
# minimisation on the shared diagram
# =========================================================================================
_PRIME = 1_000_003


def _flatten(graph: _Graph):
    """Shared diagram of the unminimised automaton: nodes (level, lo, hi), roots."""
    b, m = graph.bdd, graph.m
    level, lo_, hi_ = b.level, b.lo, b.hi
    state_of = {n: q for q, n in enumerate(graph.states)}
    node_of: dict[int, int] = {}
    nodes: list[tuple[int, int, int]] = []

    def ref(n: int) -> int:
        if level[n] >= m:
            return ~state_of[n]
        return node_of[n]

    for root in graph.roots:
        # post-order over the atom part
        stack = [(root, False)]
        while stack:
            n, done = stack.pop()
            if level[n] >= m or n in node_of:
                continue
            if done:
                node_of[n] = len(nodes)
                nodes.append((level[n], ref(lo_[n]), ref(hi_[n])))
            else:
                stack.append((n, True))
                stack.append((hi_[n], False))
                stack.append((lo_[n], False))
    roots = [ref(r) for r in graph.roots]
    return nodes, roots


def _fingerprint_blocks(nodes, roots, acc, m, max_iter=200) -> list[int]:
    """Initial partition: states grouped by acceptance and a language fingerprint.

    The fingerprint of ``q`` is ``sum_t c_t G_t(q) mod P`` where ``G_t(q)`` is
    the weight of the accepted words of length ``t`` from ``q``, each letter
    weighted by a product of per-atom random weights (different for each
    position).  States with equal languages always get equal fingerprints.
    """
    S, N = len(roots), len(nodes)
    if N == 0 or S <= 64:  # small: plain Moore from {accepting, rejecting} is cheaper
        return [int(a) for a in acc]
    rng = np.random.default_rng(12345)
    channels = 2
    arr = np.asarray(nodes, dtype=np.int64).reshape(N, 3)
    lev = arr[:, 0]

    def ix(r):  # reference -> index into the value array (leaves first, then nodes)
        return np.where(r < 0, ~r, S + r)

    lo_ix, hi_ix = ix(arr[:, 1]), ix(arr[:, 2])
    root_ix = ix(np.asarray(roots, dtype=np.int64))
    level_nodes = [np.nonzero(lev == L)[0] for L in range(m)]
    by_level = [(L, idx, lo_ix[idx], hi_ix[idx]) for L, idx in enumerate(level_nodes) if idx.size]
    by_level.reverse()  # deepest level first: children are computed before parents
    val = np.zeros((S + N, channels), dtype=np.int64)
    g = np.asarray(acc, dtype=np.int64)[:, None].repeat(channels, axis=1)
    hsum = g.copy()
    acc_arr = np.asarray(acc, dtype=np.int64)
    n_iter = min(max_iter, S + 1)
    prev_distinct = -1
    for t in range(n_iter):
        w = rng.integers(1, _PRIME, size=(m, channels), dtype=np.int64)
        coef = rng.integers(1, _PRIME, size=channels, dtype=np.int64)
        val[:S] = g
        for L, idx, lo_i, hi_i in by_level:
            wl = w[L]
            val[S + idx] = (wl * val[hi_i] + (_PRIME + 1 - wl) * val[lo_i]) % _PRIME
        g = val[root_ix]
        hsum = (hsum + coef * g) % _PRIME
        if t % 4 == 3 or t == n_iter - 1:
            keys = np.column_stack([acc_arr, hsum])
            distinct = len(np.unique(keys, axis=0))
            if distinct == S or distinct == prev_distinct and t > 16:
                break
            prev_distinct = distinct
    keys = np.column_stack([acc_arr, hsum])
    _, inverse = np.unique(keys, axis=0, return_inverse=True)
    return [int(x) for x in inverse.reshape(-1)]


# =========================================================================================
# entry point
# =========================================================================================
def translate(formula: Formula | str, *, prefixes: str = "good",
              max_states: int = 100_000) -> Automaton:
    """The minimal complete DFA of the good (or bad) prefixes of a formula.

    Parameters
    ----------
    formula : Formula or str
        A co-safe formula (``prefixes="good"``) or a safe formula
        (``prefixes="bad"``); a string is parsed with
        :func:`ltlplan.logic.parser.parse`.
    prefixes : {"good", "bad"}
        ``"good"``: accept a finite word ``w`` iff every infinite continuation
        of ``w`` satisfies the formula.  ``"bad"``: accept ``w`` iff no
        infinite continuation of ``w`` satisfies it (the good prefixes of the
        negation).
    max_states : int
        Stop with :class:`~ltlplan.errors.AutomatonTooLargeError` when the
        construction (before minimisation) builds more states than this, or
        when its symbolic transition relation grows past
        ``10 * max_states + 100_000`` decision-diagram nodes.

    Returns
    -------
    Automaton
        Complete and minimal; states ``0 .. n-1`` in breadth-first order from
        the initial state ``0``; the rejecting sink is counted when it exists.

    Raises
    ------
    FormulaClassError
        The formula is not co-safe (``"good"``) or not safe (``"bad"``).
    AutomatonTooLargeError
        The state limit was reached.
    LTLSyntaxError
        ``formula`` is a string that does not parse.

    Examples
    --------
    >>> from ltlplan.logic.syntax import Atom, Always, Eventually, Implies, Next, and_
    >>> p, q = Atom("p"), Atom("q")
    >>> a = translate(and_(Eventually(p), Eventually(q)))
    >>> a.num_states, a.accepts([{"p"}, {"q"}]), a.accepts([{"p"}])
    (4, True, False)
    >>> translate(Always(Implies(p, Next(q))), prefixes="bad").num_states
    3
    """
    if not isinstance(max_states, int) or max_states < 1:
        raise InvalidArgumentError(f"max_states must be a positive integer, not {max_states!r}")
    names: set[str] = set()
    source, table, root = _prepare(formula, prefixes, names)
    atoms = sorted(names)
    order = sorted(atoms, key=_natural_key)
    old_limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old_limit, 20_000))
    try:
        graph = _explore(table, root, order, max_states)
        nodes, roots = _flatten(graph)
        del graph.bdd
        acc = _accepting(nodes, roots, graph.true_state)
        block = _fingerprint_blocks(nodes, roots, acc, len(order))
        block = _refine(nodes, roots, block)
        n, qnodes, qroots, accepting = _quotient(nodes, roots, block, acc)
    finally:
        sys.setrecursionlimit(old_limit)
    return Automaton(atoms=tuple(atoms), num_states=n, accepting=accepting, prefixes=prefixes,
                     formula=source, _order=tuple(order), _nodes=qnodes, _roots=qroots)
