"""The mission's regions (polytopes, polygons), its planar workspace and its predicates."""

from __future__ import annotations

import re

import numpy as np

from ..errors import ControllerError
from ..systems.polytope import Polytope
from ..workspace.cells import halfplanes, is_convex
from ..workspace.model import PolygonRegion, WorkspaceError, build_workspace
from .build_base import BuilderBase, closest, count_of
from .predicates import InsidePredicate, TrackPredicate
from .yamlsafe import child_path

__all__ = ["RegionBuilder"]

_PREDICATE_NAME = re.compile(r"^[a-z][A-Za-z0-9_]*$")
_LTL_WORDS = {"true", "false", "xor"}


class RegionBuilder(BuilderBase):
    """``regions``, ``workspace`` and ``predicates``."""

    # ------------------------------------------------------------------ regions
    def _region(self, name: str, spec: dict):
        key = f"regions.{name}"
        n = self.n
        if spec["type"] == "polygon":
            return self._polygon_region(name, spec, key)
        if spec["type"] == "box":
            rows, lo, hi, labels = [], [], [], []
            for s, (l, u) in spec["bounds"].items():
                k = f"{key}.bounds.{s}"
                if s not in self.names:
                    raise self.error(k, f"unknown state `{s}`",
                                     hint=closest(s, self.names) or f"states: {', '.join(self.names)}", at_key=True)
                self._check_bound_scale(k, (l, u))
                if not l < u:
                    raise self.error(k, f"empty interior: lower bound {l:g} is not below upper bound {u:g}")
                a = np.zeros(n)
                a[self.names.index(s)] = 1.0
                rows.append(a)
                lo.append(l)
                hi.append(u)
                labels.append(f"{name}.{s}")
            if not rows:
                raise self.error(f"{key}.bounds", "a box needs bounds for at least one state")
            A = np.array(rows)
        else:
            cols = (self._state_indices(spec["states"], f"{key}.states") if spec["states"] is not None
                    else tuple(range(n)))
            Araw = self._matrix(spec["A"], f"{key}.A", (None, len(cols)), "A")
            if Araw.shape[1] != len(cols):
                raise self.error(f"{key}.A", f"A has {Araw.shape[1]} columns, expected {len(cols)} "
                                             f"({'one per state' if spec['states'] is None else 'one per listed state'})")
            k_rows = Araw.shape[0]
            A = np.zeros((k_rows, n))
            A[:, list(cols)] = Araw
            lo, hi = spec["lower"], spec["upper"]
            for bname, b in (("lower", lo), ("upper", hi)):
                if len(b) != k_rows:
                    raise self.error(f"{key}.{bname}", f"{bname} has {count_of(len(b), 'entry')} but A has "
                                                       f"{count_of(k_rows, 'row')}")
            for bname, b in (("lower", lo), ("upper", hi)):
                self._check_bound_scale(f"{key}.{bname}", b)
            labels = [f"{name} row {i}" for i in range(k_rows)]
            norms = np.linalg.norm(Araw, axis=1)
            for i in range(k_rows):
                if norms[i] == 0.0:
                    raise self.error(child_path(f"{key}.A", i), f"row {i} of A is zero")
                if not lo[i] < hi[i]:
                    raise self.error(child_path(f"{key}.lower", i),
                                     f"empty interior: row {i} has lower bound {lo[i]:g} not below upper bound {hi[i]:g}")
            unit = Araw / norms[:, None]
            for i in range(k_rows):
                for j in range(i):
                    if abs(abs(float(unit[i] @ unit[j])) - 1.0) < 1e-12:
                        raise self.error(child_path(f"{key}.A", i),
                                         f"row {i} of A is parallel to row {j}: the barrier needs "
                                         "linearly independent constraints per direction",
                                         hint="merge the two rows into one with the tighter bounds")
        try:
            return Polytope(A, lo, hi, names=labels)
        except ControllerError as exc:
            raise self.error(key, str(exc)) from None

    # ------------------------------------------------------------------ workspace (issue 11)
    def _plane(self) -> tuple[int, int] | None:
        ws = self.doc.data.get("workspace") if isinstance(self.doc.data, dict) else None
        if isinstance(ws, dict) and isinstance(ws.get("states"), list) and len(ws["states"]) == 2 \
                and all(s in self.names for s in ws["states"]):
            a, b = (self.names.index(s) for s in ws["states"])
            return a, b
        return None

    def _polygon_region(self, name: str, spec: dict, key: str):
        """``type: polygon``: a Polytope when convex, else a PolygonRegion."""
        from shapely.geometry import Polygon
        from shapely.validation import explain_validity

        states: tuple[int, int] | None
        if spec["states"] is not None:
            indices = self._state_indices(spec["states"], f"{key}.states")
            if len(set(indices)) != 2:
                raise self.error(f"{key}.states", "give two different states")
            states = (indices[0], indices[1])
        else:
            states = self._plane()
            if states is None:
                raise self.error(key, "a polygon region needs its plane: give `states: [px, py]` "
                                      "or a workspace section with `states`")
        poly = Polygon([tuple(v) for v in spec["vertices"]])
        if not poly.is_valid or poly.area <= 0:
            raise self.error(f"{key}.vertices", f"region `{name}` is not a simple polygon: "
                                                f"{explain_validity(poly)}",
                             hint="list the vertices in order around the boundary, without "
                                  "crossing edges")
        if not is_convex(poly, 1e-12):
            return PolygonRegion(states=states, polygon=poly, n=self.n,
                                 names=(f"{name} polygon",))
        N, d = halfplanes(poly)
        A = np.zeros((len(d), self.n))
        A[:, list(states)] = N
        lo = d - 2.0 * (poly.length + np.abs(d).max() + 1.0)  # one-sided: a wide lower bound
        return Polytope(A, lo, d, names=[f"{name} polygon edge {i}" for i in range(len(d))])

    def _workspace(self, section, regions: dict, predicates: dict, spec, x0, trajectories):
        """The ``workspace:`` section (or implicit obstacles) -> Workspace, errors with positions."""
        if section is not None:
            key = "workspace"
            states = section["states"]
            for i, s in enumerate(states):
                if s not in self.names:
                    raise self.error(child_path(f"{key}.states", i), f"unknown state `{s}`",
                                     hint=closest(s, self.names) or f"states: {', '.join(self.names)}")
            if states[0] == states[1]:
                raise self.error(f"{key}.states", "give two different position states")
            for what, table in [("bounds", section["bounds"])] + [
                    (f"obstacles.{k}.box", o["box"]) for k, o in section["obstacles"].items()
                    if "box" in o]:
                k = f"{key}.{what}"
                for s, (lo, hi) in table.items():
                    if s not in states:
                        raise self.error(f"{k}.{s}", f"`{s}` is not a workspace state ({', '.join(states)})",
                                         hint=closest(s, states), at_key=True)
                    if not lo < hi:
                        raise self.error(f"{k}.{s}", f"empty interval: {lo:g} is not below {hi:g}")
                missing = [s for s in states if s not in table]
                if missing:
                    raise self.error(k, f"missing bounds for {', '.join(missing)}")
        sim = self.doc.data.get("simulation") if isinstance(self.doc.data, dict) else None
        horizon = float(sim.get("horizon", 100.0)) if isinstance(sim, dict) and isinstance(
            sim.get("horizon"), (int, float)) else 100.0
        try:
            return build_workspace(section, state_names=self.names, regions=regions,
                                   predicates=predicates, safe=spec.safe, cosafe=spec.cosafe, x0=x0,
                                   trajectories=trajectories, horizon=horizon)
        except WorkspaceError as exc:
            raise self.error(exc.key or "workspace", exc.message, hint=exc.hint) from None

    #: largest bound of a region (in magnitude) that the barrier's coordinates can resolve
    MAX_BOUND = 1e15

    def _check_bound_scale(self, key: str, bounds) -> None:
        """Bounds so large that ``log(1 - x/c)`` loses every digit (and ``upper - lower`` may
        overflow) are refused with what to do instead."""
        for i, b in enumerate(bounds):
            if abs(b) > self.MAX_BOUND:
                raise self.error(child_path(key, i),
                                 f"bound {b:g} is too large: the barrier needs region bounds of at most "
                                 f"{self.MAX_BOUND:g} in magnitude (beyond, its coordinates lose all precision)",
                                 hint="leave a state out of the region to leave it unconstrained")

    # ------------------------------------------------------------------ predicates
    def _predicate(self, name: str, spec: dict, trajectories: dict, regions: dict):
        key = f"predicates.{name}"
        if not _PREDICATE_NAME.match(name) or name in _LTL_WORDS:
            raise self.error(key, f"`{name}` cannot be a predicate name: formula atoms start with a "
                                  "lower-case letter and are not true, false or xor", at_key=True)
        if "track" in spec:
            traj = spec["track"]
            if traj not in trajectories:
                known = ", ".join(trajectories) or "none defined"
                raise self.error(f"{key}.track", f"undefined trajectory `{traj}`",
                                 hint=closest(traj, trajectories) or f"trajectories: {known}")
            states = (self._state_indices(spec["states"], f"{key}.states") if spec["states"] is not None
                      else tuple(range(self.n)))
            return TrackPredicate(name, trajectory=traj, epsilon=float(spec["epsilon"]), states=states)
        region = spec["inside"]
        if region not in regions:
            known = ", ".join(regions) or "none defined"
            raise self.error(f"{key}.inside", f"undefined region `{region}`",
                             hint=closest(region, regions) or f"regions: {known}")
        return InsidePredicate(name, region=region)
