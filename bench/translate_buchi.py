"""State counts of ltlplan.translate_buchi next to Spot's ``ltl2tgba -B`` and ``ltl2tgba``.

The reference counts are Spot's own regression expectations: the ``expected`` table of
``tests/core/ltl2tgba2.test`` in Spot 2.9.4.dev (the test builds
``genltl --dac --eh --sb --hkrss --p`` and prints, per formula, ``ltl2tgba --stats=%s``
(transition-based generalized Büchi), ``-D``, ``-B`` (state-based Büchi) and ``-BD``).  The
formulas are genltl's (``spot/gen/formulas.cc``): the Dwyer-Avrunin-Corbett specification
patterns (``dac``, 55), Etessami-Holzmann (``eh``, 12), Somenzi-Bloem (``sb``, 27), and the
"usual" patterns of robot missions below (their Spot counts are the ``-B`` counts of the
same formulas in that table, or, for ``F G a``, of ``G F a -> G F b``'s persistence half).
Formulas the test drops as duplicates of earlier ones have no Spot count here.

Columns: ``B`` our state-based Büchi states, ``spot -B``, ``ratio``; ``TGBA`` our
transition-based generalized states/sets, ``spot``; ``ms`` CPU milliseconds of our
state-based translation (best of 3, parsing excluded).  With ``--check N``, each automaton is
also checked on N random lasso words against :func:`ltlplan.logic.holds_lasso`.

Usage (from the repository root)::

    python bench/translate_buchi.py                 # every family (about 10 s)
    python bench/translate_buchi.py --only usual,dac --check 50
"""

from __future__ import annotations

import argparse
import math
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ltlplan.automata import translate_buchi  # noqa: E402
from ltlplan.logic import atoms, holds_lasso, parse  # noqa: E402

#: (name, formula, spot -B states, spot TGBA states); reference: Spot's test table (see above)
USUAL = [
    ("recurrence G F a", "G F a", 2, 1),                     # hkrss-2 half; p-5 GF(p0|p1): 2, 1
    ("recurrence G F a & G F b", "G F a & G F b", 3, 1),     # hkrss-2 (GFp0 & GF!p0): 3, 1
    ("recurrence x5", "G F a & G F b & G F c & G F d & G F e", 6, 1),  # eh-10: 6, 1
    ("persistence F G a", "F G a", 2, 2),                    # Spot docs / sb-5 family
    ("response G(a -> F b)", "G (a -> F b)", 2, 2),          # dac-26, p-1: 2, 2
    ("G F a -> G F b", "G F a -> G F b", 4, 3),              # sb-4: 4, 3
    ("stability F G a | G F b", "F G a | G F b", 4, 3),      # eh-7: 4, 3
    ("patrol with order", "G F pick & G (pick -> X (!pick U drop)) & G !danger", None, None),
    ("G F a & G F b & G !c", "G F a & G F b & G !c", None, None),
]

