"""Minimisation of a DFA given as a shared multi-terminal decision diagram.

A diagram is a list of internal nodes ``(level, lo, hi)``; a reference ``r >= 0`` is a
node, ``r < 0`` the leaf state ``~r``; each state has a root reference.  Used by
:func:`ltlplan.translate` and :meth:`ltlplan.Automaton.from_hoa`; imports nothing of
the package but nothing of :mod:`.automaton` either, so both can use it.
"""

from __future__ import annotations

import re

__all__ = ["refine", "refine_moore", "refine_hopcroft", "quotient", "canonical_diagram", "natural_key", "intern_node"]


def natural_key(name: str) -> tuple:
    """Sort key putting ``p2`` before ``p10`` (the variable order of the diagrams)."""
    return tuple((0, int(part), "") if part.isdigit() else (1, 0, part)
                 for part in re.split(r"(\d+)", name) if part != "") + ((2, 0, name),)


def refine_hopcroft(nodes, roots, block: list[int]) -> list[int]:
    """The coarsest refinement of the partition ``block`` under which equivalent states go to
    equivalent states on every letter (language equivalence, from an initial partition coarser
    than it): Hopcroft's algorithm with symbolic splitters.

    A splitter is a block ``C``; a state ``q`` that can reach ``C`` gets the key "the guard of
    ``q``'s edges into ``C``" (its diagram with the leaves in ``C`` as *true*, the others as
    *false*, reduced and hash-consed, so equal guards are equal numbers), and every block is
    cut by that key (the states that cannot reach ``C`` have the key *false*).  Only the
    predecessors of ``C`` are looked at, and after a cut all pieces but the largest are
    queued (the largest is implied by the others and the block before the cut), so a state
    is re-keyed O(log n) times per edge into it.  This is the symbolic form of Hopcroft
    (1971) that D'Antoni and Veanes (2014) describe for automata with predicates on their
    edges.  Its cost is per edge, where Moore's rounds (:func:`refine_moore`) cost the shared
    diagram once per round: :func:`refine` uses both.

    Parameters
    ----------
    nodes : sequence of (level, lo, hi)
        The shared diagram (see the module docstring).
    roots : sequence of int
        Each state's root reference.
    block : list of int
        The initial partition (block number of each state).

    Returns
    -------
    list of int
        The block number of each state (numbers are arbitrary).

    Examples
    --------
    A chain: states 0 and 1 move on ``a`` (and stay on ``!a``), state 2 (accepting) stays.

    >>> nodes = [(0, ~0, ~1), (0, ~1, ~2)]
    >>> len(set(refine_hopcroft(nodes, [0, 1, ~2], [0, 0, 1])))
    3
    """
    S = len(roots)
    pred: list[list[int]] = [[] for _ in range(S)]
    for q in range(S):
        for t in _leaf_states(nodes, roots[q]):
            pred[t].append(q)
    blk = list(block)
    sets: dict[int, set[int]] = {}
    for q, b in enumerate(blk):
        sets.setdefault(b, set()).add(q)
    next_id = max(blk, default=-1) + 1
    by_size = sorted(sets, key=lambda b: len(sets[b]))
    work = by_size[:-1]
    queued = set(work)
    uniq: dict[tuple[int, int, int], int] = {}
    out: list[tuple[int, int, int]] = []
    false, true = ~0, ~1
    while work:
        C = work.pop()
        queued.discard(C)
        inside = frozenset(sets[C])
        memo: dict[int, int] = {}

        def guard(r: int) -> int:
            if r < 0:
                return true if ~r in inside else false
            hit = memo.get(r)
            if hit is None:
                level, lo, hi = nodes[r]
                hit = memo[r] = intern_node(level, guard(lo), guard(hi), uniq, out)
            return hit

        touched: dict[int, dict[int, list[int]]] = {}
        seen: set[int] = set()
        for c in inside:
            for q in pred[c]:
                if q not in seen:
                    seen.add(q)
                    key = guard(roots[q])
                    if key != false:
                        touched.setdefault(blk[q], {}).setdefault(key, []).append(q)
        for B, groups in touched.items():
            pieces = list(groups.values())
            rest = len(sets[B]) - sum(len(g) for g in pieces)
            if rest == 0 and len(pieces) == 1:
                continue
            if rest == 0:  # the largest group keeps the block's number
                pieces.sort(key=len, reverse=True)
                pieces = pieces[1:]
            new_ids = []
            for grp in pieces:
                nb, next_id = next_id, next_id + 1
                sets[nb] = set(grp)
                sets[B].difference_update(grp)
                for q in grp:
                    blk[q] = nb
                new_ids.append(nb)
            if B in queued:
                work.extend(new_ids)
                queued.update(new_ids)
            else:
                alls = [B, *new_ids]
                largest = max(alls, key=lambda b: len(sets[b]))
                for b in alls:
                    if b != largest:
                        work.append(b)
                        queued.add(b)
    return blk


