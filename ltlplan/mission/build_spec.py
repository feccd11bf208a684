"""The mission's specification: the formulas (parsed, classified, atoms checked, positions
mapped into the file) or a co-safe automaton given in HOA.

Examples
--------
>>> from ltlplan.logic.parser import parse
>>> [[to_text(g) for g in part] for part in split_conjuncts(parse("F a & G b & G F c"))]
[['F a'], ['G b'], ['G F c']]
"""

from __future__ import annotations

from pathlib import Path

from ..automata.automaton import Automaton
from ..errors import FormulaClassError, HOAError, LTLSyntaxError, MissionError
from ..logic.classes import is_cosafe, is_safe, require_cosafe, require_safe
from ..logic.parser import parse
from ..logic.printing import to_string
from ..logic.syntax import And, Atom, Not, TEMPORAL, TRUE, and_, iter_subformulas, or_
from .build_base import BuilderBase, closest, offset_of, one_line, strip_hint
from .model import Specification
from .yamlsafe import MAX_BYTES, child_path, read_text_file

__all__ = ["SpecBuilder", "split_conjuncts", "to_text", "split_text", "HOA_MAX_BYTES"]

#: largest HOA file a mission may name (``specification.cosafe_hoa``), in bytes
HOA_MAX_BYTES = 10 * MAX_BYTES


