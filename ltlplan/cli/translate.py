"""``ltlplan translate``: print the good-prefix (or bad-prefix) DFA of a formula, or with
``--buchi`` a Büchi automaton of any LTL formula; ``-F FILE`` (``-``: standard input) reads one
formula a line and writes the automata one after the other.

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
from typing import Any, Iterable, Iterator, TextIO

from ..automata.automaton import Automaton
from ..automata.buchi import BuchiAutomaton, translate_buchi
from ..automata.translate import translate
from ..errors import FormulaClassError, InvalidArgumentError, LTLSyntaxError
from ..logic import is_cosafe, is_safe, parse, to_string
from ..mission.yamlsafe import read_text_file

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


#: largest formula file ``-F`` reads (and standard input), in bytes
MAX_FORMULA_BYTES = 10_000_000


def _formulas(args: argparse.Namespace) -> list[tuple[str, str, str | None, int]]:
    """(formula text, where, file text, line) of the command line's formula and ``-F`` files.

    A ``-F`` file (``-``: standard input) holds one formula a line; blank lines and lines
    starting with ``#`` are skipped.
    """
    out: list[tuple[str, str, str | None, int]] = []
    if args.formula is not None:
        out.append((args.formula, "the formula", None, 1))
    for name in args.files or ():
        if name == "-":
            text = sys.stdin.read(MAX_FORMULA_BYTES + 1)
            if len(text) > MAX_FORMULA_BYTES:
                raise InvalidArgumentError(f"standard input: more than {MAX_FORMULA_BYTES} bytes "
                                           "of formulas")
            shown = "<stdin>"
        else:
            text = read_text_file(name, max_bytes=MAX_FORMULA_BYTES, what="formula file")
            shown = name
        for i, line in enumerate(text.split("\n"), 1):
            if line.strip() and not line.lstrip().startswith("#"):
                out.append((line, shown, text, i))
    if not out:
        raise InvalidArgumentError("no formula: give one, or -F FILE (one formula a line; - for "
                                   "standard input)")
    return out


def _parse_at(text: str, where: str, whole: str | None, line: int):
    """Parse one formula; a syntax error in a file names the file and its line."""
    try:
        return parse(text)
    except LTLSyntaxError as exc:
        if whole is None:
            raise
        raise LTLSyntaxError(f"{where}: {exc.reason}", line=line, column=exc.column, text=whole,
                             length=exc.length, hint=exc.hint) from None


def _dfa(f, text: str, args: argparse.Namespace) -> Automaton:
    try:
        return translate(f, prefixes="bad" if args.safe else "good", max_states=args.max_states)
    except FormulaClassError as exc:
        hint = None
        if not args.safe and is_safe(f):
            hint = "the formula is safe: add --safe for the DFA of its bad prefixes"
        elif args.safe and is_cosafe(f):
            hint = "the formula is co-safe: drop --safe for the DFA of its good prefixes"
        else:
            hint = "the formula is neither co-safe nor safe: add --buchi for a Büchi automaton"
        raise FormulaClassError(f"{exc}\n  hint: {hint}", subformula=exc.subformula,
                                operator=exc.operator, column=exc.column) from None


def _lines_of(a: Any, fmt: str) -> Iterable[str]:
    if fmt == "hoa":
        return a.iter_hoa()
    if fmt == "dot":
        return a.iter_dot()
    if fmt == "json":
        return a.iter_json()
    return a.iter_text() if isinstance(a, BuchiAutomaton) else iter_text(a)


def _handler(args: argparse.Namespace) -> int:
    if args.buchi and args.safe:
        raise InvalidArgumentError("--safe and --buchi cannot be used together (--buchi takes "
                                   "any formula)")
    if args.tgba and not args.buchi:
        raise InvalidArgumentError("--tgba goes with --buchi (a transition-based generalized "
                                   "Büchi automaton)")
    items = _formulas(args)
    if args.format == "json" and (args.buchi or len(items) > 1):
        raise InvalidArgumentError("--format json writes one DFA: use hoa for Büchi automata or "
                                   "for several formulas (one HOA stream, as Spot writes)")
    parsed = [_parse_at(text, where, whole, line) for text, where, whole, line in items]
    out = sys.stdout  # every formula parses before anything is written
    for k, ((text, _where, _whole, _line), f) in enumerate(zip(items, parsed)):
        a: Any = (translate_buchi(f, state_based=not args.tgba, max_states=args.max_states)
                  if args.buchi else _dfa(f, text, args))
        if args.summary:
            _write_lines(a.summary() if isinstance(a, BuchiAutomaton) else _summary(a), out)
            continue
        if args.format == "text" and k > 0:
            out.write("\n")  # a blank line between the tables of several formulas
        if args.format != "text":  # the summary, where it cannot spoil the document
            print(f"ltlplan translate: {a.num_states} states, {a.num_edges} edges, "
                  f"{len(a.atoms)} atoms; {args.format} on standard output", file=sys.stderr)
        _write_lines(_lines_of(a, args.format), out)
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
        "translate", help="print the minimal DFA of good (or, with --safe, bad) prefixes, or "
                          "with --buchi a Büchi automaton",
        description=("Translate a co-safe formula into the minimal complete DFA of its good "
                     "prefixes, or with --safe a safe formula into the DFA of its bad prefixes, "
                     "or with --buchi any LTL formula into a Büchi automaton. "
                     "States are 0..n-1 in breadth-first order from the initial state 0; the "
                     "rejecting sink is counted when it exists."))
    p.add_argument("formula", nargs="?", default=None,
                   help='the formula, e.g. "F p2 & (!p2 U p1)" (or give -F)')
    p.add_argument("-F", dest="files", action="append", metavar="FILE",
                   help="read formulas from FILE, one a line (blank lines and # comments "
                        "skipped; - for standard input); repeatable. Several automata are "
                        "written one after the other (one HOA stream, as Spot's tools do)")
    p.add_argument("--safe", action="store_true",
                   help="the formula is safe: build the automaton of its bad prefixes")
    p.add_argument("--buchi", action="store_true",
                   help="any LTL formula: a state-based Büchi automaton (infinite words) "
                        "instead of the DFA of good or bad prefixes")
    p.add_argument("--tgba", action="store_true",
                   help="with --buchi: a transition-based generalized Büchi automaton (smaller)")
    p.add_argument("--format", choices=("text", "hoa", "dot", "json"), default="text",
                   help="output format (default: text, a summary and a table of the states); "
                        "the automaton is written one state at a time, and for hoa, dot and "
                        "json a one-line summary goes to standard error")
    p.add_argument("--summary", action="store_true",
                   help="print only the summary (states, edges, atoms, acceptance)")
    p.add_argument("--max-states", type=_positive, default=100_000, metavar="N",
                   help="stop when the construction builds more than N states (default 100000)")
    p.set_defaults(handler=_handler)
