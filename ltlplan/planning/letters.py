"""Letters the workspace can produce.

A *letter* is the set of predicates that are true at one instant (a ``frozenset`` of
predicate names).  Over ``|AP|`` predicates there are ``2^|AP|`` letters, but most cannot
occur: the paper assumes that the tracking predicates are pairwise disjoint (a state cannot be
within ``eps`` of two different references at once), and a mission may declare further
*exclusive groups* (at most one predicate of a group is true) and *constraints* (propositional
formulas every letter satisfies).  The planner searches only the letters that respect them.

Size bound: with disjoint exclusive groups ``g_1..g_k`` and ``f`` predicates in no group,

    |letters| <= (|g_1| + 1) * ... * (|g_k| + 1) * 2^f

(overlapping groups and constraints only make it smaller).  The enumeration prunes on the
groups as it goes, so it costs time proportional to that bound, not to ``2^|AP|``, and it stops
with a :class:`~ltlplan.errors.MissionError` once more than ``max_letters`` letters survive.

Examples
--------
>>> from ltlplan.logic.syntax import Atom, Not, and_
>>> letters = producible_letters(["p1", "p2", "p3"], exclusive=[{"p1", "p2"}])
>>> [format_letter(a) for a in letters]
['{}', '{p1}', '{p2}', '{p3}', '{p1, p3}', '{p2, p3}']
>>> holds(and_(Atom("p1"), Not(Atom("p2"))), frozenset({"p1"}))
True
"""

from __future__ import annotations

from typing import Iterable, Sequence

from ..errors import MissionError
from ..logic.syntax import (And, Atom, Const, Equiv, Formula, Implies, Next, Not, Or, Xor,
                            iter_subformulas)

__all__ = ["Letter", "holds", "producible_letters", "letter_bound", "letter_key",
           "format_letter", "default_exclusive", "formula_atoms", "uses_next",
           "DEFAULT_MAX_LETTERS"]

#: a letter: the set of true predicate names
Letter = frozenset

#: refuse letter sets larger than this unless the caller raises the limit
DEFAULT_MAX_LETTERS = 4096


def holds(formula: Formula, letter: frozenset[str]) -> bool:
    """Truth value of a propositional formula in a letter (atoms in ``letter`` are true).

    Parameters
    ----------
    formula : Formula
        Built from constants, atoms and the Boolean connectives only.
    letter : frozenset of str

    Raises
    ------
    ValueError
        If the formula has a temporal operator.

    Examples
    --------
    >>> from ltlplan.logic.syntax import Atom, Implies
    >>> holds(Implies(Atom("a"), Atom("b")), frozenset({"a"}))
    False
    """
    if isinstance(formula, Const):
        return formula.value
    if isinstance(formula, Atom):
        return formula.name in letter
    if isinstance(formula, Not):
        return not holds(formula.operand, letter)
    if isinstance(formula, And):
        return all(holds(g, letter) for g in formula.operands)
    if isinstance(formula, Or):
        return any(holds(g, letter) for g in formula.operands)
    if isinstance(formula, Implies):
        return (not holds(formula.left, letter)) or holds(formula.right, letter)
    if isinstance(formula, Equiv):
        return holds(formula.left, letter) == holds(formula.right, letter)
    if isinstance(formula, Xor):
        return holds(formula.left, letter) != holds(formula.right, letter)
    raise ValueError(f"{type(formula).__name__} ({formula.symbol}) is not propositional: "
                     "a letter constraint may use only !, &, |, ->, <->, xor")


def formula_atoms(formula: Formula | None) -> frozenset[str]:
    """Names of the atoms of a formula (empty for None).

    Examples
    --------
    >>> from ltlplan.logic.syntax import Atom, Eventually, and_
    >>> sorted(formula_atoms(and_(Eventually(Atom("b")), Atom("a"))))
    ['a', 'b']
    """
    if formula is None:
        return frozenset()
    return frozenset(g.name for g in iter_subformulas(formula) if isinstance(g, Atom))


def uses_next(*formulas: Formula | None) -> bool:
    """Whether any of the formulas contains ``X``.

    Examples
    --------
    >>> from ltlplan.logic.syntax import Atom, Next
    >>> uses_next(Atom("a"), Next(Atom("b")))
    True
    """
    return any(isinstance(g, Next) for f in formulas if f is not None for g in iter_subformulas(f))


