"""The error types of ltlplan, all under one base class.

Every error that ltlplan raises on bad input derives from :class:`LtlplanError`
and also from the matching builtin (``ValueError``, ``RuntimeError``), so that
callers can catch either.  The command line maps them to exit codes:

=====  ==========================================================
code   meaning
=====  ==========================================================
0      success (for ``ltlplan MISSION``: the mission is satisfied)
1      the mission ran but was not satisfied (violation, time-out)
2      bad input: syntax, class, mission file, controller settings, options, output folder
3      internal error (a bug: the message says so; ``--debug`` shows the traceback)
130    interrupted (Ctrl-C)
=====  ==========================================================
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "LtlplanError",
    "LTLSyntaxError",
    "FormulaClassError",
    "AutomatonTooLargeError",
    "MissionError",
    "ExpressionError",
    "NoAcceptingPathError",
    "ControllerError",
    "ControllerDivergedError",
    "OutputError",
    "InvalidArgumentError",
    "HOAError",
]


class LtlplanError(Exception):
    """Base class of every error raised by ltlplan on bad input or a failed run."""

    #: exit code used by the command line for this family of errors
    exit_code: int = 2


class LTLSyntaxError(LtlplanError, ValueError):
    """A formula could not be parsed.

    Attributes
    ----------
    line, column : int
        1-based position of the offending token (end-of-input errors point
        just past the last character).
    text : str
        The input that was parsed.
    """

    def __init__(self, message: str, *, line: int, column: int, text: str,
                 length: int = 1, hint: str | None = None) -> None:
        self.line = line
        self.column = column
        self.text = text
        self.length = max(1, length)
        self.hint = hint
        self.reason = message
        super().__init__(self._render())

    def _render(self) -> str:
        lines = self.text.split("\n") if self.text else [""]
        src = lines[self.line - 1] if 0 < self.line <= len(lines) else ""
        # keep the echoed line readable for very long inputs
        start = 0
        if len(src) > 120:
            start = max(0, self.column - 60)
            src = src[start:start + 120]
        k = self.column - 1 - start
        # keep tabs so that the caret lines up under the echoed line in a terminal
        pad = "".join("\t" if c == "\t" else " " for c in src[:k]) + " " * max(0, k - len(src))
        caret = pad + "^" * min(self.length, max(1, len(src) - k))
        msg = f"{self.reason} (line {self.line}, column {self.column})\n  {src}\n  {caret}"
        if self.hint:
            msg += f"\n{self.hint}"
        return msg


class FormulaClassError(LtlplanError, ValueError):
    """A formula is not in the required syntactic class (co-safe or safe).

    Attributes
    ----------
    subformula : Formula
        The offending subformula (in negation normal form).
    operator : str
        Its operator (``"G"``, ``"U"``, ...).
    column : int or None
        1-based column of the subformula in the source text, when known.
    """

    def __init__(self, message: str, *, subformula=None, operator: str | None = None,
                 column: int | None = None, line: int | None = None) -> None:
        self.subformula = subformula
        self.operator = operator
        self.column = column
        self.line = line
        super().__init__(message)


class AutomatonTooLargeError(LtlplanError, RuntimeError):
    """Translation stopped because the automaton exceeded the state limit.

    Attributes
    ----------
    limit : int
        The configured limit.
    reached : int
        The number of states built when the construction stopped.
    """

    def __init__(self, message: str, *, limit: int, reached: int) -> None:
        self.limit = limit
        self.reached = reached
        super().__init__(message)


class MissionError(LtlplanError, ValueError):
    """A mission file is invalid.

    Attributes
    ----------
    path : str or None
        The file.
    key : str or None
        Dotted key path of the offending value (``predicates.p1.epsilon``).
    line, column : int or None
        1-based position of the value in the file, when known.
    """

    def __init__(self, message: str, *, path: str | None = None, key: str | None = None,
                 line: int | None = None, column: int | None = None,
                 hint: str | None = None) -> None:
        self.path = path
        self.key = key
        self.line = line
        self.column = column
        self.hint = hint
        self.reason = message
        super().__init__(self._render())

    def _render(self) -> str:
        where = ""
        if self.path:
            where = str(self.path)
            if self.line is not None:
                where += f":{self.line}"
                if self.column is not None:
                    where += f":{self.column}"
            where += ": "
        key = f"{self.key}: " if self.key else ""
        msg = f"{where}{key}{self.reason}"
        if self.hint:
            msg += f"\n  hint: {self.hint}"
        return msg


class ExpressionError(LtlplanError, ValueError):
    """An expression in a mission (dynamics, trajectory) is invalid.

    Attributes
    ----------
    column : int
        1-based column of the offending token inside the expression.
    text : str
        The expression.
    offset : int or None
        0-based position in the full expression when the message shows a window of a long one.
    entry : int or None
        Index of the entry in an array of expressions, when the expression is one of them.
    """

    def __init__(self, message: str, *, text: str, column: int, length: int = 1) -> None:
        self.text = text
        self.column = column
        self.length = max(1, length)
        self.reason = message
        self.offset: int | None = None
        self.entry: int | None = None
        caret = " " * (column - 1) + "^" * self.length
        super().__init__(f"{message} (column {column})\n  {text}\n  {caret}")


class NoAcceptingPathError(LtlplanError, ValueError):
    """No accepting path exists over the letters the workspace can produce.

    Attributes
    ----------
    allowed_letters : list of frozenset of str
        The letters the planner was allowed to use.
    """

    def __init__(self, message: str, *, allowed_letters=None) -> None:
        self.allowed_letters = list(allowed_letters or [])
        super().__init__(message)


class ControllerError(LtlplanError, ValueError):
    """Invalid controller settings or sub-problem (bad hyperparameter, x0 outside the set...).

    Attributes
    ----------
    param : str or None
        The controller parameter at fault, when one is (the mission loader points at its key).
    """

    param: str | None = None


class ControllerDivergedError(LtlplanError, RuntimeError):
    """A controller run diverged (non-finite state or weights); carries where and when.

    Attributes
    ----------
    time : float
        Simulated time at which the run was stopped.
    state : numpy.ndarray
        The last finite state.
    weights : dict
        The last critic and actor weights.
    partial : object or None
        What the run recorded up to then (samples, inputs, events), when the controller keeps
        it; the runner writes it into the outputs.
    """

    exit_code = 1
    partial: Any = None

    def __init__(self, message: str, *, time: float | None = None, state=None, weights=None) -> None:
        self.time = time
        self.state = state
        self.weights = weights or {}
        super().__init__(message)


class OutputError(LtlplanError, OSError):
    """The output folder cannot be used (an existing file, under a file, not writable...).

    Attributes
    ----------
    path : str
        The folder.
    """

    def __init__(self, message: str, *, path: str | None = None) -> None:
        self.path = path
        LtlplanError.__init__(self, message)

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class InvalidArgumentError(LtlplanError, ValueError):
    """A library function got an argument of the right type whose value it cannot use (an unknown
    state, an empty lasso loop, a negative limit...)."""


class HOAError(LtlplanError, ValueError):
    """An HOA (Hanoi Omega-Automata) text cannot be read as a deterministic automaton.

    Attributes
    ----------
    reason : str
        What is wrong.
    line, column : int or None
        1-based position in the text.
    """

    def __init__(self, message: str, *, line: int | None = None,
                 column: int | None = None) -> None:
        self.reason = message
        self.line = line
        self.column = column
        where = f" (line {line}, column {column})" if line is not None else ""
        super().__init__(f"HOA: {message}{where}")
