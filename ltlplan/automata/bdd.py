"""A small reduced ordered binary decision diagram (ROBDD) package.

Only what the translator and the automaton need: hash-consed nodes (so two
equivalent Boolean functions over the same order are the *same* integer), the
operations ``and``/``or``/``not``/``ite`` with operation caches, cofactors,
and an irredundant sum-of-products cover (Minato-Morreale ISOP) used to print
small edge guards.

Nodes are integers: ``0`` is false, ``1`` is true, and any other node ``n`` is
the decision ``if var(n) then hi(n) else lo(n)``.  Variables are integer
*levels*; smaller levels are nearer the root.

Examples
--------
>>> b = BDD()
>>> x, y = b.var_node(0), b.var_node(1)
>>> f = b.and_(x, b.not_(y))
>>> b.or_(f, b.and_(x, y)) == x          # canonical: x & !y | x & y is x
True
>>> b.isop(b.or_(x, y))
[((0, True),), ((1, True),)]
"""

from __future__ import annotations

from ..errors import AutomatonTooLargeError

__all__ = ["BDD", "FALSE_NODE", "TRUE_NODE"]

FALSE_NODE = 0
TRUE_NODE = 1
_TERMINAL_LEVEL = 1 << 30
_K = 1 << 31  # packing factor for integer cache keys (node ids stay far below)


