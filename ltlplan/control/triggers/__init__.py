"""The event rules, by name (``trigger=``): a registry like scipy's ``solve_ivp(method=...)``.

A rule is a :class:`~ltlplan.control.triggers.base.Trigger` subclass in its own module, made
available by :func:`register_trigger`; ``"auto"`` resolves to ``"model"`` where the held actor's
value is a Lyapunov function (a learned policy, learning from an admissible start) and to
``"lipschitz"`` otherwise (:func:`resolve_trigger`).

To add a rule: write ``class MyRule(Trigger)`` in ``triggers/my_rule.py`` (``arm``, ``condition``,
``slack``) and add it to :data:`TRIGGERS` below; ``BarrierActorCritic(trigger="my-rule")`` then
validates and uses it.

Examples
--------
>>> sorted(TRIGGERS)
['lipschitz', 'model']
>>> get_trigger("model").__name__
'ModelTrigger'
>>> get_trigger("modle")
Traceback (most recent call last):
...
ltlplan.errors.ControllerError: unknown trigger 'modle'; valid: 'auto', 'lipschitz', 'model'
>>> resolve_trigger("auto", admissible=False)
'lipschitz'
"""

from __future__ import annotations

from ...errors import ControllerError
from .base import Trigger, TriggerContext
from .lipschitz import LipschitzTrigger
from .model import ModelTrigger

__all__ = ["TRIGGERS", "Trigger", "TriggerContext", "LipschitzTrigger", "ModelTrigger", "get_trigger",
           "register_trigger", "resolve_trigger", "trigger_names"]

#: name -> rule class (the registration of a rule)
TRIGGERS: dict[str, type[Trigger]] = {
    LipschitzTrigger.name: LipschitzTrigger,
    ModelTrigger.name: ModelTrigger,
}


def register_trigger(cls: type[Trigger]) -> type[Trigger]:
    """Class decorator: make ``cls`` available as ``trigger=cls.name``."""
    if not cls.name or cls.name == "auto":
        raise ControllerError(f"a trigger needs a name other than 'auto', got {cls.name!r}")
    TRIGGERS[cls.name] = cls
    return cls


def trigger_names() -> tuple[str, ...]:
    """The valid ``trigger=`` values: ``"auto"`` and every registered rule."""
    return ("auto", *TRIGGERS)


def get_trigger(name: str) -> type[Trigger]:
    """The rule class of ``name`` (ControllerError listing the valid names otherwise)."""
    try:
        return TRIGGERS[name]
    except (KeyError, TypeError):
        valid = ", ".join(repr(n) for n in trigger_names())
        raise ControllerError(f"unknown trigger {name!r}; valid: {valid}") from None


def resolve_trigger(name: str, admissible: bool) -> str:
    """``"auto"``: the model rule wherever the held actor's value is a Lyapunov function
    (``admissible``: a learned policy, or learning from the LQR warm start or weights handed on
    from it, policy iteration keeps the actor stabilising); the Lipschitz rule while learning
    from random or zero weights (docs/theory/trigger.md "How the trigger is derived").  Other names: as given."""
    if name == "auto":
        return "model" if admissible else "lipschitz"
    return name
