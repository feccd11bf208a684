"""The mission's plant and trajectories: expressions, built-in models, entry points, references."""

from __future__ import annotations

import importlib
import inspect
import math

import numpy as np

from ..control import available
from ..errors import ControllerError, ExpressionError, LtlplanError, MissionError
from ..systems import models
from ..systems.dynamics import ControlAffine, Reference
from ..systems.expr import Num, check_name, compile_array, parse_expression
from .build_base import BuilderBase, closest, count_of, yaml12_number
from .yamlsafe import child_path

__all__ = ["SystemBuilder"]


class SystemBuilder(BuilderBase):
    """``system`` (the plant) and ``trajectories`` (the references)."""

    # ------------------------------------------------------------------ system
    def _system(self, spec: dict):
        if "f" in spec:
            return self._expression_system(spec)
        if "model" in spec:
            return self._model_system(spec)
        return self._entry_point_system(spec)

    def _names(self, names: list[str], key: str, what: str) -> tuple[str, ...]:
        seen: dict[str, int] = {}
        for i, s in enumerate(names):
            k = child_path(key, i)
            try:
                check_name(s, what)
            except ExpressionError as exc:
                raise self.error(k, exc.reason) from None
            if s in seen:
                raise self.error(k, f"duplicate {what} `{s}` (also entry {seen[s]})")
            if s in self.params:
                raise self.error(k, f"{what} `{s}` is also the name of a parameter")
            seen[s] = i
        return tuple(names)

    def _parse_entries(self, entries: list, names: tuple[str, ...], key: str):
        return [self._parse_one(e, names, child_path(key, i)) for i, e in enumerate(entries)]

    def _expression_system(self, spec: dict):
        states = self._names(spec["states"], "system.states", "state name")
        inputs = self._names(spec["inputs"], "system.inputs", "input name")
        clash = set(states) & set(inputs)
        if clash:
            raise self.error("system.inputs", f"input name `{sorted(clash)[0]}` is also a state name")
        n, m = len(states), len(inputs)
        f_entries = spec["f"]
        if len(f_entries) != n:
            raise self.error("system.f", f"f has {count_of(len(f_entries), 'entry')} but there are {count_of(n, 'state')} "
                                         f"({', '.join(states)})")
        g = spec["g"]
        if g and not isinstance(g[0], list):  # flat list: one input
            if m != 1:
                raise self.error("system.g", f"g is a flat list, which is only allowed for one input; "
                                             f"with {m} inputs write {n} rows of {m} entries")
            rows = [[e] for e in g]
            row_keys = [child_path("system.g", i) for i in range(len(g))]
            flat_keys = row_keys
        else:
            rows = g
            flat_keys = [child_path(child_path("system.g", i), j) for i, r in enumerate(g) for j in range(len(r))]
        if len(rows) != n:
            raise self.error("system.g", f"g has {count_of(len(rows), 'row')} but there are {count_of(n, 'state')}; "
                                         f"write {n} rows of {count_of(m, 'entry')} (one per input)")
        for i, r in enumerate(rows):
            if len(r) != m:
                raise self.error(child_path("system.g", i),
                                 f"row {i} of g has {count_of(len(r), 'entry')} but there "
                                 f"{'is' if m == 1 else 'are'} {count_of(m, 'input')} ({', '.join(inputs)})")
        f_nodes = self._parse_entries(f_entries, states, "system.f")
        g_nodes = []
        for k, e in zip(flat_keys, [e for r in rows for e in r]):
            g_nodes.append(self._parse_one(e, states, k))
        f = compile_array(f_nodes, (n,), states)
        gc = compile_array(g_nodes, (n, m), states)
        try:
            return ControlAffine(f, gc, states, inputs, jac_f=f.jacobian(), jac_g=gc.jacobian(),
                                 name=spec.get("name") or "plant")
        except (LtlplanError, ValueError, TypeError, ArithmeticError) as exc:
            raise self.error("system", f"invalid plant: {exc}") from None

    def _parse_one(self, e, names, key):
        if isinstance(e, str):
            try:
                return parse_expression(e, names, self.params)
            except ExpressionError as exc:
                raise self._expr_error(key, exc) from None
        return Num(float(e))

    def _model_system(self, spec: dict):
        name = spec["model"]
        available = models.available_models()
        if name not in available:
            raise self.error("system.model", f"unknown model `{name}`; built-in models: {', '.join(available)}",
                             hint=closest(name, available))
        params = {k: yaml12_number(v) for k, v in spec["params"].items()}
        factory = getattr(models, "_MODELS", {}).get(name)
        if factory is not None:
            try:
                sig = inspect.signature(factory)
                accepts = {p.name for p in sig.parameters.values()
                           if p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)}
                var_kw = any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())
            except (TypeError, ValueError):  # pragma: no cover
                accepts, var_kw = set(), True
            if not var_kw:
                for k in params:
                    if k not in accepts:
                        valid = ", ".join(sorted(accepts)) or "none"
                        raise self.error(f"system.params.{k}", f"model `{name}` has no parameter `{k}`",
                                         hint=closest(k, accepts) or f"its parameters: {valid}", at_key=True)
        try:
            system = models.get_model(name, **params)
        except (LtlplanError, ValueError, TypeError, ArithmeticError) as exc:
            raise self.error(self._param_key("system.params", params, str(exc)),
                             f"model `{name}`: {exc}") from None
        self._check_names_of(system, "system.model")
        return system

    def _check_names_of(self, system, key: str) -> None:
        for s in tuple(system.state_names) + tuple(system.input_names):
            try:
                check_name(s, "state name")
            except ExpressionError as exc:  # pragma: no cover - built-in models use plain names
                raise self.error(key, exc.reason) from None
            if s in self.params:
                raise self.error(f"system.parameters.{s}", f"parameter `{s}` has the name of a state or input",
                                 at_key=True)

    def _entry_point_system(self, spec: dict):
        if spec["allow_python"] is not True:
            raise self.error("system.allow_python",
                             "entry_point runs Python code named in the mission file; "
                             "set `allow_python: true` to allow it")
        target = spec["entry_point"]
        module_name, _, func_name = target.partition(":")
        try:
            module = importlib.import_module(module_name)
        except Exception as exc:
            raise self.error("system.entry_point", f"cannot import module `{module_name}`: "
                                                   f"{type(exc).__name__}: {exc}") from None
        fn = getattr(module, func_name, None)
        if not callable(fn):
            raise self.error("system.entry_point", f"module `{module_name}` has no function `{func_name}`")
        try:
            system = fn(**{k: yaml12_number(v) for k, v in spec["params"].items()})
        except Exception as exc:
            raise self.error("system.entry_point", f"`{target}` failed: {type(exc).__name__}: {exc}") from None
        if not all(hasattr(system, a) for a in ("f", "g", "state_names", "input_names")):
            raise self.error("system.entry_point",
                             f"`{target}` returned {type(system).__name__}, not a ControlAffine")
        self._check_names_of(system, "system.entry_point")
        return system

    # ------------------------------------------------------------------ trajectories
    def _trajectory(self, name: str, spec: dict):
        key = f"trajectories.{name}"
        kind = spec["type"]
        n = self.n
        try:
            if kind == "constant":
                point = self._vector(spec["point"], f"{key}.point")
                return Reference.constant(point, name=name)
            if kind == "linear":
                H = self._matrix(spec["H"], f"{key}.H", (n, n), "H")
                z0 = self._vector(spec["z0"], f"{key}.z0")
                return Reference.linear(H, z0, spec["t0"], name=name)
            if kind == "expression":
                return self._expression_trajectory(name, spec)
            return self._circle(name, spec)
        except (ControllerError, ValueError, TypeError, ArithmeticError) as exc:
            if isinstance(exc, MissionError):
                raise
            raise self.error(key, f"invalid trajectory: {exc}") from None

    def _expression_trajectory(self, name: str, spec: dict):
        key = f"trajectories.{name}"
        h = spec["h"]
        if len(h) != self.n:
            raise self.error(f"{key}.h", f"h has {count_of(len(h), 'entry')} but z has the state dimension {self.n} "
                                         f"({', '.join(self.names)})")
        nodes = self._parse_entries(h, self.names, f"{key}.h")
        hc = compile_array(nodes, (self.n,), self.names)
        z0 = self._vector(spec["z0"], f"{key}.z0")
        return Reference(hc, z0, spec["t0"], name=name, jac_h=hc.jacobian())

    def _circle(self, name: str, spec: dict):
        key = f"trajectories.{name}"
        n = self.n
        if n < 2:
            raise self.error(key, "a circle needs at least two states")
        pos = self._state_indices(spec["states"], f"{key}.states") if spec["states"] is not None else (0, 1)
        if spec["velocities"] is None:
            vel: tuple[int, ...] = ()
            cand = ["v" + self.names[i][1:] for i in pos if self.names[i].startswith("p")]
            if len(cand) == 2 and all(c in self.names for c in cand):
                vel = tuple(self.names.index(c) for c in cand)
        else:
            vel = self._state_indices(spec["velocities"], f"{key}.velocities")
            if len(vel) not in (0, 2):
                raise self.error(f"{key}.velocities", "give two velocity states, or [] for none")
        if set(vel) & set(pos):
            raise self.error(f"{key}.velocities", "a state cannot be both a position and a velocity")
        rest = np.zeros(n)
        for s, v in spec["rest"].items():
            if s not in self.names:
                raise self.error(f"{key}.rest.{s}", f"unknown state `{s}`", hint=closest(s, self.names),
                                 at_key=True)
            i = self.names.index(s)
            if i in pos or i in vel:
                raise self.error(f"{key}.rest.{s}", f"`{s}` is moved by the circle; `rest` is for the other states",
                                 at_key=True)
            rest[i] = v
        (ca, cb), r, w, ph = spec["center"], spec["radius"], spec["omega"], spec["phase"]
        a, b = pos
        H = np.zeros((n, n))
        c0 = np.zeros(n)
        z0 = rest.copy()
        z0[a] = ca + r * math.cos(ph)
        z0[b] = cb + r * math.sin(ph)
        if vel:
            va, vb = vel
            z0[va] = -r * w * math.sin(ph)
            z0[vb] = r * w * math.cos(ph)
            H[a, va] = H[b, vb] = 1.0
            H[va, a] = H[vb, b] = -w * w
            c0[va], c0[vb] = w * w * ca, w * w * cb
        else:
            H[a, b], H[b, a] = -w, w
            c0[a], c0[b] = w * cb, -w * ca
        if not np.any(c0):
            return Reference.linear(H, z0, 0.0, name=name)
        Hc, cc = H.copy(), c0.copy()

        def h(z, Hc=Hc, cc=cc):
            return np.asarray(z) @ Hc.T + cc

        return Reference(h, z0, 0.0, name=name, jac_h=lambda z: Hc)
