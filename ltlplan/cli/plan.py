"""``ltlplan plan MISSION.yaml [--json FILE]``: print the plan of a mission as a table.

Examples
--------
>>> import argparse
>>> parser = argparse.ArgumentParser(prog="ltlplan")
>>> register(parser.add_subparsers(dest="command"))
>>> args = parser.parse_args(["plan", "m.yaml", "--json", "plan.json"])
>>> args.mission, args.json
('m.yaml', 'plan.json')
"""

from __future__ import annotations

import argparse
import sys

from ..errors import LtlplanError
from ..planning.letters import format_letter
from ..planning.planner import plan as make_plan
from ..report.files import refuse_inputs_as_outputs
from .options import add_override_options, load_with_overrides

__all__ = ["register", "format_plan"]


def register(subparsers) -> None:
    """Add the ``plan`` sub-command."""
    p = subparsers.add_parser(
        "plan", help="plan a mission: the stages the controller will solve",
        description="Translate the mission's formulas, search the cheapest accepting path over "
                    "the letters the workspace can produce, and print it as stages.")
    p.add_argument("mission", help="mission file (YAML)")
    p.add_argument("--json", metavar="FILE",
                   help="also write the plan as JSON to FILE ('-': only the JSON, on stdout)")
    add_override_options(p)  # --set / --seed, checked like the file (as for run and check)
    p.set_defaults(handler=_handle)


def _state(q) -> str:
    return "-" if q is None else str(q)


def format_plan(plan) -> str:
    """The plan as a text table with the automata sizes and the warnings.

    Parameters
    ----------
    plan : Plan

    Returns
    -------
    str
    """
    spec = plan.mission.specification
    C, S = plan.cosafe, plan.safe
    lines = [f"mission {plan.mission.name}"]
    lines.append(f"  co-safe: {spec.cosafe_text}  ({C.num_states} states, good prefixes; "
                 "rejecting sink counted)")
    if S is not None:
        lines.append(f"  safe:    {spec.safe_text}  ({S.num_states} states, bad prefixes)")
    else:
        lines.append("  safe:    none")
    lines.append(f"  letters: {len(plan.allowed_letters)} producible: "
                 + " ".join(format_letter(a) for a in plan.allowed_letters[:16])
                 + (" ..." if len(plan.allowed_letters) > 16 else ""))
    ws = getattr(plan, "workspace", None)
    if ws is not None:
        obs = ", ".join(ws.obstacles) or "none"
        lines.append(f"  workspace: ({', '.join(ws.state_names)}) in {list(ws.bounds)}, "
                     f"clearance {ws.clearance:g}, obstacles: {obs}; {len(ws.cells)} convex cells, "
                     f"{ws.graph.number_of_edges()} adjacencies; search explored "
                     f"{(plan.search or {}).get('explored', '?')} product nodes")
    start = f"({_state(plan.start[0])}, {_state(plan.start[1])})"
    lines.append(f"  start:   {start} at t0 = {plan.t0:g}, x0 = {plan.x0.tolist()}")
    header = ("stage", "source -> target", "safe", "goal", "trajectory", "safe set", "avoid",
              "weight")
    rows = []
    for st in plan.stages:
        if st.safe_set is None:
            sset = "-"
        else:
            sset = " & ".join(st.inside) + f" ({st.safe_set.k} rows)"
        wp = getattr(st, "waypoint", None)
        if wp is not None:
            refname = "waypoint (" + ", ".join(f"{v:.3g}" for v in wp) + ")"
            sset += " cells " + ",".join(map(str, st.cells))
        else:
            refname = st.trajectory or ("centre" if st.goal else "-")
        rows.append((str(st.index), f"{st.source} -> {st.target}",
                     f"{_state(st.safe_source)} -> {_state(st.safe_target)}",
                     st.goal or ("(move)" if wp is not None else "(stay)"), refname,
                     sset, ", ".join(st.avoid) or "-", f"{st.weight:.4g}"))
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h)
              for i, h in enumerate(header)]
    lines.append("")
    lines.append("  ".join(h.ljust(w) for h, w in zip(header, widths)).rstrip())
    for r in rows:
        lines.append("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip())
    if not rows:
        lines.append("(no stage: the co-safe part is already satisfied)")
    lines.append("")
    path = " -> ".join(f"({_state(q)}, {_state(s)})" for q, s in plan.path)
    lines.append(f"path: {path}")
    if ws is not None:
        lines.append("cell path: " + " -> ".join(map(str, plan.cell_path)))
    lines.append(f"cost: {plan.cost:.6g}; hold letter: {format_letter(plan.hold_letter)}")
    for w in plan.warnings:
        lines.append(f"warning: {w}")
    return "\n".join(lines)


def _handle(args: argparse.Namespace) -> int:
    if args.json not in (None, "-"):
        refuse_inputs_as_outputs([args.json], [args.mission], what="--json file")
    mission = load_with_overrides(args)
    result = make_plan(mission)
    if args.json == "-":  # JSON only, so that stdout stays machine-readable
        sys.stdout.write(result.to_json() + "\n")
        return 0
    print(format_plan(result))
    if args.json:
        try:
            with open(args.json, "w", encoding="utf-8") as fh:
                fh.write(result.to_json() + "\n")
        except OSError as exc:
            raise LtlplanError(f"cannot write the plan to {args.json}: {exc}") from None
    return 0
