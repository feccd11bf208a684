"""Plants, references and safe sets: the systems a controller works on.

* :class:`ControlAffine` -- ``xdot = f(x) + g(x) u`` from vectorised callables.
* :class:`Reference` -- exosystems ``zdot = h(z)`` (constant, linear, general).
* :class:`Polytope` -- safe sets ``lower <= A x <= upper``.
* :func:`get_model` / :func:`available_models` -- built-in plants by name.

(:mod:`ltlplan.systems.expr`, the safe expression compiler for YAML-written
dynamics, is imported on its own.)

Examples
--------
>>> from ltlplan.systems import get_model
>>> get_model("double_integrator_2d").n
4
"""

from .dynamics import ControlAffine, Reference
from .models import available_models, get_model
from .polytope import Polytope

__all__ = ["ControlAffine", "Reference", "Polytope", "get_model", "available_models"]