class SpecBuilder(BuilderBase):
    """``specification``."""

    # ------------------------------------------------------------------ specification
    def _formula(self, text: str, key: str, predicates: dict, part: str):
        try:
            f = parse(text)
        except LTLSyntaxError as exc:
            offset = offset_of(text, exc.line, exc.column)
            raise self.error(key, f"formula syntax error: {exc.reason}\n    {one_line(text)}\n    "
                                  f"{' ' * offset}{'^' * max(1, getattr(exc, 'length', 1))}",
                             hint=strip_hint(exc.hint), offset=offset) from None
        for sub in iter_subformulas(f):
            if isinstance(sub, Atom) and sub.name not in predicates:
                at = sub.span.start if sub.span is not None else None
                raise self.error(key, f"`{sub.name}` in the {part} formula is not a predicate",
                                 hint=closest(sub.name, predicates) or f"predicates: {', '.join(predicates)}",
                                 offset=at)
        return f

    def _specification(self, spec: dict, predicates: dict):
        def classify(f, text, key, require):
            try:
                require(f)
            except FormulaClassError as exc:
                offset = None
                if exc.column is not None:
                    offset = offset_of(text, exc.line or 1, exc.column)
                    span = getattr(exc.subformula, "span", None)
                    length = max(1, span.end - span.start) if span is not None else 1
                    caret = f"\n    {one_line(text)}\n    {' ' * offset}{'^' * length}"
                else:
                    caret = ""
                raise self.error(key, f"{exc}{caret}", offset=offset) from None

        given = [k for k in ("cosafe", "formula", "cosafe_hoa") if spec.get(k) is not None]
        if not given:
            raise self.error("specification", "missing key `cosafe` in `specification` (a "
                                              "co-safe formula; or `formula`, which is split "
                                              "into its co-safe and safe conjuncts)")
        if len(given) > 1:
            raise self.error(f"specification.{given[1]}",
                             f"give one of `cosafe` (with an optional `safe`), `formula` and "
                             f"`cosafe_hoa`, not {' and '.join(f'`{g}`' for g in given)}")
        automaton, hoa_path = None, None
        if spec.get("cosafe_hoa") is not None:
            automaton, cosafe, cosafe_text = self._cosafe_hoa(spec["cosafe_hoa"], predicates)
            hoa_path = str(self._hoa_file(spec["cosafe_hoa"]))
            safe_text = spec["safe"]
            safe = None
            if safe_text is not None:
                safe = self._formula(safe_text, "specification.safe", predicates, "safe")
                classify(safe, safe_text, "specification.safe", require_safe)
        elif spec.get("formula") is not None:
            if spec["safe"] is not None:
                raise self.error("specification.safe", "`safe` goes with `cosafe`; with "
                                                       "`formula` the safe conjuncts are found "
                                                       "in the formula")
            text = spec["formula"]
            whole = self._formula(text, "specification.formula", predicates, "mission")
            cos_parts, safe_parts, other = split_conjuncts(whole)
            if other:
                bad = other[0]
                offset = bad.span.start if bad.span is not None else None
                raise self.error("specification.formula",
                                 f"the conjunct `{to_text(bad)}` is neither co-safe nor safe, so "
                                 f"the formula cannot be split: {split_text(cos_parts, safe_parts, other)}",
                                 offset=offset,
                                 hint="every top-level `&` operand must be co-safe (X, F, U, "
                                      "M after pushing negations in) or safe (X, G, R, W)")

            cosafe = and_(*cos_parts) if cos_parts else TRUE
            safe = and_(*safe_parts) if safe_parts else None
            cosafe_text = to_text(cosafe)
            safe_text = to_text(safe) if safe is not None else None
        else:
            cosafe_text = spec["cosafe"]
            cosafe = self._formula(cosafe_text, "specification.cosafe", predicates, "co-safe")
            try:
                classify(cosafe, cosafe_text, "specification.cosafe", require_cosafe)
            except MissionError as exc:
                cos_parts, safe_parts, other = split_conjuncts(cosafe)
                if safe_parts and not other and spec["safe"] is None:
                    split = split_text(cos_parts, safe_parts, other)
                    raise MissionError(exc.reason, path=exc.path, key=exc.key, line=exc.line,
                                       column=exc.column,
                                       hint=f"the formula splits into {split}; write "
                                            f"them as `cosafe:` and `safe:`, or give the whole "
                                            f"formula as `specification: {{formula: ...}}`") from None
                raise
            safe_text = spec["safe"]
            safe = None
            if safe_text is not None:
                safe = self._formula(safe_text, "specification.safe", predicates, "safe")
                classify(safe, safe_text, "specification.safe", require_safe)
        if spec["exclusive"] is None:
            tracks = [k for k, p in predicates.items() if p.kind == "track"]
            exclusive: tuple[frozenset[str], ...] = (frozenset(tracks),) if len(tracks) >= 2 else ()
        else:
            groups = []
            for i, group in enumerate(spec["exclusive"]):
                gk = child_path("specification.exclusive", i)
                for j, p in enumerate(group):
                    if p not in predicates:
                        raise self.error(child_path(gk, j), f"`{p}` is not a predicate",
                                         hint=closest(p, predicates))
                if len(set(group)) != len(group):
                    raise self.error(gk, "a predicate is listed twice in this group")
                groups.append(frozenset(group))
            exclusive = tuple(groups)
        constraints = []
        for i, text in enumerate(spec["constraints"]):
            ck = child_path("specification.constraints", i)
            f = self._formula(text, ck, predicates, "constraint")

            for sub in iter_subformulas(f):
                if isinstance(sub, TEMPORAL):
                    offset = sub.span.start if sub.span is not None else None
                    raise self.error(ck, f"constraints are propositional: `{sub.symbol}` is a temporal operator",
                                     offset=offset)
            constraints.append(f)
        return Specification(cosafe=cosafe, safe=safe, cosafe_text=cosafe_text, safe_text=safe_text,
                             exclusive=exclusive, constraints=tuple(constraints),
                             cosafe_automaton=automaton, cosafe_hoa_path=hoa_path)

    def _hoa_file(self, name: str):
        """The path of ``specification.cosafe_hoa`` (relative to the mission file's folder)."""
        base = Path(self.doc.path).parent if self.doc.path else Path.cwd()
        return Path(name) if Path(name).is_absolute() else base / name

    def _cosafe_hoa(self, name: str, predicates: dict):
        """(automaton, stand-in formula over its atoms, text) of ``specification.cosafe_hoa``."""
        key = "specification.cosafe_hoa"
        path = self._hoa_file(name)
        try:
            text = read_text_file(path, max_bytes=HOA_MAX_BYTES, what="HOA file")
        except MissionError as exc:
            raise self.error(key, f"{path}: {exc.reason}",
                             hint=exc.hint or "the path is relative to the mission file") from None
        try:
            automaton = Automaton.from_hoa(text)
        except HOAError as exc:
            raise self.error(key, f"{path}: {exc}") from None
        unknown = [a for a in automaton.atoms if a not in predicates]
        if unknown:
            raise self.error(key, f"the HOA automaton's atomic proposition(s) "
                                  f"{', '.join(unknown)} are not predicates of the mission",
                             hint=closest(unknown[0], predicates)
                             or f"predicates: {', '.join(predicates)}")
        # the planner's letter analyses read the atoms from the formula: a tautology over them
        stand_in = and_(*[or_(Atom(a), Not(Atom(a))) for a in automaton.atoms]) \
            if automaton.atoms else TRUE
        text_shown = f"HOA {name} ({automaton.num_states} states)"
        return automaton, stand_in, text_shown


def split_conjuncts(f):
    """The top-level conjuncts of ``f`` as (co-safe, safe, neither) lists.

    A conjunct that is both (propositional, or only ``X``) counts as co-safe.

    Examples
    --------
    >>> from ltlplan.logic.parser import parse
    >>> cos, safe, other = split_conjuncts(parse("F(a & F b) & G !obs & p"))
    >>> [to_text(g) for g in cos], [to_text(g) for g in safe], other
    (['F (a & (F b))', 'p'], ['G !obs'], [])
    """
    parts = list(f.operands) if isinstance(f, And) else [f]
    cos, safe, other = [], [], []
    for g in parts:
        if is_cosafe(g):
            cos.append(g)
        elif is_safe(g):
            safe.append(g)
        else:
            other.append(g)
    return cos, safe, other


def to_text(f) -> str:
    return to_string(f)


def split_text(cos, safe, other) -> str:
    def join(parts):
        return " & ".join(f"({to_text(g)})" if len(parts) > 1 else to_text(g) for g in parts)

    out = [f"co-safe `{join(cos)}`" if cos else "no co-safe conjunct",
           f"safe `{join(safe)}`" if safe else "no safe conjunct"]
    if other:
        out.append(f"neither `{join(other)}`")
    return ", ".join(out)
