"""Benchmark ltlplan.translate against flloat 0.3.0 and LTLf2DFA 2.0.0.

The peers are *not* dependencies of ltlplan: install them, with ltlplan, into
the benchmark's own virtual environment (LTLf2DFA needs Debian's ``mona``)::

    apt-get update && apt-get install -y mona
    python3 -m venv /work/bench-venv
    /work/bench-venv/bin/pip install flloat==0.3.0 ltlf2dfa==2.0.0 -e /work/main

Run (from the repository root)::

    /work/bench-venv/bin/python bench/translate.py --quick   # a few minutes
    /work/bench-venv/bin/python bench/translate.py           # the full table (~30 min)
    /work/bench-venv/bin/python bench/translate.py --only coverage,xchain --no-peers
    /work/bench-venv/bin/python bench/translate.py --profile coverage 12

Every measurement runs in its own subprocess (``--worker``) with a timeout
(``--timeout``, 60 s by default; 10 s with ``--quick``), so a slow peer cannot
hang the table.  Times are measured inside the worker around the translation
of an already parsed formula (each tool's own parser), so interpreter start,
imports, parsing and one-time set-up (parser tables, a first translation of
``F(a)``) are excluded, for every tool alike.
The main column is CPU seconds (MONA's included, as a child process), which
is robust on a shared machine; fast runs (< 0.2 s) are repeated up to 5
times and the best is kept (as ``timeit`` does).  When a peer times
out on a family, its larger ``n`` are skipped.  LTLf2DFA gives MONA at most 30 s
and then fails with a TypeError; that is reported as a time-out too.  ``MB`` is the peak resident
memory of our worker process (``ru_maxrss``: interpreter and numpy included).

State counts.  ``ours`` is the size of our minimal *complete* good-prefix DFA,
rejecting sink counted.  flloat and LTLf2DFA build DFAs of LTLf (finite-trace)
semantics and may leave the rejecting sink out, so all three tools are also
compared on ``live`` states (states from which an accepting state is
reachable, i.e. without the rejecting sink).  For every family below the two
semantics give the same language (the formulas only use ``F``, ``U``, strong
``X``, literals, ``&``), so the live counts must agree; for random formulas
the table reports how often they agree (they may differ where good prefixes
and informative LTLf prefixes differ, e.g. ``F(!p & (X q | X !q))``).

Families (atoms ``p1 .. pn``):

coverage         ``F p1 & ... & F pn``
sequenced        ``F(p1 & F(p2 & ... F pn))``
ordered          sequenced visit ``& (!p2 U p1) & ... & (!pn U p(n-1))``
strict           strict ordering: ``T1`` with ``Ti = (!pi & !p(i+1) & ... & !pn & !p(i-1)) U
                 (pi & !p(i+1) & ... & !pn & X T(i+1))`` and ``Tn = (!pn & !p(n-1)) U pn``
                 (``T1 = F p1`` when n = 1): the p's are visited in order, no later p holds
                 before or with the first pi, and ``p(i-1)`` does not hold again between
                 the step after its first visit and the first visit of ``pi``.  This is
                 *equivalent* to the ordered visit plus the co-safe "no recurrence" conditions
                 ``(!pi U (pi & X(!pi U p(i+1))))`` and ``(!pj U (pi & !pj))`` for j > i (the
                 test suite checks that both give equal automata for n <= 6), written as one
                 nested until chain.
right-until      ``p1 U (p2 U (... U pn))``
left-until       ``((p1 U p2) U p3) ... U pn``
paper            ``F p2 & (!p2 U p1)``
xchain           ``F(p1 & X(p2 & ... X pn))``
random           100 random co-safe formulas (seed 2024; atoms p1..p4; literals, ``&``,
                 ``|``, ``X``, ``F``, ``U``; 4 to 12 operators)
"""

from __future__ import annotations

import argparse
import json
import os
import random
import resource
import subprocess
import sys
import time

from ltlplan.automata.families import (coverage, left_until, ordered, paper, right_until,
                                       sequenced, strict, xchain)

HERE = os.path.dirname(os.path.abspath(__file__))


# the families (formula text understood by ltlplan, flloat and LTLf2DFA alike) live in
# ltlplan.automata.families, shared with the tests


