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
import sys
from typing import Iterable, Iterator, TextIO

from ..automata.automaton import Automaton
from ..automata.translate import translate
from ..errors import FormulaClassError
from ..logic import is_cosafe, is_safe, parse, to_string

__all__ = ["register", "format_text", "iter_text"]


def _summary(a: Automaton) -> list[str]:
    kind = "good" if a.prefixes == "good" else "bad"
    rej = a.rejecting_sink
    sink_note = (f"rejecting sink {rej} counted" if rej is not None
                 else "rejecting sink counted when there is one; this automaton has none")
    acc = sorted(a.accepting)
    acc_text = ", ".join(map(str, acc)) if acc else "none"
    if a.sink is not None and acc == [a.sink]:
        acc_text += " (accepting sink)"
    what = "an automaton read from HOA" if a.formula is None else to_string(a.formula)
    return [f"{kind} prefixes of {what}",
            f"{a.num_states} states ({sink_note}), {a.num_edges} edges, "
            f"atoms: {', '.join(a.atoms) if a.atoms else '(none)'}",
            f"initial state: {a.initial}; accepting: {acc_text}"]


def iter_text(a: Automaton) -> Iterator[str]:
    """The lines of :func:`format_text`, one state at a time (nothing is kept in memory).

    Examples
    --------
    >>> from ltlplan.automata import translate
    >>> from ltlplan.logic.syntax import Atom, Eventually
    >>> list(iter_text(translate(Eventually(Atom("p")))))[-1]
    '1      yes        -> 1 [true]'
    """
    yield from _summary(a)
    yield "state  accepting  edges"
    accepting = a.accepting
    labels = a._labels
    for q in a.states:
        edges = "   ".join([f"-> {s} [{g}]" for s, g in labels(q, "text")])
        yield f"{q:<6} {'yes' if q in accepting else 'no':<10} {edges}"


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
    return "\n".join(iter_text(a))


def _write_lines(lines: Iterable[str], out: TextIO, chunk: int = 1 << 20) -> None:
    """Write ``lines`` (each followed by a newline) in chunks of about ``chunk`` characters."""
    buf: list[str] = []
    size = 0
    for line in lines:
        buf.append(line)
        size += len(line)
        if size >= chunk:
            buf.append("")
            out.write("\n".join(buf))
            buf.clear()
            size = 0
    if buf:
        buf.append("")
        out.write("\n".join(buf))


def _handler(args: argparse.Namespace) -> int:
    try:
        a = translate(args.formula, prefixes="bad" if args.safe else "good",
                      max_states=args.max_states)
    except FormulaClassError as exc:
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
    out = sys.stdout
    if args.summary:
        _write_lines(_summary(a), out)
        return 0
    if args.format == "hoa":
        lines: Iterable[str] = a.iter_hoa()
    elif args.format == "dot":
        lines = a.iter_dot()
    elif args.format == "json":
        lines = a.iter_json()
    else:
        lines = iter_text(a)
    if args.format != "text":  # the summary, where it cannot spoil the document
        print(f"ltlplan translate: {a.num_states} states, {a.num_edges} edges, "
              f"{len(a.atoms)} atoms; {args.format} on standard output", file=sys.stderr)
    _write_lines(lines, out)
    out.flush()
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
                   help="output format (default: text, a summary and a table of the states); "
                        "the automaton is written one state at a time, and for hoa, dot and "
                        "json a one-line summary goes to standard error")
    p.add_argument("--summary", action="store_true",
                   help="print only the summary (states, edges, atoms, acceptance)")
    p.add_argument("--max-states", type=_positive, default=100_000, metavar="N",
                   help="stop when the construction builds more than N states (default 100000)")
    p.set_defaults(handler=_handler)
