"""Minimisation of a DFA given as a shared multi-terminal decision diagram.

A diagram is a list of internal nodes ``(level, lo, hi)``; a reference ``r >= 0`` is a
node, ``r < 0`` the leaf state ``~r``; each state has a root reference.  Used by
:func:`ltlplan.translate` and :meth:`ltlplan.Automaton.from_hoa`; imports nothing of
the package but nothing of :mod:`.automaton` either, so both can use it.
"""

from __future__ import annotations

import re

__all__ = ["refine", "quotient", "canonical_diagram", "natural_key", "intern_node"]


def natural_key(name: str) -> tuple:
    """Sort key putting ``p2`` before ``p10`` (the variable order of the diagrams)."""
    return tuple((0, int(part), "") if part.isdigit() else (1, 0, part)
                 for part in re.split(r"(\d+)", name) if part != "") + ((2, 0, name),)


def refine(nodes, roots, block: list[int]) -> list[int]:
    """Moore refinement (exact) from an initial partition coarser than language equivalence."""
    S = len(roots)
    while True:
        members: dict[int, list[int]] = {}
        for q in range(S):
            members.setdefault(block[q], []).append(q)
        big = [qs for qs in members.values() if len(qs) > 1]
        if not big:
            return block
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
            return block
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