def random_formulas(count: int, seed: int = 2024) -> list[str]:
    rng = random.Random(seed)

    def gen(size: int) -> str:
        if size <= 0:
            a = f"p{rng.randint(1, 4)}"
            return a if rng.random() < 0.7 else f"!{a}"
        op = rng.choice(["&", "|", "X", "F", "U", "U", "F", "&"])
        if op in ("X", "F"):
            return f"{op}({gen(size - 1)})"
        k = rng.randint(0, size - 1)
        return f"({gen(k)} {op} {gen(size - 1 - k)})"

    return [gen(rng.randint(4, 12)) for _ in range(count)]


FULL = {
    "coverage": (coverage, list(range(1, 13))),
    "sequenced": (sequenced, [1, 2, 3, 4, 5, 6, 8, 10, 12, 14, 16, 18, 20, 25, 30]),
    "ordered": (ordered, [1, 2, 3, 4, 5, 6, 8, 10, 12, 14, 16, 18, 20, 25, 30]),
    "strict": (strict, [1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 30, 40, 50, 64]),
    "right-until": (right_until, [2, 3, 4, 5, 6, 8, 10, 12, 14, 16, 18, 20, 25, 30]),
    "left-until": (left_until, list(range(2, 13))),
    "paper": (paper, [2]),
    "xchain": (xchain, list(range(1, 13))),
}
QUICK = {
    "coverage": [1, 2, 3, 4, 6, 8, 12],
    "sequenced": [2, 4, 8, 16, 30],
    "ordered": [2, 4, 8, 30],
    "strict": [2, 4, 8, 64],
    "right-until": [2, 4, 8, 30],
    "left-until": [2, 4, 8, 12],
    "paper": [2],
    "xchain": [2, 4, 8, 12],
}


# ------------------------------------------------------------------------------------------
# workers (one formula, one tool, one process)
# ------------------------------------------------------------------------------------------
def _live(states, accepting, edges) -> int:
    """Number of states from which an accepting state is reachable."""
    preds: dict = {}
    for s, t in edges:
        preds.setdefault(t, set()).add(s)
    seen = set(accepting)
    stack = list(accepting)
    while stack:
        t = stack.pop()
        for s in preds.get(t, ()):
            if s not in seen:
                seen.add(s)
                stack.append(s)
    return len(seen & set(states))


def _clock() -> tuple[float, float]:
    """(wall, cpu) where cpu counts this process and its finished children (MONA)."""
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return time.perf_counter(), time.process_time() + ch.ru_utime + ch.ru_stime


def _measure(fn):
    """``(result, wall, cpu)``: the best of up to 5 runs while a run takes under 0.2 s."""
    best = None
    for k in range(5):
        w0, c0 = _clock()
        result = fn()
        w1, c1 = _clock()
        if best is None or c1 - c0 < best[2]:
            best = (result, w1 - w0, c1 - c0)
        if c1 - c0 > 0.2:
            break
    return best


