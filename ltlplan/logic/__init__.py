"""LTL front end: syntax, parser, printing, normal forms, syntactic classes, semantics on words.

Examples
--------
>>> from ltlplan.logic import parse, to_string, nnf, is_cosafe
>>> f = parse("F p2 & (!p2 U p1)")
>>> to_string(f)
'(F p2) & ((!p2) U p1)'
>>> is_cosafe(f)
True
"""

from .classes import formula_class, is_cosafe, is_safe, require_cosafe, require_safe
from .normal import atoms, is_nnf, nnf, simplify
from .parser import MAX_DEPTH, parse
from .printing import to_string
from .semantics import holds_lasso, holds_ltlf
from .syntax import (FALSE, TRUE, Always, And, Atom, Const, Equiv, Eventually, Formula, Implies,
                     Next, Not, Or, Release, Span, StrongRelease, Until, WeakUntil, Xor, and_,
                     depth, fold, iter_subformulas, not_, or_)

__all__ = [
    "parse", "to_string", "nnf", "simplify", "atoms", "is_nnf", "is_cosafe", "is_safe",
    "require_cosafe", "require_safe", "formula_class", "holds_lasso", "holds_ltlf", "MAX_DEPTH",
    "Formula", "Span", "Const", "Atom", "Not", "And", "Or", "Implies", "Equiv", "Xor", "Next",
    "Eventually", "Always", "Until", "Release", "WeakUntil", "StrongRelease", "TRUE", "FALSE",
    "and_", "or_", "not_", "iter_subformulas", "fold", "depth",
]
