"""ltlplan: temporal-logic missions to plans, run by a safe, intermittent, learning controller.

The package follows the data flow of a mission::

    text -> formula -> automaton -> plan -> controller -> trace -> report
    logic   automata   planning    control   execute      report

Public names are imported lazily, so ``import ltlplan`` is cheap and the
parser alone does not pull in scipy or matplotlib.

Examples
--------
>>> import ltlplan
>>> ltlplan.__version__
'0.1.0'
"""

from __future__ import annotations

import sys as _sys

_argv0 = (getattr(_sys, "argv", None) or [""])[0]
if _argv0 == "-m" or _argv0.endswith(("/ltlplan", "\\ltlplan.exe")):
    # Started as the command (``python -m ltlplan`` sets argv[0] to "-m" while it imports this
    # package; the console script is named ltlplan): a SIGINT or SIGTERM from here until the
    # command line installs its own handlers ends the process quietly with 130 / 143.
    from ._startup import quiet_early_signals

    quiet_early_signals()

import logging
from typing import TYPE_CHECKING

from ._lazy import lazy_names
from .errors import (AutomatonTooLargeError, ControllerDivergedError, ControllerError,
                     ExpressionError, FormulaClassError, LtlplanError, LTLSyntaxError,
                     MissionError, NoAcceptingPathError)

__version__ = "0.1.0"

# Warnings (``ltlplan.execute``, ``ltlplan.planning``...) and controller notes
# (``ltlplan.control``) are logged under "ltlplan"; nothing is printed unless the
# application configures logging (``logging.basicConfig(level=logging.INFO)``).
logging.getLogger("ltlplan").addHandler(logging.NullHandler())

# public name -> module that defines it
_LAZY = {
    # logic
    "Formula": "ltlplan.logic.syntax",
    "parse": "ltlplan.logic.parser",
    "to_string": "ltlplan.logic.printing",
    "nnf": "ltlplan.logic.normal",
    "simplify": "ltlplan.logic.normal",
    "atoms": "ltlplan.logic.normal",
    "is_cosafe": "ltlplan.logic.classes",
    "is_safe": "ltlplan.logic.classes",
    "require_cosafe": "ltlplan.logic.classes",
    "require_safe": "ltlplan.logic.classes",
    "holds_lasso": "ltlplan.logic.semantics",
    "holds_ltlf": "ltlplan.logic.semantics",
    # automata
    "Automaton": "ltlplan.automata.automaton",
    "translate": "ltlplan.automata.translate",
    # systems
    "ControlAffine": "ltlplan.systems.dynamics",
    "Reference": "ltlplan.systems.dynamics",
    "Polytope": "ltlplan.systems.polytope",
    # mission and planning
    "Mission": "ltlplan.mission.model",
    "load_mission": "ltlplan.mission.loader",
    "plan": "ltlplan.planning.planner",
    "Plan": "ltlplan.planning.planner",
    "Stage": "ltlplan.planning.planner",
    # execution
    "run": "ltlplan.pipeline",
    "MissionResult": "ltlplan.results.records",
    # campaigns
    "sweep": "ltlplan.campaign",
    "load_campaign": "ltlplan.campaign",
}

if TYPE_CHECKING:  # what the lazy names are, for type checkers (keep in step with _LAZY)
    from .automata.automaton import Automaton
    from .automata.translate import translate
    from .campaign import load_campaign, sweep
    from .results.records import MissionResult
    from .logic.classes import is_cosafe, is_safe, require_cosafe, require_safe
    from .logic.normal import atoms, nnf, simplify
    from .logic.parser import parse
    from .logic.printing import to_string
    from .logic.semantics import holds_lasso, holds_ltlf
    from .logic.syntax import Formula
    from .mission.loader import load_mission
    from .mission.model import Mission
    from .pipeline import run
    from .planning.planner import Plan, Stage, plan
    from .systems.dynamics import ControlAffine, Reference
    from .systems.polytope import Polytope

__all__ = sorted([*_LAZY, "__version__", "LtlplanError", "LTLSyntaxError", "FormulaClassError",
                  "AutomatonTooLargeError", "MissionError", "ExpressionError",
                  "NoAcceptingPathError", "ControllerError", "ControllerDivergedError"])

__getattr__, __dir__ = lazy_names(__name__, _LAZY, __all__)