def _worker(tool: str, text: str) -> dict:
    """Measure one translation; one-time set-up (imports, parser tables, a first small
    translation) is done first, for every tool alike."""
    if tool == "ours":
        from ltlplan.automata import translate
        from ltlplan.logic.parser import parse

        translate(parse("F(a)"))  # warm: lark tables, numpy
        f = parse(text)
        a, wall, cpu = _measure(lambda: translate(f))
        live = a.num_states - (a.rejecting_sink is not None)
        return {"states": a.num_states, "live": live, "seconds": wall, "cpu": cpu,
                "mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
    if tool == "flloat":
        from flloat.parser.ltlf import LTLfParser

        parser = LTLfParser()
        parser("F(a)").to_automaton()
        f = parser(text)
        a, wall, cpu = _measure(lambda: f.to_automaton())
        edges = [(s, t) for s, _, t in a.get_transitions()]
        return {"states": len(a.states), "live": _live(a.states, a.accepting_states, edges),
                "seconds": wall, "cpu": cpu}
    if tool == "ltlf2dfa":
        from ltlf2dfa.parser.ltlf import LTLfParser

        parser = LTLfParser()
        parser("F(a)").to_dfa()
        f = parser(text)
        dot, w, c = _measure(lambda: f.to_dfa())
        w0, c0, w1, c1 = 0.0, 0.0, w, c
        states, accepting, edges = set(), set(), []
        for line in dot.splitlines():
            line = line.strip().rstrip(";")
            if line.startswith("node [shape = doublecircle]"):
                accepting |= {int(x) for x in line.split("]", 1)[1].replace(";", " ").split()}
            elif "->" in line and not line.startswith("init"):
                src, rest = line.split("->", 1)
                dst = rest.split("[", 1)[0]
                edges.append((int(src), int(dst)))
                states |= {int(src), int(dst)}
        states |= accepting
        return {"states": len(states), "live": _live(states, accepting, edges),
                "seconds": w1 - w0, "cpu": c1 - c0}
    raise SystemExit(f"unknown tool {tool}")


def run_worker(tool: str, text: str, timeout: float) -> dict:
    """Run one measurement in a subprocess; ``{"error": ...}`` on failure or time-out."""
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", tool, text]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": "timeout"}
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["?"])[-1]
        if "argument of type 'bool' is not iterable" in last:
            # LTLf2DFA gives MONA 30 s (communicate(timeout=30)) and then fails like this
            return {"error": "timeout"}
        return {"error": last[:60]}
    return json.loads(out.stdout.strip().splitlines()[-1])


# ------------------------------------------------------------------------------------------
# table
# ------------------------------------------------------------------------------------------
def _fmt_t(r, key="cpu") -> str:
    if r is None:
        return "-"
    if "error" in r:
        return ">timeout" if r["error"] == "timeout" else "error"
    return f"{r[key]:.3f}"


def _fmt_live(r) -> str:
    if r is None:
        return "-"
    return "?" if "error" in r else str(r["live"])


def _ratio(peer, ours) -> str:
    if peer is None or ours is None or "error" in ours:
        return "-"
    if "error" in peer:
        return f">{TIMEOUT / max(ours['cpu'], 1e-6):.0f}x" if peer["error"] == "timeout" else "-"
    return f"{peer['cpu'] / max(ours['cpu'], 1e-6):.0f}x"


HEADER = (f"{'family':<11} {'n':>3} {'states':>6} | {'live:ours':>9} {'flloat':>6} {'l2dfa':>6} | "
          f"{'cpu s:ours':>10} {'flloat':>9} {'l2dfa':>9} | {'x flloat':>8} {'x l2dfa':>8} | "
          f"{'wall':>6} {'MB':>4}")


def row(family: str, n, ours, fl, l2) -> str:
    ok = ours is not None and "error" not in ours
    st = str(ours["states"]) if ok else "?"
    mb = f"{ours['mb']:.0f}" if ok else "-"
    return (f"{family:<11} {n!s:>3} {st:>6} | {_fmt_live(ours):>9} {_fmt_live(fl):>6} "
            f"{_fmt_live(l2):>6} | {_fmt_t(ours):>10} {_fmt_t(fl):>9} {_fmt_t(l2):>9} | "
            f"{_ratio(fl, ours):>8} {_ratio(l2, ours):>8} | {_fmt_t(ours, 'seconds'):>6} {mb:>4}")


TIMEOUT = 60.0


