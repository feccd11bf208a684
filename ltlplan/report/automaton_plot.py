"""``automaton.png``: the co-safe (and safe) automaton with the path taken highlighted, drawn by
Graphviz when it is installed and small enough, else by a built-in layered layout."""

from __future__ import annotations

import logging
import shutil

import numpy as np

from .figures import figure

_log = logging.getLogger("ltlplan.report")

__all__ = ["plot_automaton", "draw_automaton", "automaton_dot", "layered_layout", "BUILTIN_LABELLED_EDGES", "GRAPHVIZ_MAX_STATES"]


def layered_layout(G, start) -> dict:
    """Nodes in columns: topological generations when the graph without self-loops is acyclic
    (co-safe DFAs usually are), else the BFS distance from ``start``; spread vertically."""
    import networkx as nx

    H = nx.DiGraph()
    H.add_nodes_from(G.nodes)
    H.add_edges_from((u, v) for u, v in G.edges if u != v)
    layer: dict = {}
    if nx.is_directed_acyclic_graph(H):
        for d, gen in enumerate(nx.topological_generations(H)):
            for v in gen:
                layer[v] = d
    else:
        dist = nx.single_source_shortest_path_length(H, start) if start in H else {}
        far = max(dist.values(), default=0) + 1
        layer = {v: dist.get(v, far) for v in G.nodes}
    layers: dict[int, list] = {}
    for v in G.nodes:
        layers.setdefault(layer[v], []).append(v)
    pos = {}
    for d, vs in layers.items():
        vs = sorted(vs, key=lambda v: (0, v, "") if isinstance(v, int) else (1, 0, str(v)))
        for i, v in enumerate(vs):
            pos[v] = (1.3 * float(d), 1.2 * ((len(vs) - 1) / 2.0 - i))
    return pos


