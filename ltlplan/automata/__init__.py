"""Automata of good and bad prefixes (:class:`Automaton`, :func:`translate`) and Büchi
automata of any LTL formula (:class:`BuchiAutomaton`, :func:`translate_buchi`).

Examples
--------
>>> from ltlplan.automata import translate, translate_buchi
>>> from ltlplan.logic.syntax import Atom, Eventually
>>> translate(Eventually(Atom("p"))).num_states
2
>>> translate_buchi("G F p").num_states
2
"""

from .automaton import Automaton
from .buchi import BuchiAutomaton, translate_buchi
from .translate import translate

__all__ = ["Automaton", "BuchiAutomaton", "translate", "translate_buchi"]
