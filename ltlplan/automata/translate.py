"""Translate a co-safe (or safe) LTL formula into the minimal DFA of its good (bad) prefixes.

The construction, in four steps:

1. **Normalise.** The formula is checked for its class (co-safe for good
   prefixes, safe for bad prefixes) and put in negation normal form (for bad
   prefixes, the NNF of the negation).  What remains uses only literals,
   ``&``, ``|``, ``X``, ``F``, ``U`` and ``M``.
2. **Progression with symbolic successors.**  A state is a positive Boolean
   combination of *obligations* (literals, ``X g``, ``F g``, ``g U h``,
   ``g M h``, each a BDD variable), stored as a canonical ROBDD, so states are
   identified up to propositional equivalence.  The successors of a state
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

from ..errors import AutomatonTooLargeError, FormulaClassError
from ..logic.syntax import (FALSE, TRUE, Always, And, Atom, Const, Equiv, Eventually, Formula,
                            Implies, Next, Not, Or, Release, StrongRelease, Until, WeakUntil, Xor,
                            and_, iter_subformulas, or_)
from .automaton import Automaton, canonical_diagram
from .bdd import BDD

__all__ = ["translate"]

_PREFIXES = ("good", "bad")


# =========================================================================================
# normalisation
# =========================================================================================
def _fallback_text(f: Formula) -> str:
    """Fully parenthesised text of a formula (used when the project printer is unavailable)."""
    if isinstance(f, Const):
        return "true" if f.value else "false"
    if isinstance(f, Atom):
        return f.name
    if isinstance(f, (Not, Next, Eventually, Always)):
        return f"{f.symbol}({_fallback_text(f.operand)})"
    if isinstance(f, (And, Or)):
        return "(" + f" {f.symbol} ".join(_fallback_text(g) for g in f.operands) + ")"
    return f"({_fallback_text(f.left)} {f.symbol} {_fallback_text(f.right)})"


def _text(f: Formula) -> str:
    try:
        from ..logic.printing import to_string
    except ImportError:  # pragma: no cover - depends on the logic stage
        return _fallback_text(f)
    try:
        return to_string(f)
    except Exception:  # pragma: no cover - never let printing hide the real error
        return _fallback_text(f)


def _nnf(f: Formula, neg: bool = False) -> Formula:
    """Negation normal form with constant folding (infinite-word dualities).

    Only literals, constants, ``&``, ``|``, ``X``, ``F``, ``G``, ``U``, ``R``,
    ``W``, ``M`` remain.
    """
    if isinstance(f, Const):
        return Const(f.value != neg)
    if isinstance(f, Atom):
        return Not(f) if neg else f
    if isinstance(f, Not):
        return _nnf(f.operand, not neg)
    if isinstance(f, And) or isinstance(f, Or):
        ops = [_nnf(g, neg) for g in f.operands]
        conj = isinstance(f, And) != neg
        return _mk_and(ops) if conj else _mk_or(ops)
    if isinstance(f, Implies):
        a, b = f.left, f.right
        return _mk_and([_nnf(a), _nnf(b, True)]) if neg else _mk_or([_nnf(a, True), _nnf(b)])
    if isinstance(f, (Equiv, Xor)):
        same = isinstance(f, Equiv) != neg  # the result is "a <-> b" when same
        a, b = f.left, f.right
        if same:
            return _mk_or([_mk_and([_nnf(a), _nnf(b)]), _mk_and([_nnf(a, True), _nnf(b, True)])])
        return _mk_or([_mk_and([_nnf(a), _nnf(b, True)]), _mk_and([_nnf(a, True), _nnf(b)])])
    if isinstance(f, Next):
        g = _nnf(f.operand, neg)
        return g if isinstance(g, Const) else Next(g)
    if isinstance(f, Eventually):
        g = _nnf(f.operand, neg)
        return _mk_unary(Always if neg else Eventually, g)
    if isinstance(f, Always):
        g = _nnf(f.operand, neg)
        return _mk_unary(Eventually if neg else Always, g)
    if isinstance(f, (Until, Release, WeakUntil, StrongRelease)):
        dual = {Until: Release, Release: Until, WeakUntil: StrongRelease, StrongRelease: WeakUntil}
        cls = dual[type(f)] if neg else type(f)
        return _mk_binary(cls, _nnf(f.left, neg), _nnf(f.right, neg))
    raise TypeError(f"not a formula: {f!r}")


def _mk_and(ops: list[Formula]) -> Formula:
    out: list[Formula] = []
    for g in ops:
        for h in (g.operands if isinstance(g, And) else (g,)):
            if h == FALSE:
                return FALSE
            if h != TRUE and h not in out:
                out.append(h)
    return and_(*out)


def _mk_or(ops: list[Formula]) -> Formula:
    out: list[Formula] = []
    for g in ops:
        for h in (g.operands if isinstance(g, Or) else (g,)):
            if h == TRUE:
                return TRUE
            if h != FALSE and h not in out:
                out.append(h)
    return or_(*out)


def _mk_unary(cls, g: Formula) -> Formula:
    if isinstance(g, Const):
        return g
    if isinstance(g, cls):  # F F g = F g, G G g = G g
        return g
    return cls(g)


def _mk_binary(cls, a: Formula, b: Formula) -> Formula:
    # constant folding with the infinite-word semantics
    if cls is Until:  # a U b
        if isinstance(b, Const) or a == FALSE:
            return b
        if a == TRUE:
            return _mk_unary(Eventually, b)
    elif cls is Release:  # a R b
        if isinstance(b, Const) or a == TRUE:
            return b
        if a == FALSE:
            return _mk_unary(Always, b)
    elif cls is WeakUntil:  # a W b = (a U b) | G a
        if b == TRUE or a == FALSE:
            return b
        if a == TRUE:
            return TRUE
        if b == FALSE:
            return _mk_unary(Always, a)
    elif cls is StrongRelease:  # a M b = b U (a & b)
        if b == FALSE or a == TRUE:
            return b
        if a == FALSE:
            return FALSE
        if b == TRUE:
            return _mk_unary(Eventually, a)
    if a == b:
        return a
    return cls(a, b)


_GUARANTEE = (Const, Atom, Not, And, Or, Next, Eventually, Until, StrongRelease)


def _check_guarantee(g: Formula, source: Formula, prefixes: str) -> None:
    """Raise FormulaClassError unless the NNF ``g`` only uses guarantee operators."""
    for h in iter_subformulas(g):
        if not isinstance(h, _GUARANTEE):
            if prefixes == "good":
                msg = (f"{_text(source)} is not co-safe: the subformula {_text(h)} uses "
                       f"{h.symbol}, a safety operator (co-safe formulas in negation normal "
                       f"form use only X, F, U, M); use prefixes='bad' for safety formulas")
            else:
                msg = (f"{_text(source)} is not safe: its negation contains {_text(h)} "
                       f"(operator {h.symbol}), so the formula uses a guarantee operator "
                       f"(safe formulas in negation normal form use only X, G, R, W); "
                       f"use prefixes='good' for co-safe formulas")
            raise FormulaClassError(msg, subformula=h, operator=h.symbol)


def _prepare(formula: Formula | str, prefixes: str) -> tuple[Formula, Formula]:
    """(source formula, guarantee NNF whose good prefixes are wanted)."""
    if prefixes not in _PREFIXES:
        raise ValueError(f"prefixes must be one of {_PREFIXES!r}, not {prefixes!r}")
    if isinstance(formula, str):
        from ..logic.parser import parse
        formula = parse(formula)
    if not isinstance(formula, Formula):
        raise TypeError(f"formula must be a Formula or a string, not {type(formula).__name__}")
    try:
        from ..logic import classes as _classes
    except ImportError:  # pragma: no cover - depends on the logic stage
        _classes = None
    if _classes is not None:
        # the logic stage's check gives the best messages (with columns)
        (_classes.require_cosafe if prefixes == "good" else _classes.require_safe)(formula)
    g = _nnf(formula, neg=(prefixes == "bad"))
    _check_guarantee(g, formula, prefixes)
    return formula, g


def _natural_key(name: str) -> tuple:
    """Sort key putting ``p2`` before ``p10`` (the variable order of the diagrams)."""
    return tuple((0, int(part), "") if part.isdigit() else (1, 0, part)
                 for part in re.split(r"(\d+)", name) if part != "") + ((2, 0, name),)


# =========================================================================================
# progression
# =========================================================================================
class _Progression:
    """Symbolic formula progression; states are ROBDDs over obligation variables."""

    def __init__(self, order: list[str], bdd: BDD) -> None:
        self.b = bdd
        self.m = len(order)
        self.atom_level = {a: i for i, a in enumerate(order)}
        self.var_of: dict[Formula, int] = {}
        self.formula_of: list[Formula] = []
        self.monotone: list[bool] = []
        self.expansion: dict[int, int] = {}
        self._obl: dict[Formula, int] = {}
        self._exp: dict[Formula, int] = {}
        self._comp: dict[int, int] = {}

    def var(self, f: Formula) -> int:
        """The BDD of the obligation variable ``f``."""
        lv = self.var_of.get(f)
        if lv is None:
            lv = self.var_of[f] = self.m + len(self.formula_of)
            self.formula_of.append(f)
            self.monotone.append(not isinstance(f, Atom))
        return self.b.mk(lv, 0, 1)

    def obl(self, f: Formula) -> int:
        """``f`` as a Boolean function of obligation variables (holding now)."""
        r = self._obl.get(f)
        if r is not None:
            return r
        b = self.b
        if isinstance(f, Const):
            r = 1 if f.value else 0
        elif isinstance(f, Atom):
            r = self.var(f)
        elif isinstance(f, Not):
            r = b.not_(self.var(f.operand))
        elif isinstance(f, And):
            r = 1
            for g in f.operands:
                r = b.and_(r, self.obl(g))
        elif isinstance(f, Or):
            r = 0
            for g in f.operands:
                r = b.or_(r, self.obl(g))
        else:
            r = self.var(f)
        self._obl[f] = r
        return r

    def exp(self, f: Formula) -> int:
        """One-step unfolding of ``f``: a function of the current atoms and next obligations."""
        r = self._exp.get(f)
        if r is not None:
            return r
        b = self.b
        if isinstance(f, Const):
            r = 1 if f.value else 0
        elif isinstance(f, Atom):
            r = b.mk(self.atom_level[f.name], 0, 1)
        elif isinstance(f, Not):
            r = b.mk(self.atom_level[f.operand.name], 1, 0)
        elif isinstance(f, And):
            r = 1
            for g in f.operands:
                r = b.and_(r, self.exp(g))
        elif isinstance(f, Or):
            r = 0
            for g in f.operands:
                r = b.or_(r, self.exp(g))
        elif isinstance(f, Next):
            r = self.obl(f.operand)
        elif isinstance(f, Eventually):
            r = b.or_(self.exp(f.operand), self.var(f))
        elif isinstance(f, Until):
            r = b.or_(self.exp(f.right), b.and_(self.exp(f.left), self.var(f)))
        elif isinstance(f, StrongRelease):
            r = b.and_(self.exp(f.right), b.or_(self.exp(f.left), self.var(f)))
        else:  # pragma: no cover - excluded by _check_guarantee
            raise AssertionError(f"unexpected operator {f!r}")
        self._exp[f] = r
        return r

    def successor_diagram(self, state: int) -> int:
        """Substitute every obligation of ``state`` by its unfolding (simultaneously)."""
        comp = self._comp
        hit = comp.get(state)
        if hit is not None:
            return hit
        b = self.b
        if state < 2:
            return state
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

    __slots__ = ("bdd", "m", "states", "roots", "succ", "accepting")


def _explore(g: Formula, order: list[str], max_states: int) -> _Graph:
    node_limit = 10 * max_states + 100_000
    b = BDD(node_limit=node_limit)
    b.limit_hint = max_states
    prog = _Progression(order, b)
    m = prog.m
    init = prog.obl(g)
    index = {init: 0}
    states = [init]
    roots: list[int] = []
    succ: list[list[int]] = []
    level, lo_, hi_ = b.level, b.lo, b.hi
    i = 0
    while i < len(states):
        b.states_hint = len(states)
        root = prog.successor_diagram(states[i])
        roots.append(root)
        out: list[int] = []
        seen_out: set[int] = set()
        seen: set[int] = set()
        stack = [root]
        while stack:
            n = stack.pop()
            if level[n] < m:
                if n not in seen:
                    seen.add(n)
                    stack.append(hi_[n])
                    stack.append(lo_[n])
                continue
            j = index.get(n)
            if j is None:
                j = index[n] = len(states)
                states.append(n)
                if j >= max_states:
                    raise AutomatonTooLargeError(
                        f"translation stopped: more than {max_states:,} states were built "
                        f"(limit max_states={max_states:,}); the automaton is too large for "
                        f"this limit. Raise max_states or simplify the formula.",
                        limit=max_states, reached=j + 1)
            if j not in seen_out:
                seen_out.add(j)
                out.append(j)
        succ.append(out)
        i += 1
    graph = _Graph()
    graph.bdd, graph.m, graph.states, graph.roots, graph.succ = b, m, states, roots, succ
    graph.accepting = _accepting(states, succ)
    return graph


def _accepting(states: list[int], succ: list[list[int]]) -> list[bool]:
    """Least fixpoint: accepting iff every successor is accepting, from the ``true`` state."""
    n = len(states)
    acc = [False] * n
    pending = [len(s) for s in succ]
    preds: list[list[int]] = [[] for _ in range(n)]
    for q, out in enumerate(succ):
        for s in out:
            preds[s].append(q)
    queue = [q for q in range(n) if states[q] == 1]
    for q in queue:
        acc[q] = True
    while queue:
        s = queue.pop()
        for q in preds[s]:
            pending[q] -= 1
            if pending[q] == 0 and not acc[q]:
                acc[q] = True
                queue.append(q)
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
    if N == 0 or S <= 1:
        return [int(a) for a in acc]
    rng = np.random.default_rng(12345)
    channels = 2
    arr = np.asarray(nodes, dtype=np.int64).reshape(N, 3)
    lev = arr[:, 0]

    def ix(r):  # reference -> index into the value array (leaves first, then nodes)
        return np.where(r < 0, ~r, S + r)

    lo_ix, hi_ix = ix(arr[:, 1]), ix(arr[:, 2])
    root_ix = ix(np.asarray(roots, dtype=np.int64))
    by_level = [np.nonzero(lev == L)[0] for L in range(m)]
    by_level = [(L, idx, lo_ix[idx], hi_ix[idx] ) for L, idx in enumerate(by_level) if idx.size]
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


def _refine(nodes, roots, block: list[int]) -> list[int]:
    """Moore refinement (exact) from an initial partition coarser than language equivalence."""
    S = len(roots)
    while True:
        members: dict[int, list[int]] = {}
        for q in range(S):
            members.setdefault(block[q], []).append(q)
        big = [qs for qs in members.values() if len(qs) > 1]
        if not big:
            return block
        memo: dict[int, int] = {}
        uniq: dict[tuple[int, int, int], int] = {}

        def sig(r: int) -> int:
            if r < 0:
                return -1 - block[~r]
            hit = memo.get(r)
            if hit is not None:
                return hit
            level, lo, hi = nodes[r]
            a, c = sig(lo), sig(hi)
            if a == c:
                res = a
            else:
                key = (level, a, c)
                res = uniq.get(key)
                if res is None:
                    res = uniq[key] = len(uniq)
            memo[r] = res
            return res

        next_id = max(block) + 1
        new_block = list(block)
        changed = False
        for qs in big:
            groups: dict[int, list[int]] = {}
            for q in qs:
                groups.setdefault(sig(roots[q]), []).append(q)
            if len(groups) > 1:
                changed = True
                for k, grp in enumerate(groups.values()):
                    if k == 0:
                        continue
                    for q in grp:
                        new_block[q] = next_id
                    next_id += 1
        if not changed:
            return block
        block = new_block


def _quotient(nodes, roots, block: list[int], acc: list[bool]):
    """Minimal automaton: BFS-numbered states, canonical shared diagram, accepting set."""
    rep: dict[int, int] = {}
    for q, bl in enumerate(block):
        rep.setdefault(bl, q)
    memo: dict[int, int] = {}
    uniq: dict[tuple[int, int, int], int] = {}
    qnodes: list[tuple[int, int, int]] = []

    def sig(r: int) -> int:  # diagram with leaves ~block
        if r < 0:
            return ~block[~r]
        hit = memo.get(r)
        if hit is not None:
            return hit
        level, lo, hi = nodes[r]
        a, c = sig(lo), sig(hi)
        if a == c:
            res = a
        else:
            key = (level, a, c)
            res = uniq.get(key)
            if res is None:
                res = uniq[key] = len(qnodes)
                qnodes.append(key)
        memo[r] = res
        return res

    qroot = {bl: sig(roots[q]) for bl, q in rep.items()}
    # BFS numbering from the initial block; successors depth-first, low branch first
    number = {block[0]: 0}
    order = [block[0]]
    i = 0
    while i < len(order):
        stack = [qroot[order[i]]]
        seen: set[int] = set()
        while stack:
            r = stack.pop()
            if r < 0:
                bl = ~r
                if bl not in number:
                    number[bl] = len(order)
                    order.append(bl)
                continue
            if r in seen:
                continue
            seen.add(r)
            _, lo, hi = qnodes[r]
            stack.append(hi)
            stack.append(lo)
        i += 1

    def relabel(r: int) -> int:
        return ~number[~r] if r < 0 else r

    renamed = [(lv, relabel(lo), relabel(hi)) for lv, lo, hi in qnodes]
    new_roots = [relabel(qroot[bl]) for bl in order]
    nodes_c, roots_c = canonical_diagram(renamed, new_roots)
    accepting = frozenset(number[bl] for bl in order if acc[rep[bl]])
    return len(order), nodes_c, roots_c, accepting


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
        raise ValueError(f"max_states must be a positive integer, not {max_states!r}")
    source, g = _prepare(formula, prefixes)
    atoms = sorted({h.name for h in iter_subformulas(source) if isinstance(h, Atom)})
    order = sorted(atoms, key=_natural_key)
    old_limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old_limit, 20_000))
    try:
        graph = _explore(g, order, max_states)
        nodes, roots = _flatten(graph)
        del graph.bdd
        block = _fingerprint_blocks(nodes, roots, graph.accepting, len(order))
        block = _refine(nodes, roots, block)
        n, qnodes, qroots, accepting = _quotient(nodes, roots, block, graph.accepting)
    finally:
        sys.setrecursionlimit(old_limit)
    return Automaton(atoms=tuple(atoms), num_states=n, accepting=accepting, prefixes=prefixes,
                     formula=source, _order=tuple(order), _nodes=qnodes, _roots=qroots)