def automaton_dot(automaton, visited_edges: list, planned_edges: set, accept_fill: str) -> str:
    """DOT text of the automaton with the taken edges red (numbered) and the planned ones blue."""
    import json

    order: dict[tuple, list[int]] = {}
    for k, e in enumerate(visited_edges):
        order.setdefault(tuple(e), []).append(k + 1)
    accepting = set(automaton.accepting)
    lines = ["digraph automaton {", "  rankdir=LR; bgcolor=white; nodesep=0.35; ranksep=0.6;",
             '  node [shape=circle, fontname="Helvetica", fontsize=11, width=0.45, fixedsize=true];',
             '  edge [fontname="Helvetica", fontsize=9, arrowsize=0.7];',
             '  init [shape=point, width=0.06, label=""];', f"  init -> {automaton.initial};"]
    for q in automaton.states:
        attrs = []
        if q in accepting:
            attrs += ["shape=doublecircle", "style=filled", f'fillcolor="{accept_fill}"']
        elif is_sink(automaton, q):
            attrs += ["style=filled", 'fillcolor="#f6d5d5"']
        lines.append(f'  {q} [label="{q}"{", " if attrs else ""}{", ".join(attrs)}];')
    for u, v, _guard in automaton.edges():
        label = automaton.label(u, v)
        attrs = [f"label={json.dumps(label, ensure_ascii=False)}"]
        if (u, v) in order:
            attrs[0] = f"label={json.dumps(label + '  [' + ','.join(map(str, order[(u, v)])) + ']', ensure_ascii=False)}"
            attrs += ['color="#d62728"', 'fontcolor="#d62728"', "penwidth=2.4"]
        elif (u, v) in planned_edges:
            attrs += ['color="#1f77b4"', 'fontcolor="#1f77b4"', "penwidth=1.6"]
        else:
            attrs += ['color="#8c8c8c"', 'fontcolor="#595959"']
        lines.append(f"  {u} -> {v} [{', '.join(attrs)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


#: the built-in layout writes every guard up to this many edges, else only highlighted ones
BUILTIN_LABELLED_EDGES = 16


#: automata up to this many states are drawn by Graphviz when ``dot`` is on PATH
GRAPHVIZ_MAX_STATES = 200


def graphviz_image(dot_text: str):
    """The PNG that Graphviz's ``dot`` renders from ``dot_text`` (an RGBA array), or None."""
    import io
    import shutil
    import subprocess

    exe = shutil.which("dot")
    if exe is None:
        return None
    try:
        out = subprocess.run([exe, "-Tpng", "-Gdpi=160"], input=dot_text.encode("utf-8"),
                             capture_output=True, timeout=30, check=True).stdout
        import matplotlib.image as mpimg

        return mpimg.imread(io.BytesIO(out), format="png")
    except Exception as exc:  # noqa: BLE001 - a broken Graphviz falls back to our layout
        _log.info("Graphviz's dot failed (%s); drawing the automaton with the built-in layout",
                  exc)
        return None


def draw_automaton(ax, automaton, visited_edges: list, planned_edges: set, title: str,
                    accept_fill: str = "#d8f0d8") -> None:
    n = getattr(automaton, "num_states", None)
    if n is None:
        n = len(list(getattr(automaton, "states", ())))
    if n <= GRAPHVIZ_MAX_STATES and shutil.which("dot") is not None:
        try:
            dot_text = automaton_dot(automaton, visited_edges, planned_edges, accept_fill)
        except Exception as exc:  # noqa: BLE001 - an automaton-like object without the methods
            _log.info("no DOT text for the automaton (%s); using the built-in layout", exc)
            dot_text = None
        img = graphviz_image(dot_text) if dot_text is not None else None
        if img is not None:
            ax.imshow(img, interpolation="lanczos")
            ax.set_axis_off()
            ax.set_title(title + "\n(drawn by Graphviz)", fontsize=9)
            return
    draw_builtin(ax, automaton, visited_edges, planned_edges, title, accept_fill)


def draw_builtin(ax, automaton, visited_edges: list, planned_edges: set, title: str,
                  accept_fill: str = "#d8f0d8") -> None:
    import networkx as nx
    from matplotlib.patches import FancyArrowPatch

    G = automaton.to_networkx()
    pos = layered_layout(G, automaton.initial)
    accepting = set(automaton.accepting)
    order: dict[tuple, list[int]] = {}
    for k, e in enumerate(visited_edges):
        order.setdefault(e, []).append(k + 1)
    extent: list[tuple[float, float]] = []
    # many edges: only the taken and planned ones keep their guard (the others are faint; every
    # guard is in automaton.hoa / automaton.dot and in `ltlplan translate`)
    busy = G.number_of_edges() > BUILTIN_LABELLED_EDGES
    for (u, v, data) in G.edges(data=True):
        label = str(data.get("label", data.get("guard", "")))
        taken = (u, v) in order
        planned = (u, v) in planned_edges
        color = "tab:red" if taken else ("tab:blue" if planned else ("0.75" if busy else "0.55"))
        lw = 2.4 if taken else (1.6 if planned else (0.6 if busy else 0.9))
        if busy and not (taken or planned):
            label = ""
        if u == v:
            x, y = pos[u]
            loop = FancyArrowPatch((x - 0.1, y + 0.13), (x + 0.1, y + 0.13),
                                   connectionstyle="arc3,rad=-1.8", arrowstyle="-|>",
                                   mutation_scale=10, color=color, lw=lw)
            ax.add_patch(loop)
            if label:
                ax.text(x, y + 0.42, label, fontsize=7, ha="center", color=color)
            extent.append((x, y + 0.5))
            continue
        (x1, y1), (x2, y2) = pos[u], pos[v]
        dx, dy = x2 - x1, y2 - y1
        gap = int(round(abs(dx) / 1.3))
        if gap >= 2:  # skip edges bend away from the nodes in between (else alternate sides)
            lo_x, hi_x = min(x1, x2), max(x1, x2)
            mids = [p[1] for p in pos.values() if lo_x + 0.1 < p[0] < hi_x - 0.1]
            between = [p for p in pos.values() if lo_x + 0.1 < p[0] < hi_x - 0.1]
            clear = all(abs(py - (y1 + dy * (px - x1) / dx)) > 0.4 for px, py in between)
            line_y = (y1 + y2) / 2
            straight = clear and bool(between)
            if straight:
                up = False
            elif mids and abs(np.mean(mids) - line_y) > 1e-9:
                up = np.mean(mids) < line_y  # nodes below the chord: bend upwards
            else:
                up = int(round(x1 / 1.3)) % 2 == 1
            # apex offset in y is -rad*dx/2: upwards needs rad*dx < 0
            rad = (0.22 + 0.08 * (gap - 2)) * (-1 if up else 1) * (1 if dx > 0 else -1)
            if straight:  # the chord passes between the nodes: keep it (nearly) straight
                rad = 0.02
        else:
            rad = 0.25 if G.has_edge(v, u) else 0.08
        arrow = FancyArrowPatch(pos[u], pos[v], connectionstyle=f"arc3,rad={rad}", arrowstyle="-|>",
                                mutation_scale=12, color=color, lw=lw, shrinkA=14, shrinkB=14)
        ax.add_patch(arrow)
        # apex of the quadratic Bezier curve of arc3 (equal aspect: data ~ display units)
        mx, my = (x1 + x2) / 2 + 0.5 * rad * dy, (y1 + y2) / 2 - 0.5 * rad * dx
        if gap >= 2 and abs(rad) < 0.05:  # label a straight skip edge near its start
            mx, my = x1 + 0.3 * dx, y1 + 0.3 * dy
        extent.append((mx, my))
        txt = label + (f"  [{','.join(map(str, order[(u, v)]))}]" if taken else "")
        if txt:
            ax.text(mx, my, txt, fontsize=7, ha="center", va="center", color=color,
                    bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.8))
    sinks_rej = {q for q in G.nodes if q not in accepting and is_sink(automaton, q)}
    for q, (x, y) in pos.items():
        fc = accept_fill if q in accepting else ("#f6d5d5" if q in sinks_rej else "white")
        ax.plot(x, y, "o", ms=26, mfc=fc, mec="k", mew=1.2)
        if q in accepting:
            ax.plot(x, y, "o", ms=20, mfc="none", mec="k", mew=1.0)
        ax.text(x, y, str(q), ha="center", va="center", fontsize=8)
    x0, y0 = pos[automaton.initial]
    ax.annotate("", xy=(x0 - 0.12, y0), xytext=(x0 - 0.45, y0),
                arrowprops=dict(arrowstyle="-|>", color="k"))
    pts = list(pos.values()) + extent
    xs = [p[0] for p in pts]
    ys = [p[1] for p in pts]
    ax.set_xlim(min(xs) - 0.7, max(xs) + 0.7)
    ax.set_ylim(min(ys) - 0.5, max(ys) + 0.6)
    ax.set_aspect("equal", adjustable="box")
    ax.set_axis_off()
    if busy:
        title += f"\n({G.number_of_edges()} edges: guards shown on the taken and planned ones)"
    ax.set_title(title, fontsize=9)


