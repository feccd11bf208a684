"""``ltlplan parse``: print a formula in canonical, fully parenthesised form, its atoms and class.

Examples
--------
>>> from ltlplan.cli import main
>>> main(["parse", "F p U q"])
formula: (F p) U q
atoms:   p, q
class:   co-safe
0
>>> main(["parse", "[](p -> <>q)", "--style", "unicode"])
formula: □(p → (◇q))
atoms:   p, q
class:   neither
0
"""

from __future__ import annotations

import argparse

from ..logic.classes import formula_class
from ..logic.normal import atoms
from ..logic.parser import parse
from ..logic.printing import STYLES, atom_to_string, to_string

__all__ = ["register", "describe"]


def describe(text: str, style: str = "ascii") -> str:
    """The report printed by ``ltlplan parse TEXT``.

    Raises
    ------
    LTLSyntaxError
        If ``text`` is not a formula.

    Examples
    --------
    >>> print(describe('G !"x > 3"'))
    formula: G !"x > 3"
    atoms:   "x > 3"
    class:   safe
    """
    f = parse(text)
    names = sorted(atoms(f))
    return "\n".join([
        f"formula: {to_string(f, style)}",
        f"atoms:   {', '.join(atom_to_string(n) for n in names) if names else '(none)'}",
        f"class:   {formula_class(f)}",
    ])


def _handler(args: argparse.Namespace) -> int:
    print(describe(args.formula, args.style))
    return 0


def register(subparsers) -> None:
    """Add the ``parse`` sub-command to the ``ltlplan`` command line."""
    p = subparsers.add_parser(
        "parse", help="parse a formula; print it fully parenthesised, its atoms and its class",
        description="Parse an LTL formula (Spot syntax, ASCII or Unicode) and print it in "
                    "canonical, fully parenthesised form, with its atoms and its syntactic "
                    "class (co-safe, safe, both, neither).  A syntax error is printed with a "
                    "caret under the offending part and exits with code 2.")
    p.add_argument("formula", metavar="FORMULA", help='the formula, e.g. "F p2 & (!p2 U p1)"')
    p.add_argument("--style", choices=STYLES, default="ascii",
                   help="spelling of the printed formula (default: ascii)")
    p.set_defaults(handler=_handler)
