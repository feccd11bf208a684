"""Built-in plants, by name.

=========================  =====================  ===========  ====================================
name                       states                 inputs       dynamics
=========================  =====================  ===========  ====================================
``paper``                  ``x1 x2``              ``u``        the paper's Section V plant (from
                                                               Vamvoudakis & Lewis 2010)
``double_integrator_2d``   ``px py vx vy``        ``ax ay``    ``p' = v``, ``v' = a - damping v``
=========================  =====================  ===========  ====================================

Examples
--------
>>> available_models()
['double_integrator_2d', 'paper']
>>> import numpy as np
>>> get_model("paper").xdot(np.array([0.0, 1.0]), np.array([0.0]))
array([1., 4.])
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..errors import ControllerError
from .dynamics import ControlAffine

__all__ = ["get_model", "available_models"]


def _paper(**params: float) -> ControlAffine:
    """``f = [-x1 + x2, -0.5 x1 - 0.5 x2 (1 - (cos 2x1 + 2)^2)]``, ``g = [0, cos 2x1 + 2]``.

    Analytic Jacobians are supplied.  No parameters.
    """
    if params:
        raise ControllerError(f"model 'paper' takes no parameters, got {sorted(params)}")

    cos = math.cos

    def f(x: np.ndarray) -> np.ndarray:
        if x.ndim == 1:  # fast path for the simulation loop
            x1, x2 = float(x[0]), float(x[1])
            c = cos(2.0 * x1) + 2.0
            return np.array([-x1 + x2, -0.5 * x1 - 0.5 * x2 * (1.0 - c * c)])
        v1, v2 = x[..., 0], x[..., 1]
        cv = np.cos(2.0 * v1) + 2.0
        return np.stack([-v1 + v2, -0.5 * v1 - 0.5 * v2 * (1.0 - cv * cv)], axis=-1)

    def g(x: np.ndarray) -> np.ndarray:
        if x.ndim == 1:
            return np.array([[0.0], [cos(2.0 * float(x[0])) + 2.0]])
        x1 = x[..., 0]
        c = np.cos(2.0 * x1) + 2.0
        return np.stack([np.zeros_like(c), c], axis=-1)[..., None]

    def jac_f(x: np.ndarray) -> np.ndarray:
        x1, x2 = float(x[0]), float(x[1])
        c = np.cos(2.0 * x1) + 2.0
        dc = -2.0 * np.sin(2.0 * x1)
        return np.array([[-1.0, 1.0], [-0.5 + x2 * c * dc, -0.5 * (1.0 - c * c)]])

    def jac_g(x: np.ndarray) -> np.ndarray:
        dc = -2.0 * np.sin(2.0 * float(x[0]))
        return np.array([[[0.0], [0.0]], [[dc], [0.0]]])

    return ControlAffine(f, g, ["x1", "x2"], ["u"], jac_f=jac_f, jac_g=jac_g, name="paper")


def _double_integrator_2d(*, damping: float = 0.0) -> ControlAffine:
    """Planar double integrator ``p' = v``, ``v' = a - damping * v`` (parameter ``damping >= 0``)."""
    damping = float(damping)
    if not np.isfinite(damping) or damping < 0:
        raise ControllerError(f"double_integrator_2d: damping must be finite and >= 0, got {damping}")
    B = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    Am = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -damping, 0], [0, 0, 0, -damping]], float)

    def f(x: np.ndarray) -> np.ndarray:
        return x @ Am.T

    def g(x: np.ndarray) -> np.ndarray:
        return np.broadcast_to(B, x.shape[:-1] + B.shape).copy()

    return ControlAffine(f, g, ["px", "py", "vx", "vy"], ["ax", "ay"],
                         jac_f=lambda x: Am.copy(), jac_g=lambda x: np.zeros((4, 4, 2)),
                         name="double_integrator_2d")


_MODELS: dict[str, Callable[..., ControlAffine]] = {
    "paper": _paper,
    "double_integrator_2d": _double_integrator_2d,
}


def available_models() -> list[str]:
    """Names of the built-in plants, sorted."""
    return sorted(_MODELS)


def get_model(name: str, **params: float) -> ControlAffine:
    """The built-in plant ``name`` with its parameters.

    Raises
    ------
    ControllerError
        Unknown name (the message lists the valid ones) or bad parameters.
    """
    try:
        factory = _MODELS[name]
    except (KeyError, TypeError):
        raise ControllerError(f"unknown model {name!r}; available: {', '.join(available_models())}") from None
    try:
        return factory(**params)
    except TypeError as exc:
        raise ControllerError(f"model {name!r}: bad parameters {sorted(params)}: {exc}") from None
