"""Parametrised co-safe formula families: the benchmark and test patterns of robotics missions.

Each function returns formula *text* over the atoms ``p1 .. pn``, fully parenthesised so that
ltlplan, flloat and LTLf2DFA read it alike.  :data:`FAMILIES` maps a family name to its builder.
Expected minimal good-prefix DFA sizes (rejecting sink counted; see docs/planning/automata.md):

==============  ============================================  ========================
name            formula                                       states
==============  ============================================  ========================
``coverage``    ``F p1 & ... & F pn``                         ``2^n``
``sequenced``   ``F(p1 & F(p2 & ... F pn))``                  ``n + 1``
``ordered``     sequenced visit ``& (!p2 U p1) & ...``        ``n + 2`` (n >= 2)
``strict``      ordered visit, no ``p_i`` recurring early     ``n + 2`` (n >= 2)
``right_until`` ``p1 U (p2 U (... U pn))``                    ``n + 1`` (n >= 2)
``left_until``  ``((p1 U p2) U p3) ... U pn``                 ``2^(n-1) + 1`` (n >= 2)
``xchain``      ``F(p1 & X(p2 & ... X pn))``                  ``2^(n-1) + 1``
``paper``       ``F p2 & (!p2 U p1)`` (``n`` ignored)         4
==============  ============================================  ========================

``strict`` is ``T1`` with ``Ti = (!pi & !p(i+1) & ... & !pn & !p(i-1)) U (pi & !p(i+1) & ... &
!pn & X T(i+1))`` and ``Tn = (!pn & !p(n-1)) U pn``: the p's are visited in order, no later p
holds before or with the first ``pi``, and ``p(i-1)`` does not hold again between the step after
its first visit and the first visit of ``pi`` (equivalent to the ordered visit plus the co-safe
"no recurrence" conditions; the tests check that both give equal automata).

Examples
--------
>>> from ltlplan.automata.families import FAMILIES, sequenced
>>> sequenced(3)
'F(p1 & F(p2 & F(p3)))'
>>> from ltlplan import translate
>>> [translate(FAMILIES["coverage"](n)).num_states for n in (1, 2, 3)]
[2, 4, 8]
"""

from __future__ import annotations

from typing import Callable

__all__ = ["coverage", "sequenced", "ordered", "strict", "right_until", "left_until", "xchain",
           "paper", "FAMILIES"]


def _p(i: int) -> str:
    return f"p{i}"


def coverage(n: int) -> str:
    """``F p1 & ... & F pn``: visit every target, in any order."""
    return " & ".join(f"F({_p(i)})" for i in range(1, n + 1))


def sequenced(n: int) -> str:
    """``F(p1 & F(p2 & ... F pn))``: visit the targets in this order (others may come between)."""
    f = f"F({_p(n)})"
    for i in range(n - 1, 0, -1):
        f = f"F({_p(i)} & {f})"
    return f


def ordered(n: int) -> str:
    """Sequenced visit, and no ``p(i+1)`` before the first ``pi``."""
    parts = [sequenced(n)] + [f"(!{_p(i + 1)} U {_p(i)})" for i in range(1, n)]
    return " & ".join(f"({x})" for x in parts) if n > 1 else parts[0]


def strict(n: int) -> str:
    """Ordered visit where no target recurs early (a nested until chain; see the module doc)."""
    f = None
    for i in range(n, 0, -1):
        later = [f"!{_p(j)}" for j in range(i + 1, n + 1)]
        forbid = [f"!{_p(i)}"] + later + ([f"!{_p(i - 1)}"] if i > 1 else [])
        right = " & ".join([_p(i)] + later + ([f"X({f})"] if f is not None else []))
        f = f"(({' & '.join(forbid)}) U ({right}))"
    assert f is not None
    return f


def right_until(n: int) -> str:
    """``p1 U (p2 U (... U pn))``."""
    f = _p(n)
    for i in range(n - 1, 0, -1):
        f = f"({_p(i)} U {f})"
    return f


def left_until(n: int) -> str:
    """``((p1 U p2) U p3) ... U pn``."""
    f = _p(1)
    for i in range(2, n + 1):
        f = f"({f} U {_p(i)})"
    return f


def xchain(n: int) -> str:
    """``F(p1 & X(p2 & ... X pn))``: the targets on consecutive steps."""
    f = _p(n)
    for i in range(n - 1, 0, -1):
        f = f"({_p(i)} & X({f}))"
    return f"F({f})"


def paper(n: int = 0) -> str:
    """The paper's ``F p2 & (!p2 U p1)`` (``n`` is ignored)."""
    return "F(p2) & (!p2 U p1)"


#: family name -> builder ``n -> formula text``
FAMILIES: dict[str, Callable[[int], str]] = {
    "coverage": coverage, "sequenced": sequenced, "ordered": ordered, "strict": strict,
    "right_until": right_until, "left_until": left_until, "xchain": xchain, "paper": paper,
}