#: Moore rounds :func:`refine` runs before it hands a large automaton (more than
#: :data:`HOPCROFT_STATES` states) that still splits to :func:`refine_hopcroft`
MOORE_ROUNDS = 32
#: automata with more states than this go on with Hopcroft's refinement after MOORE_ROUNDS
HOPCROFT_STATES = 2000


def refine(nodes, roots, block: list[int]) -> list[int]:
    """The coarsest refinement of the partition ``block`` that is a congruence (the DFA's
    language equivalence, from an initial partition coarser than it).

    Moore's rounds (:func:`refine_moore`) cost the shared diagram once per round and end in a
    few rounds on the automata of formulas (a coverage DFA of 1,024 states in 3); but a long
    chain of distinctions takes a round per link (a 10,000-state chain read from HOA: 10,000
    rounds, 63 s).  So after :data:`MOORE_ROUNDS` rounds an automaton of more than
    :data:`HOPCROFT_STATES` states that still splits goes on with :func:`refine_hopcroft`
    (per edge, O(log n) times), from the partition reached (the 10,000-state chain: 1.5 s).

    Examples
    --------
    >>> nodes = [(0, ~0, ~1), (0, ~1, ~2)]  # 0 -a-> 1 -a-> 2 (accepting); !a stays
    >>> len(set(refine(nodes, [0, 1, ~2], [0, 0, 1])))
    3
    """
    limit = MOORE_ROUNDS if len(roots) > HOPCROFT_STATES else None
    block, done = _moore(nodes, roots, block, limit)
    return block if done else refine_hopcroft(nodes, roots, block)


def _leaf_states(nodes, root: int) -> list[int]:
    """The leaf states of the diagram at ``root`` (each once), without recursion."""
    if root < 0:
        return [~root]
    found: dict[int, None] = {}
    seen = {root}
    stack = [root]
    while stack:
        r = stack.pop()
        _, lo, hi = nodes[r]
        for c in (lo, hi):
            if c < 0:
                found[~c] = None
            elif c not in seen:
                seen.add(c)
                stack.append(c)
    return list(found)


def refine_moore(nodes, roots, block: list[int]) -> list[int]:
    """Moore refinement (exact) from an initial partition coarser than language equivalence:
    rounds of re-keying every state of every block with more than one state (the reference
    :func:`refine_hopcroft` is tested against)."""
    return _moore(nodes, roots, block, None)[0]


def _moore(nodes, roots, block: list[int], limit: int | None) -> tuple[list[int], bool]:
    """At most ``limit`` rounds of Moore's refinement (None: until stable); (block, stable)."""
    S = len(roots)
    rounds = 0
    while True:
        if limit is not None and rounds >= limit:
            return block, False
        rounds += 1
        members: dict[int, list[int]] = {}
        for q in range(S):
            members.setdefault(block[q], []).append(q)
        big = [qs for qs in members.values() if len(qs) > 1]
        if not big:
            return block, True
        sig = _by_blocks(nodes, block, [])
        next_id = max(block) + 1
        new_block = list(block)
        changed = False
        for qs in big:
            groups: dict[int, list[int]] = {}
            for q in qs:
                groups.setdefault(sig(roots[q]), []).append(q)
            if len(groups) > 1:
                changed = True
                for k, grp in enumerate(groups.values()):
                    if k == 0:
                        continue
                    for q in grp:
                        new_block[q] = next_id
                    next_id += 1
        if not changed:
            return block, True
        block = new_block