DAC = [
    ("[](!p0)", 1), ("<>p2 -> (!p0 U p2)", 3), ("[](p1 -> [](!p0))", 2),
    ("[]((p1 & !p2 & <>p2) -> (!p0 U p2))", 3), ("[](p1 & !p2 -> (!p0 W p2))", 2),
    ("<>(p0)", 2), ("!p2 W (p0 & !p2)", 2), ("[](!p1) | <>(p1 & <>p0)", 3),
    ("[](p1 & !p2 -> (!p2 W (p0 & !p2)))", 2), ("[](p1 & !p2 -> (!p2 U (p0 & !p2)))", 2),
    ("(!p0 W (p0 W (!p0 W (p0 W []!p0))))", 5),
    ("<>p2 -> ((!p0 & !p2) U (p2 | ((p0 & !p2) U (p2 | ((!p0 & !p2) U (p2 | ((p0 & !p2) U "
     "(p2 | (!p0 U p2)))))))))", 7),
    ("<>p1 -> (!p1 U (p1 & (!p0 W (p0 W (!p0 W (p0 W []!p0))))))", 6),
    ("[]((p1 & <>p2) -> ((!p0 & !p2) U (p2 | ((p0 & !p2) U (p2 | ((!p0 & !p2) U (p2 | "
     "((p0 & !p2) U (p2 | (!p0 U p2))))))))))", 7),
    ("[](p1 -> ((!p0 & !p2) U (p2 | ((p0 & !p2) U (p2 | ((!p0 & !p2) U (p2 | ((p0 & !p2) U "
     "(p2 | (!p0 W p2) | []p0)))))))))", 6),
    ("[](p0)", 1), ("<>p2 -> (p0 U p2)", 3), ("[](p1 -> [](p0))", 2),
    ("[]((p1 & !p2 & <>p2) -> (p0 U p2))", 3), ("[](p1 & !p2 -> (p0 W p2))", 2),
    ("!p0 W p3", 2), ("<>p2 -> (!p0 U (p3 | p2))", 3), ("[]!p1 | <>(p1 & (!p0 W p3))", 5),
    ("[]((p1 & !p2 & <>p2) -> (!p0 U (p3 | p2)))", 3), ("[](p1 & !p2 -> (!p0 W (p3 | p2)))", 2),
    ("[](p0 -> <>p3)", 2), ("<>p2 -> (p0 -> (!p2 U (p3 & !p2))) U p2", 3),
    ("[](p1 -> [](p0 -> <>p3))", 3), ("[]((p1 & !p2 & <>p2) -> ((p0 -> (!p2 U (p3 & !p2))) U p2))", 3),
    ("[](p1 & !p2 -> ((p0 -> (!p2 U (p3 & !p2))) W p2))", 3),
    ("<>p0 -> (!p0 U (p3 & !p0 & X(!p0 U p4)))", 3),
    ("<>p2 -> (!p0 U (p2 | (p3 & !p0 & X(!p0 U p4))))", 4),
    ("([]!p1) | (!p1 U (p1 & <>p0 -> (!p0 U (p3 & !p0 & X(!p0 U p4)))))", 4),
    ("[]((p1 & <>p2) -> (!p0 U (p2 | (p3 & !p0 & X(!p0 U p4)))))", 4),
    ("[](p1 -> (<>p0 -> (!p0 U (p2 | (p3 & !p0 & X(!p0 U p4))))))", 3),
    ("(<>(p3 & X<>p4)) -> ((!p3) U p0)", 3),
    ("<>p2 -> ((!(p3 & (!p2) & X(!p2 U (p4 & !p2)))) U (p2 | p0))", 4),
    ("([]!p1) | ((!p1) U (p1 & ((<>(p3 & X<>p4)) -> ((!p3) U p0))))", 4),
    ("[]((p1 & <>p2)->((!(p3 & (!p2) & X(!p2 U (p4 & !p2)))) U (p2|p0)))", 4),
    ("[](p1 -> (!(p3 & (!p2) & X(!p2 U (p4 & !p2))) U (p2 | p0) | [](!(p3 & X<>p4))))", 3),
    ("[] (p3 & X<> p4 -> X(<>(p4 & <> p0)))", 4),
    ("<>p2 -> (p3 & X(!p2 U p4) -> X(!p2 U (p4 & <> p0))) U p2", 6),
    ("[] (p1 -> [] (p3 & X<> p4 -> X(!p4 U (p4 & <> p0))))", 5),
    ("[] ((p1 & <>p2)->(p3 & X(!p2 U p4) -> X(!p2 U (p4 & <> p0))) U p2)", 13),
    ("[] (p1 -> (p3 & X(!p2 U p4) -> X(!p2 U (p4 & <> p0))) U (p2 |[] (p3 & X(!p2 U p4) -> "
     "X(!p2 U (p4 & <> p0)))))", 9),
    ("[] (p0 -> <>(p3 & X<>p4))", 5), ("<>p2 -> (p0 -> (!p2 U (p3 & !p2 & X(!p2 U p4)))) U p2", 4),
    ("[] (p1 -> [] (p0 -> (p3 & X<> p4)))", 4),
    ("[] ((p1 & <>p2) -> (p0 -> (!p2 U (p3 & !p2 & X(!p2 U p4)))) U p2)", 4),
    ("[] (p1 -> (p0 -> (!p2 U (p3 & !p2 & X(!p2 U p4)))) U (p2 | [](p0 -> (p3 & X<> p4))))", 7),
    ("[] (p0 -> <>(p3 & !p5 & X(!p5 U p4)))", 5),
    ("<>p2 -> (p0 -> (!p2 U (p3 & !p2 & !p5 & X((!p2 & !p5) U p4)))) U p2", 4),
    ("[] (p1 -> [] (p0 -> (p3 & !p5 & X(!p5 U p4))))", 4),
    ("[] ((p1 & <>p2) -> (p0 -> (!p2 U (p3 & !p2 & !p5 & X((!p2 & !p5) U p4)))) U p2)", 4),
    ("[] (p1 -> (p0 -> (!p2 U (p3 & !p2 & !p5 & X((!p2 & !p5) U p4)))) U (p2 | [] (p0 -> "
     "(p3 & !p5 & X(!p5 U p4)))))", 7),
]

