"""``ltlplan schema`` (print the JSON Schema of mission files) and ``ltlplan check MISSION.yaml``.

``check`` loads and validates the mission and prints a short summary; exit code 0 when the file
is valid, 2 (with ``ltlplan: error: FILE:LINE:COLUMN: key.path: message``) when it is not.

Examples
--------
>>> import argparse
>>> parser = argparse.ArgumentParser(prog="ltlplan")
>>> register(parser.add_subparsers(dest="command"))
>>> parser.parse_args(["check", "m.yaml"]).mission
'm.yaml'
"""

from __future__ import annotations

import json
import sys
from importlib import resources

from ..campaign.spec import campaign_json_schema
from ..execute import preflight
from .options import add_override_options, load_with_overrides

__all__ = ["register", "summary"]


def register(subparsers) -> None:
    """Add the ``schema`` and ``check`` sub-commands."""
    p = subparsers.add_parser("schema", help="print the JSON Schema of mission files (or campaign files)",
                              description="Print the JSON Schema (draft 2020-12) of ltlplan mission files, "
                                          "or with --campaign of campaign files (ltlplan sweep).")
    p.add_argument("--campaign", action="store_true", help="the schema of campaign files instead")
    p.set_defaults(handler=_schema)
    p = subparsers.add_parser("check", help="validate a mission file and print a summary",
                              description="Load and validate a mission file; print a short summary. "
                                          "Runs every check of `run` short of simulating (planning, controller settings, the first stage). Exit code 0 if valid, 2 if not.")
    p.add_argument("mission", help="mission file (YAML)")
    add_override_options(p)
    p.set_defaults(handler=_check)


def _schema(args) -> int:
    if getattr(args, "campaign", False):
        sys.stdout.write(json.dumps(campaign_json_schema(), indent=2) + "\n")
        return 0
    sys.stdout.write((resources.files("ltlplan.mission") / "schema.json").read_text(encoding="utf-8"))
    return 0


def _check(args) -> int:
    """Load with ``--set``/``--seed``, then every check ``run`` makes before it simulates."""
    mission = load_with_overrides(args)
    plan = preflight(mission)
    print(summary(mission))
    n = len(getattr(plan, "stages", ()) or ())
    print(f"  plan:         {n} stage{'s' if n != 1 else ''} (the checks of `run` passed; nothing simulated)")
    return 0


def _fmt(x) -> str:
    return f"{float(x) + 0.0:.6g}"  # + 0.0: no "-0" (a circle's velocity at phase 0)


def _n(k: int, word: str) -> str:
    """``1 state``, ``2 states``."""
    return f"{k} {word}{'' if k == 1 else 's'}"


def summary(mission) -> str:
    """A few lines describing a loaded mission.

    Examples
    --------
    >>> from ltlplan.mission.loader import load_mission_text
    >>> m = load_mission_text("system: {model: paper}\\ninitial_state: [0, 0]\\n"
    ...     "trajectories: {z: {type: constant, point: [1, 0]}}\\n"
    ...     "predicates: {p: {track: z, epsilon: 0.5}}\\nspecification: {cosafe: F p}\\n", name="m")
    >>> print(summary(m).splitlines()[0])
    mission m: valid
    """
    names = mission.state_names
    sys_ = mission.system
    lines = [f"mission {mission.name}: valid"]
    lines.append(f"  system:       {getattr(sys_, 'name', 'plant')}, {_n(len(names), 'state')} ({', '.join(names)}), "
                 f"{_n(len(sys_.input_names), 'input')} "
                 f"({', '.join(sys_.input_names)})")
    lines.append("  initial:      " + ", ".join(f"{s}={_fmt(v)}" for s, v in zip(names, mission.initial_state)))
    for name, ref in mission.trajectories.items():
        kind = "linear" if getattr(ref, "is_linear", False) else "nonlinear"
        lines.append(f"  trajectory:   {name} ({kind}, z0 = [{', '.join(_fmt(v) for v in ref.z0)}])")
    for name, poly in mission.regions.items():
        rank = "full column rank" if poly.is_full_rank else "not full column rank"
        lines.append(f"  region:       {name} ({_n(poly.k, 'row')}, {rank})")
    for name, p in mission.predicates.items():
        if p.kind == "track":
            st = ", ".join(names[i] for i in p.states)
            lines.append(f"  predicate:    {name} = ||x - {p.trajectory}|| <= {_fmt(p.epsilon)} over ({st})")
        else:
            lines.append(f"  predicate:    {name} = x in {p.region}")
    spec = mission.specification
    lines.append(f"  co-safe:      {spec.cosafe_text}")
    lines.append(f"  safe:         {spec.safe_text if spec.safe_text is not None else '(none)'}")
    if spec.exclusive:
        lines.append("  exclusive:    " + "; ".join("{" + ", ".join(sorted(g)) + "}" for g in spec.exclusive))
    params = ", ".join(f"{k}={v!r}" if not hasattr(v, "shape") else f"{k}=array{tuple(v.shape)}"
                       for k, v in mission.controller.params.items())
    lines.append(f"  controller:   {mission.controller.name}" + (f" ({params})" if params else ""))
    sim = mission.simulation
    lines.append(f"  simulation:   stage_time={_fmt(sim.stage_time)}, total_time={_fmt(sim.total_time)}, "
                 f"hold_time={_fmt(sim.hold_time)}, seed={sim.seed}")
    return "\n".join(lines)