def default_exclusive(predicates) -> tuple[frozenset[str], ...]:
    """The paper's assumption: one group with every tracking predicate (if there are two or more).

    Examples
    --------
    >>> from ltlplan.planning.predicates import TrackPredicate, InsidePredicate
    >>> preds = {"p1": TrackPredicate("p1", "z1", 0.1, (0,)),
    ...          "p2": TrackPredicate("p2", "z2", 0.1, (0,)), "p3": InsidePredicate("p3", "box")}
    >>> [sorted(g) for g in default_exclusive(preds)]
    [['p1', 'p2']]
    """
    track = frozenset(name for name, p in predicates.items() if p.kind == "track")
    return (track,) if len(track) >= 2 else ()


def letter_key(letter: Iterable[str]) -> tuple:
    """Deterministic sort key: fewer true predicates first, then by sorted names.

    Examples
    --------
    >>> [sorted(a) for a in sorted([{"b"}, {"a", "b"}, set()], key=letter_key)]
    [[], ['b'], ['a', 'b']]
    """
    names = sorted(letter)
    return (len(names), tuple(names))


def format_letter(letter: Iterable[str]) -> str:
    """``{a, b}`` with sorted names.

    Examples
    --------
    >>> format_letter(frozenset({"p3", "p1"}))
    '{p1, p3}'
    """
    return "{" + ", ".join(sorted(letter)) + "}"


def letter_bound(names: Sequence[str], exclusive: Iterable[Iterable[str]] = ()) -> int:
    """Upper bound ``prod(|g|+1) * 2^f`` on the number of letters (groups made disjoint greedily).

    Examples
    --------
    >>> letter_bound(["p1", "p2", "p3"], [{"p1", "p2"}])
    6
    """
    left = set(names)
    bound = 1
    for g in exclusive:
        g = set(g) & left
        left -= g
        bound *= len(g) + 1
    return bound * 2 ** len(left)


def producible_letters(names: Iterable[str], exclusive: Iterable[Iterable[str]] = (),
                       constraints: Sequence[Formula] = (), *,
                       max_letters: int = DEFAULT_MAX_LETTERS) -> tuple[frozenset[str], ...]:
    """Every letter over ``names`` that respects the exclusive groups and the constraints.

    Parameters
    ----------
    names : iterable of str
        The predicates (atoms) the letters range over.
    exclusive : iterable of sets of str
        Groups of which at most one member is true (names outside ``names`` are ignored).
    constraints : sequence of Formula
        Propositional formulas every letter must satisfy (atoms outside ``names`` are false).
    max_letters : int
        Refuse (``MissionError``) when more letters than this survive.

    Returns
    -------
    tuple of frozenset of str
        Sorted by :func:`letter_key` (the empty letter first).

    Raises
    ------
    MissionError
        More than ``max_letters`` letters, or a constraint that no letter satisfies.

    Examples
    --------
    >>> from ltlplan.logic.syntax import Atom, Not, and_
    >>> letters = producible_letters(["a", "b"], constraints=[Not(and_(Atom("a"), Atom("b")))])
    >>> [format_letter(x) for x in letters]
    ['{}', '{a}', '{b}']
    """
    order = sorted(set(names))
    groups = [frozenset(g) & frozenset(order) for g in exclusive]
    groups = [g for g in groups if len(g) >= 2]
    member_of = {n: [i for i, g in enumerate(groups) if n in g] for n in order}
    budget = max(16 * max_letters, 1 << 16)  # leaves examined before giving up
    out: list[frozenset[str]] = []
    examined = 0
    used = [False] * len(groups)
    chosen: list[str] = []

    def too_many() -> MissionError:
        return MissionError(
            f"the predicates {', '.join(order)} allow more than {max_letters} letters "
            f"(bound {letter_bound(order, groups)}); planning would enumerate all of them",
            key="specification.exclusive",
            hint="declare which predicates cannot hold together (exclusive groups) or add "
                 "constraints, so that the set of producible letters stays small")

    def rec(i: int) -> None:
        nonlocal examined
        if i == len(order):
            examined += 1
            if examined > budget:
                raise too_many()
            letter = frozenset(chosen)
            if all(holds(c, letter) for c in constraints):
                out.append(letter)
                if len(out) > max_letters:
                    raise too_many()
            return
        rec(i + 1)  # order[i] false
        gs = member_of[order[i]]
        if not any(used[g] for g in gs):
            for g in gs:
                used[g] = True
            chosen.append(order[i])
            rec(i + 1)
            chosen.pop()
            for g in gs:
                used[g] = False

    rec(0)
    if not out:
        raise MissionError("no letter satisfies the constraints: the workspace could produce nothing",
                           key="specification.constraints")
    return tuple(sorted(out, key=letter_key))