EH = [
    ("p0 U (p1 & G(p2))", 2), ("p0 U (p1 & X(p2 U p3))", 3),
    ("p0 U (p1 & X(p2 & (F(p3 & X(F(p4 & X(F(p5 & X(F(p6))))))))))", 7),
    ("F(p0 & X(G(p1)))", 2), ("F(p0 & X(p1 & X(F(p2))))", 4), ("F(p0 & X(p1 U p2))", 3),
    ("(F(G(p0))) | (G(F(p1)))", 4), ("G(p0 -> (p1 U p2))", 2),
    ("G(p0 & X(F(p1 & X(F(p2 & X(F(p3)))))))", 4),
    ("(G(F(p0))) & (G(F(p1))) & (G(F(p2))) & (G(F(p3))) & (G(F(p4)))", 6),
    ("(p0 U (p1 U p2)) | (p1 U (p2 U p0)) | (p2 U (p0 U p1))", 2),
    ("G(p0 -> (p1 U ((G(p2)) | (G(p3)))))", 4),
]

SB = [
    ("p0 U p1", 2), ("p0 U (p1 U p2)", 3), ("!(p0 U (p1 U p2))", 3), ("G(F(p0)) -> G(F(p1))", 4),
    ("(F(p0)) U (G(p1))", 3), ("(G(p0)) U p1", 4), ("!((F(F(p0))) <-> (F(p)))", 3),
    ("!((G(F(p0))) -> (G(F(p))))", 3), ("!((G(F(p0))) <-> (G(F(p))))", 5), ("p0 R (p0 | p1)", 2),
    ("(X p0 U X p1) | !X(p0 U p1)", 1), ("(X p0 U p1) | !X(p0 U (p0 & p1))", 1),
    ("G(p0 -> F(p1)) & (((X(p0)) U p1) | !X(p0 U (p0 & p1)))", 2),
    ("G(p0 -> F(p1)) & (((X(p0)) U X(p1)) | !X(p0 U p1))", 2),
    ("G(p0 -> F(p1))", None),  # sb-15 = dac-26: dropped as a duplicate
    ("!G(p0 -> X(p1 R p2))", 3), ("!(F(G(p0)) | F(G(p1)))", 3), ("G(F(p0) & F(p1))", 3),
    ("F(p0) & F(!p0)", 4), ("(X(p1) & p2) R X(((p3 U p0) R p2) U (p3 R p2))", 5),
    ("(G(p1 | G(F(p0))) & G(p2 | G(F(!p0)))) | G(p1) | G(p2)", 6),
    ("(G(p1 | F(G(p0))) & G(p2 | F(G(!p0)))) | G(p1) | G(p2)", 3),
    ("!((G(p1 | G(F(p0))) & G(p2 | G(F(!p0)))) | G(p1) | G(p2))", 6),
    ("!((G(p1 | F(G(p0))) & G(p2 | F(G(!p0)))) | G(p1) | G(p2))", 4),
    ("(G(p1 | X(G p0))) & (G (p2 | X(G !p0)))", 3), ("G(p1 | (X p0 & X!p0))", 1),
    ("(p0 U p0) | (p1 U p0)", 2),
]

