"""Automata of good and bad prefixes: the :class:`Automaton` type and :func:`translate`.

Examples
--------
>>> from ltlplan.automata import translate
>>> from ltlplan.logic.syntax import Atom, Eventually
>>> translate(Eventually(Atom("p"))).num_states
2
"""

from .automaton import Automaton
from .translate import translate

__all__ = ["Automaton", "translate"]