def main(argv=None) -> int:
    global TIMEOUT
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="few sizes, 10 s timeout, 20 random formulas")
    ap.add_argument("--timeout", type=float, default=None, help="seconds per peer call (default 60)")
    ap.add_argument("--only", default="", help="comma-separated families (and/or 'random')")
    ap.add_argument("--no-peers", action="store_true", help="only time ltlplan")
    ap.add_argument("--random", type=int, default=None, help="number of random formulas (default 100)")
    ap.add_argument("--profile", nargs=2, metavar=("FAMILY", "N"), help="cProfile one translation")
    ap.add_argument("--worker", nargs=2, metavar=("TOOL", "FORMULA"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(_worker(*args.worker)))
        return 0
    if args.profile:
        import cProfile
        import pstats

        from ltlplan.automata import translate
        from ltlplan.logic.parser import parse

        f = parse(FULL[args.profile[0]][0](int(args.profile[1])))
        prof = cProfile.Profile()
        t0 = time.perf_counter()
        prof.enable()
        a = translate(f)
        prof.disable()
        print(f"{args.profile[0]} n={args.profile[1]}: {a.num_states} states, "
              f"{time.perf_counter() - t0:.3f} s under the profiler")
        pstats.Stats(prof).sort_stats("tottime").print_stats(15)
        return 0
    TIMEOUT = args.timeout or (10.0 if args.quick else 60.0)
    only = {x for x in args.only.split(",") if x}
    tools = [] if args.no_peers else ["flloat", "ltlf2dfa"]
    print(f"# ltlplan.translate vs flloat 0.3.0 and LTLf2DFA 2.0.0; peer timeout {TIMEOUT:.0f} s "
          f"(wall); cpu s = CPU seconds of the translation of a parsed formula (MONA's included; "
          f"interpreter start, imports and parsing excluded); wall = our wall-clock seconds; 'states' = our complete "
          f"minimal DFA (rejecting sink counted); 'live' = states without the rejecting sink; "
          f"'x peer' = peer cpu / our cpu; MB = peak RSS of our worker process")
    print(HEADER)
    print("-" * len(HEADER))
    for family, (build, sizes) in FULL.items():
        if only and family not in only:
            continue
        if args.quick:
            sizes = QUICK[family]
        dead: set[str] = set()
        for n in sizes:
            text = build(n)
            ours = run_worker("ours", text, max(TIMEOUT, 120.0))
            res = {}
            for tool in tools:
                if tool in dead:
                    res[tool] = None
                    continue
                res[tool] = run_worker(tool, text, TIMEOUT)
                if "error" in res[tool]:
                    dead.add(tool)
            print(row(family, n if family != "paper" else "-", ours, res.get("flloat"),
                      res.get("ltlf2dfa")), flush=True)
    if not only or "random" in only:
        count = args.random if args.random is not None else (20 if args.quick else 100)
        formulas = random_formulas(count)
        tot = {"ours": 0.0, "flloat": 0.0, "ltlf2dfa": 0.0}
        worst = {"ours": 0.0, "flloat": 0.0, "ltlf2dfa": 0.0}
        fails = {"flloat": 0, "ltlf2dfa": 0}
        agree = {"flloat": 0, "ltlf2dfa": 0}
        compared = {"flloat": 0, "ltlf2dfa": 0}
        slower = {"flloat": 0, "ltlf2dfa": 0}
        min_ratio = {"flloat": float("inf"), "ltlf2dfa": float("inf")}
        under_100 = {"flloat": 0, "ltlf2dfa": 0}
        max_states = 0
        for text in formulas:
            ours = run_worker("ours", text, 120.0)
            if "error" in ours:
                print(f"random: ours failed on {text}: {ours['error']}")
                continue
            tot["ours"] += ours["cpu"]
            worst["ours"] = max(worst["ours"], ours["cpu"])
            max_states = max(max_states, ours["states"])
            for tool in tools:
                r = run_worker(tool, text, min(TIMEOUT, 20.0))
                if "error" in r:
                    fails[tool] += 1
                    continue
                tot[tool] += r["cpu"]
                worst[tool] = max(worst[tool], r["cpu"])
                compared[tool] += 1
                agree[tool] += r["live"] == ours["live"]
                slower[tool] += r["cpu"] < ours["cpu"]
                ratio = r["cpu"] / max(ours["cpu"], 1e-9)
                min_ratio[tool] = min(min_ratio[tool], ratio)
                under_100[tool] += ratio < 100
        print("-" * len(HEADER))
        print(f"random ({count} formulas, largest {max_states} states): total cpu seconds ours "
              f"{tot['ours']:.4f} (worst {worst['ours']:.4f})")
        for tool in tools:
            print(f"  {tool}: total {tot[tool]:.3f} s (worst {worst[tool]:.3f}) on {compared[tool]} "
                  f"finished, {fails[tool]} timed out/failed; live state counts equal to ours on "
                  f"{agree[tool]}/{compared[tool]}; faster than ours on {slower[tool]}; "
                  f"smallest ratio {min_ratio[tool]:.0f}x, {under_100[tool]} under 100x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