FAMILIES = {"usual": None, "dac": DAC, "eh": EH, "sb": SB}


def _cpu_ms(f, state_based: bool) -> tuple[float, object]:
    best, aut = math.inf, None
    for _ in range(3):
        t = time.process_time()
        aut = translate_buchi(f, state_based=state_based)
        best = min(best, time.process_time() - t)
        if best > 0.2:
            break
    return best * 1000, aut


def _check(f, a, g, n: int, rng: random.Random) -> int:
    names = sorted(atoms(f)) or ["p"]
    bad = 0
    for _ in range(n):
        def letter():
            return {x for x in names if rng.random() < 0.5}
        u = [letter() for _ in range(rng.randint(0, 3))]
        v = [letter() for _ in range(rng.randint(1, 4))]
        want = holds_lasso(f, u, v)
        bad += (a.accepts_lasso(u, v) != want) + (g.accepts_lasso(u, v) != want)
    return bad


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=",".join(FAMILIES), help="families: usual,dac,eh,sb")
    ap.add_argument("--check", type=int, default=0, metavar="N",
                    help="check each automaton on N random lasso words against holds_lasso")
    args = ap.parse_args(argv)
    rng = random.Random(2024)
    translate_buchi("G F a")  # imports and caches warm
    rows = []
    for fam in args.only.split(","):
        if fam not in FAMILIES:
            ap.error(f"unknown family {fam!r}; choose among {', '.join(FAMILIES)}")
        cases = (USUAL if fam == "usual"
                 else [(f"{fam}-{i}", text, spot, None) for i, (text, spot) in
                       enumerate(FAMILIES[fam], 1)])  # type: ignore[arg-type]
        for name, text, spot_b, spot_g in cases:
            f = parse(text)
            ms, a = _cpu_ms(f, True)
            g = translate_buchi(f, state_based=False)
            bad = _check(f, a, g, args.check, rng) if args.check else 0
            rows.append((name, text, a.num_states, spot_b, g.num_states, g.num_sets, spot_g, ms, bad))
    w = max(len(r[0]) for r in rows)
    print(f"{'pattern':<{w}}  {'B':>3} {'spot -B':>7} {'ratio':>5}  {'TGBA':>7} {'spot':>4}  "
          f"{'ms':>7}" + ("  wrong" if args.check else "") + "  formula")
    ratios = []
    for name, text, b, sb, gn, gs, sg, ms, bad in rows:
        ratio = f"{b / sb:5.2f}" if sb else "    -"
        if sb:
            ratios.append(b / sb)
        print(f"{name:<{w}}  {b:>3} {sb if sb is not None else '-':>7} {ratio}  "
              f"{f'{gn}/{gs}':>7} {sg if sg is not None else '-':>4}  {ms:7.1f}"
              + (f"  {bad:>5}" if args.check else "") + f"  {text}")
    if ratios:
        within = sum(r <= 2 for r in ratios)
        geo = math.exp(sum(map(math.log, ratios)) / len(ratios))
        print(f"\n{len(ratios)} formulas with a Spot count: {within} within 2x of ltl2tgba -B, "
              f"{sum(r <= 1 for r in ratios)} at most its size, largest ratio {max(ratios):.2f}, "
              f"geometric mean {geo:.2f}; slowest {max(r[7] for r in rows):.0f} ms")
    if args.check:
        wrong = sum(r[8] for r in rows)
        print(f"checked {args.check} lasso words per automaton (state-based and TGBA): "
              f"{wrong} wrong")
        return 1 if wrong else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
