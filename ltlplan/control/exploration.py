"""The probing signal of learning (``exploration``): a sum of sines per input.

Examples
--------
>>> Exploration.from_spec({"amplitude": 2.0}).amplitude
2.0
>>> Exploration.from_spec(None) is None
True
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ..errors import ControllerError
from .params import is_real as _is_real

__all__ = ["Exploration"]


@dataclass(frozen=True)
class Exploration:
    """Probing signal ``amplitude / N * sum_i sin(w_i (t - t0) + phase_ij)`` for input ``j``.

    Parameters
    ----------
    amplitude : float
        Peak bound of the signal (before saturation), ``>= 0``.
    frequencies : tuple of float
        ``w_i`` in rad/s (incommensurate by default).
    until : float
        Switch-off time, relative to the start of ``learn`` (``inf``: never).
    seed : int or None
        Seed of the phases.  None (the default): the controller's ``seed``, so the run's
        seed changes them (``np.random.default_rng(seed)``, as an explicit seed does).

    Examples
    --------
    >>> e = Exploration(amplitude=2.0, until=5.0)
    >>> sig = e.compile(1, t0=0.0)
    >>> float(np.abs(sig(1.3)).max()) <= 2.0, float(np.abs(sig(6.0)).max())
    (True, 0.0)
    """

    amplitude: float = 1.0
    frequencies: tuple[float, ...] = (0.7, 1.3, 2.3, 3.1, 4.3, 5.9)
    until: float = math.inf
    seed: int | None = None

    @classmethod
    def from_spec(cls, spec: Any) -> "Exploration | None":
        """``None``/``False`` -> no exploration; a dict or an ``Exploration`` -> one."""
        if spec is None or spec is False:
            return None
        if isinstance(spec, Exploration):
            return spec
        if isinstance(spec, Mapping):
            unknown = set(spec) - {"amplitude", "frequencies", "until", "seed"}
            if unknown:
                raise ControllerError(f"exploration: unknown keys {sorted(unknown)}; "
                                      "valid: amplitude, frequencies, until, seed")
            kw = dict(spec)
            if "frequencies" in kw:
                f = kw["frequencies"]
                if not isinstance(f, (list, tuple, np.ndarray)) or not all(_is_real(w) for w in f):
                    raise ControllerError(f"exploration.frequencies must be a list of numbers, got {f!r}")
                kw["frequencies"] = tuple(float(w) for w in f)
            return cls(**kw)
        raise ControllerError(f"exploration must be None, a dict or an Exploration, got {spec!r}")

    def check(self) -> None:
        """Validate; raise ControllerError naming the field."""
        if not _is_real(self.amplitude) or not self.amplitude >= 0 or not math.isfinite(self.amplitude):
            raise ControllerError(f"exploration.amplitude must be finite and >= 0, got {self.amplitude!r}")
        if not self.frequencies or not all(_is_real(w) and math.isfinite(w) and w > 0 for w in self.frequencies):
            raise ControllerError(f"exploration.frequencies must be positive finite numbers, got {self.frequencies!r}")
        if not _is_real(self.until) or not self.until >= 0:
            raise ControllerError(f"exploration.until must be >= 0 (may be inf), got {self.until!r}")
        if self.seed is not None and not (isinstance(self.seed, numbers.Integral)
                                          and not isinstance(self.seed, bool) and self.seed >= 0):
            raise ControllerError(f"exploration.seed must be an integer >= 0 or null, got {self.seed!r}")

    def compile(self, m: int, t0: float, seed: int = 0):
        """The signal as a function ``t -> (m,)``; ``seed`` is the controller's (used when the
        exploration has no seed of its own)."""
        w = np.asarray(self.frequencies, dtype=float)
        gen = np.random.default_rng(self.seed if self.seed is not None else int(seed))
        ph = gen.uniform(0, 2 * np.pi, size=(m, w.size))
        amp = float(self.amplitude) / w.size
        t_off = t0 + float(self.until)
        zero = np.zeros(m)

        def signal(t: float) -> np.ndarray:
            if t >= t_off or amp == 0.0:
                return zero
            return amp * np.sin(w * (t - t0) + ph).sum(axis=1)

        return signal