def is_sink(automaton, q) -> bool:
    try:
        return bool(automaton.is_sink(q))
    except Exception:  # noqa: BLE001
        return False


def plot_automaton(result):
    """The co-safe automaton (and the safe one) with the edges taken (red, numbered in order)
    and the planned ones (blue)."""
    panels = [("cosafe", result.cosafe)] + ([("safe", result.safe)] if result.safe is not None else [])
    fig = figure(6.5 * len(panels), 4.8)
    axes = fig.subplots(1, len(panels))
    axes = np.atleast_1d(axes)
    planned: set = set()
    plans = ([result.plan] if result.plan is not None else []) + [r.plan for r in result.replans]
    for p in plans:
        for s in getattr(p, "stages", ()):
            planned.add((s.source, s.target))
    for ax, (which, aut) in zip(axes, panels):
        visited = []
        for st in result.steps:
            pair = st.cosafe if which == "cosafe" else st.safe
            if pair is not None and pair[0] != pair[1]:
                visited.append(tuple(pair))
        if which == "cosafe":
            title = ("co-safe automaton (good prefixes; green: accepting, red fill: rejecting sink)"
                     "\nred: edges taken [order], blue: planned")
        else:
            title = ("safe automaton (bad prefixes; red fill: accepting = violated)"
                     "\nred: edges taken [order]")
        draw_automaton(ax, aut, visited, planned if which == "cosafe" else set(), title,
                        accept_fill="#d8f0d8" if which == "cosafe" else "#f6d5d5")
    return fig
