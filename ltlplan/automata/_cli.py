"""``ltlplan translate``: print the good-prefix (or bad-prefix) automaton of a formula.

Examples
--------
>>> from ltlplan.cli import main
>>> main(["translate", "F p"])  # doctest: +NORMALIZE_WHITESPACE
good prefixes of F p
2 states (rejecting sink counted when there is one; this automaton has none), 3 edges, atoms: p
initial state: 0; accepting: 1 (accepting sink)
state  accepting  edges
0      no         -> 0 [!p]   -> 1 [p]
1      yes        -> 1 [true]
0
"""

from __future__ import annotations

import argparse

from .automaton import Automaton, _formula_text

__all__ = ["register", "format_text"]


def format_text(a: Automaton) -> str:
    """A readable table of the states and edges of ``a``, with counts and the sink convention.

    Examples
    --------
    >>> from ltlplan.automata import translate
    >>> from ltlplan.logic.syntax import Atom, Always
    >>> print(format_text(translate(Always(Atom("p")), prefixes="bad")))
    bad prefixes of G p
    2 states (rejecting sink counted when there is one; this automaton has none), 3 edges, atoms: p
    initial state: 0; accepting: 1 (accepting sink)
    state  accepting  edges
    0      no         -> 1 [!p]   -> 0 [p]
    1      yes        -> 1 [true]
    """
    kind = "good" if a.prefixes == "good" else "bad"
    rej = a.rejecting_sink
    sink_note = (f"rejecting sink {rej} counted" if rej is not None
                 else "rejecting sink counted when there is one; this automaton has none")
    acc = sorted(a.accepting)
    acc_text = ", ".join(map(str, acc)) if acc else "none"
    if a.sink is not None and acc == [a.sink]:
        acc_text += " (accepting sink)"
    lines = [f"{kind} prefixes of {_formula_text(a.formula)}",
             f"{a.num_states} states ({sink_note}), {a.num_edges} edges, "
             f"atoms: {', '.join(a.atoms) if a.atoms else '(none)'}",
             f"initial state: {a.initial}; accepting: {acc_text}",
             "state  accepting  edges"]
    for q in a.states:
        edges = "   ".join(f"-> {s} [{a.label(q, s)}]" for s in a.successors(q))
        lines.append(f"{q:<6} {'yes' if q in a.accepting else 'no':<10} {edges}")
    return "\n".join(lines)


def _handler(args: argparse.Namespace) -> int:
    from .translate import translate

    from ..errors import FormulaClassError

    try:
        a = translate(args.formula, prefixes="bad" if args.safe else "good",
                      max_states=args.max_states)
    except FormulaClassError as exc:
        from ..logic import is_cosafe, is_safe, parse

        f = parse(args.formula)
        if not args.safe and is_safe(f):
            raise FormulaClassError(f"{exc}\n  hint: the formula is safe: add --safe for the DFA "
                                    "of its bad prefixes", subformula=exc.subformula,
                                    operator=exc.operator, column=exc.column) from None
        if args.safe and is_cosafe(f):
            raise FormulaClassError(f"{exc}\n  hint: the formula is co-safe: drop --safe for the "
                                    "DFA of its good prefixes", subformula=exc.subformula,
                                    operator=exc.operator, column=exc.column) from None
        raise
    if args.format == "hoa":
        out = a.to_hoa().rstrip("\n")
    elif args.format == "dot":
        out = a.to_dot()
    elif args.format == "json":
        out = a.to_json(indent=2)
    else:
        out = format_text(a)
    print(out)
    return 0


def _positive(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {n}")
    return n


def register(subparsers) -> None:
    """Add the ``translate`` sub-command."""
    p = subparsers.add_parser(
        "translate", help="print the minimal DFA of good (or, with --safe, bad) prefixes",
        description=("Translate a co-safe formula into the minimal complete DFA of its good "
                     "prefixes, or with --safe a safe formula into the DFA of its bad prefixes. "
                     "States are 0..n-1 in breadth-first order from the initial state 0; the "
                     "rejecting sink is counted when it exists."))
    p.add_argument("formula", help='the formula, e.g. "F p2 & (!p2 U p1)"')
    p.add_argument("--safe", action="store_true",
                   help="the formula is safe: build the automaton of its bad prefixes")
    p.add_argument("--format", choices=("text", "hoa", "dot", "json"), default="text",
                   help="output format (default: text)")
    p.add_argument("--max-states", type=_positive, default=100_000, metavar="N",
                   help="stop when the construction builds more than N states (default 100000)")
    p.set_defaults(handler=_handler)