class BDD:
    """A hash-consed ROBDD manager.

    Parameters
    ----------
    node_limit : int or None
        When more nodes than this would be created, raise
        :class:`~ltlplan.errors.AutomatonTooLargeError` (``reached`` is the
        value of :attr:`states_hint`, set by the caller).

    Examples
    --------
    >>> b = BDD()
    >>> b.and_(b.var_node(3), TRUE_NODE) == b.var_node(3)
    True
    """

    __slots__ = ("level", "lo", "hi", "_unique", "_and", "_or", "_not", "_ite",
                 "node_limit", "states_hint", "limit_hint")

    def __init__(self, node_limit: int | None = None) -> None:
        self.level: list[int] = [_TERMINAL_LEVEL, _TERMINAL_LEVEL]
        self.lo: list[int] = [0, 1]
        self.hi: list[int] = [0, 1]
        self._unique: dict[int, int] = {}
        self._and: dict[int, int] = {}
        self._or: dict[int, int] = {}
        self._not: dict[int, int] = {}
        self._ite: dict[tuple[int, int, int], int] = {}
        self.node_limit = node_limit
        self.states_hint = 0
        self.limit_hint = 0

    def __len__(self) -> int:
        return len(self.level)

    # -- construction ---------------------------------------------------------------------
    def mk(self, v: int, lo: int, hi: int) -> int:
        """The node ``if v then hi else lo`` (reduced and hash-consed)."""
        if lo == hi:
            return lo
        key = (v * _K + lo) * _K + hi
        n = self._unique.get(key)
        if n is None:
            n = len(self.level)
            if self.node_limit is not None and n > self.node_limit:
                k = self.states_hint
                raise AutomatonTooLargeError(
                    f"translation stopped: the symbolic transition relation exceeded "
                    f"{self.node_limit:,} decision-diagram nodes with {k:,} state"
                    f"{'' if k == 1 else 's'} built (max_states={self.limit_hint:,} allows "
                    f"10 nodes per state); the automaton would be too large. Raise "
                    f"max_states or simplify the formula.",
                    limit=self.limit_hint, reached=k)
            self.level.append(v)
            self.lo.append(lo)
            self.hi.append(hi)
            self._unique[key] = n
        return n

    def var_node(self, v: int, positive: bool = True) -> int:
        """The function ``v`` (or ``!v``)."""
        return self.mk(v, 0, 1) if positive else self.mk(v, 1, 0)

    # -- operations -----------------------------------------------------------------------
    def and_(self, a: int, b: int) -> int:
        """Conjunction."""
        if a == 0 or b == 0:
            return 0
        if a == 1:
            return b
        if b == 1 or a == b:
            return a
        if a > b:
            a, b = b, a
        key = a * _K + b
        r = self._and.get(key)
        if r is not None:
            return r
        level = self.level
        la, lb = level[a], level[b]
        if la == lb:
            r = self.mk(la, self.and_(self.lo[a], self.lo[b]), self.and_(self.hi[a], self.hi[b]))
        elif la < lb:
            r = self.mk(la, self.and_(self.lo[a], b), self.and_(self.hi[a], b))
        else:
            r = self.mk(lb, self.and_(a, self.lo[b]), self.and_(a, self.hi[b]))
        self._and[key] = r
        return r

    def or_(self, a: int, b: int) -> int:
        """Disjunction."""
        if a == 1 or b == 1:
            return 1
        if a == 0:
            return b
        if b == 0 or a == b:
            return a
        if a > b:
            a, b = b, a
        key = a * _K + b
        r = self._or.get(key)
        if r is not None:
            return r
        level = self.level
        la, lb = level[a], level[b]
        if la == lb:
            r = self.mk(la, self.or_(self.lo[a], self.lo[b]), self.or_(self.hi[a], self.hi[b]))
        elif la < lb:
            r = self.mk(la, self.or_(self.lo[a], b), self.or_(self.hi[a], b))
        else:
            r = self.mk(lb, self.or_(a, self.lo[b]), self.or_(a, self.hi[b]))
        self._or[key] = r
        return r

    def not_(self, a: int) -> int:
        """Negation."""
        if a < 2:
            return 1 - a
        r = self._not.get(a)
        if r is None:
            r = self.mk(self.level[a], self.not_(self.lo[a]), self.not_(self.hi[a]))
            self._not[a] = r
        return r

    def ite(self, f: int, g: int, h: int) -> int:
        """If-then-else ``f ? g : h``."""
        if f == 1:
            return g
        if f == 0:
            return h
        if g == h:
            return g
        if g == 1 and h == 0:
            return f
        if g == 0 and h == 1:
            return self.not_(f)
        if g == 1:
            return self.or_(f, h)
        if g == 0:
            return self.and_(self.not_(f), h)
        if h == 0:
            return self.and_(f, g)
        if h == 1:
            return self.or_(self.not_(f), g)
        key = (f, g, h)
        r = self._ite.get(key)
        if r is not None:
            return r
        level = self.level
        v = min(level[f], level[g], level[h])
        f0, f1 = self.cofactors(f, v)
        g0, g1 = self.cofactors(g, v)
        h0, h1 = self.cofactors(h, v)
        r = self.mk(v, self.ite(f0, g0, h0), self.ite(f1, g1, h1))
        self._ite[key] = r
        return r

    def cofactors(self, a: int, v: int) -> tuple[int, int]:
        """``(a[v:=0], a[v:=1])`` for a variable ``v`` at or above the top of ``a``."""
        if self.level[a] == v:
            return self.lo[a], self.hi[a]
        return a, a

    def clear_caches(self) -> None:
        """Drop the operation caches (the nodes stay)."""
        self._and.clear()
        self._or.clear()
        self._not.clear()
        self._ite.clear()

    # -- covers ---------------------------------------------------------------------------
    def isop(self, f: int) -> list[tuple[tuple[int, bool], ...]]:
        """An irredundant sum-of-products cover of ``f`` (Minato-Morreale).

        Returns a list of cubes; a cube is a tuple of ``(level, positive)``
        literals ordered by level.  ``[]`` is false, ``[()]`` is true.
        """
        memo: dict[tuple[int, int], tuple[list, int]] = {}

        def rec(lo_f: int, up_f: int) -> tuple[list, int]:
            if lo_f == 0:
                return [], 0
            if up_f == 1:
                return [()], 1
            key = (lo_f, up_f)
            hit = memo.get(key)
            if hit is not None:
                return hit
            v = min(self.level[lo_f], self.level[up_f])
            l0, l1 = self.cofactors(lo_f, v)
            u0, u1 = self.cofactors(up_f, v)
            c0, f0 = rec(self.and_(l0, self.not_(u1)), u0)
            c1, f1 = rec(self.and_(l1, self.not_(u0)), u1)
            ls = self.or_(self.and_(l0, self.not_(f0)), self.and_(l1, self.not_(f1)))
            cs, fs = rec(ls, self.and_(u0, u1))
            x = self.var_node(v)
            res = self.or_(fs, self.or_(self.and_(self.not_(x), f0), self.and_(x, f1)))
            cover = ([((v, False),) + c for c in c0] + [((v, True),) + c for c in c1] + cs)
            memo[key] = (cover, res)
            return cover, res

        return rec(f, f)[0]

    def size(self, roots) -> int:
        """Number of internal nodes reachable from ``roots``."""
        seen: set[int] = set()
        stack = [r for r in roots if r > 1]
        while stack:
            n = stack.pop()
            if n in seen:
                continue
            seen.add(n)
            for c in (self.lo[n], self.hi[n]):
                if c > 1 and c not in seen:
                    stack.append(c)
        return len(seen)