def intern_node(level: int, lo: int, hi: int, unique: dict[tuple[int, int, int], int],
                nodes: list[tuple[int, int, int]]) -> int:
    """The reduced, hash-consed node ``(level, lo, hi)`` of a diagram kept as the list
    ``nodes`` with its table ``unique``: ``lo`` itself when both children are equal.

    Examples
    --------
    >>> unique, nodes = {}, []
    >>> intern_node(0, ~0, ~1, unique, nodes), intern_node(0, ~0, ~1, unique, nodes)
    (0, 0)
    >>> intern_node(1, 0, 0, unique, nodes), nodes
    (0, [(0, -1, -2)])
    """
    if lo == hi:
        return lo
    key = (level, lo, hi)
    found = unique.get(key)
    if found is None:
        found = unique[key] = len(nodes)
        nodes.append(key)
    return found


def _by_blocks(nodes, block: list[int], out: list[tuple[int, int, int]]):
    """``sig(r)``: the diagram ``r`` with each leaf state ``q`` replaced by the leaf
    ``~block[q]``, reduced and hash-consed into ``out`` (nodes ``(level, lo, hi)``), so
    that two states have equal signatures exactly when their successors by letter fall
    in the same blocks."""
    memo: dict[int, int] = {}
    uniq: dict[tuple[int, int, int], int] = {}

    def sig(r: int) -> int:
        if r < 0:
            return ~block[~r]
        hit = memo.get(r)
        if hit is not None:
            return hit
        level, lo, hi = nodes[r]
        res = intern_node(level, sig(lo), sig(hi), uniq, out)
        memo[r] = res
        return res

    return sig


def quotient(nodes, roots, block: list[int], acc: list[bool]):
    """Minimal automaton: BFS-numbered states, canonical shared diagram, accepting set."""
    rep: dict[int, int] = {}
    for q, bl in enumerate(block):
        rep.setdefault(bl, q)
    qnodes: list[tuple[int, int, int]] = []
    sig = _by_blocks(nodes, block, qnodes)
    # only the blocks reachable from the initial one (an HOA automaton may have states
    # that its initial state does not reach): their diagrams use no other block
    qroot: dict[int, int] = {}

    def root_of(bl: int) -> int:
        r = qroot.get(bl)
        if r is None:
            r = qroot[bl] = sig(roots[rep[bl]])
        return r

    # BFS numbering from the initial block; the successors of a block in the order of
    # their first appearance depth-first, low branch first (= by smallest letter)
    leaves_memo: dict[int, tuple[int, ...]] = {}

    def leaves(r: int) -> tuple[int, ...]:
        if r < 0:
            return (~r,)
        hit = leaves_memo.get(r)
        if hit is None:
            _, lo, hi = qnodes[r]
            a, c = leaves(lo), leaves(hi)
            hit = leaves_memo[r] = tuple(dict.fromkeys(a + c))
        return hit

    number = {block[0]: 0}
    order = [block[0]]
    i = 0
    while i < len(order):
        for bl in leaves(root_of(order[i])):
            if bl not in number:
                number[bl] = len(order)
                order.append(bl)
        i += 1

    def relabel(r: int) -> int:
        return ~number[~r] if r < 0 else r

    renamed = [(lv, relabel(lo), relabel(hi)) for lv, lo, hi in qnodes]
    new_roots = [relabel(qroot[bl]) for bl in order]
    nodes_c, roots_c = canonical_diagram(renamed, new_roots)
    accepting = frozenset(number[bl] for bl in order if acc[rep[bl]])
    return len(order), nodes_c, roots_c, accepting


def canonical_diagram(nodes, roots):
    """Renumber a reduced shared diagram canonically (post-order from the roots, low first).

    Two reduced diagrams of the same transition function over the same
    variable order become equal tuples.
    """
    new_index: dict[int, int] = {}
    out: list[tuple[int, int, int]] = []
    for root in roots:
        if root < 0 or root in new_index:
            continue
        stack = [(root, False)]
        while stack:
            r, done = stack.pop()
            if r < 0 or (r in new_index):
                continue
            level, lo, hi = nodes[r]
            if done:
                new_index[r] = len(out)
                out.append((level, lo if lo < 0 else new_index[lo], hi if hi < 0 else new_index[hi]))
            else:
                stack.append((r, True))
                stack.append((hi, False))
                stack.append((lo, False))
    new_roots = tuple(r if r < 0 else new_index[r] for r in roots)
    return tuple(out), new_roots
