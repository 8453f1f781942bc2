"""``parse_mln``: `.mln` text or file → :class:`~mlnplan.logic.MLN`.

The stages: Lark parses each file into statements (:mod:`~mlnplan.syntax.source`), includes are
read in (:mod:`~mlnplan.syntax.include`), bare atom lines are told apart as declarations or
formulas, the variable convention is chosen (:mod:`~mlnplan.syntax.conventions`), weights are
evaluated safely (:mod:`~mlnplan.syntax.weights`), and the formulas are checked against the
declarations (:mod:`~mlnplan.syntax.validate`).

Declarations versus formulas (pracmln's rule). A line that is a single atom with no weight and
no trailing ``.``, whose arguments are plain identifiers (optionally marked ``!``/``?``), is a
predicate declaration. Declaring a predicate again with the same arguments is harmless; with
other arguments it is a :class:`~mlnplan.errors.DuplicateDeclarationError`. So a unit clause
needs a weight (``0 Smokes(x)``) or a ``.``. Any other formula without a weight is a soft
formula of weight 0 (Alchemy reads such formulas as "weight to be learned").

Weights. A weight of ``inf`` makes the formula hard; ``-inf`` makes its negation hard
(``-inf P(x)`` is stored as the hard formula ``!(P(x))``). ``weight_text`` keeps the text.
A weight may use pracmln's weight variables (``$p = 0.6`` on a line of its own, ``log($p)``).

pracmln's constructs. A literal group ``a|b|c(?x)`` makes one formula per predicate of the
group (several groups: one per combination), each with the line's weight, ``#fixweight`` and
``#unique``; the layout keeps the line, so the printer writes it back while the copies keep
equal weights. ``#group`` / ``#group.`` lines are kept in the layout and have no effect (as in
pracmln 1.2.4). ``P(F) = p`` / ``R(F) = p`` are kept as :class:`~mlnplan.logic.ProbabilityConstraint`.
Each formula carries its :class:`~mlnplan.logic.Origin` (file and line) for messages.
"""

from __future__ import annotations

import math
from dataclasses import replace

from mlnplan.errors import DuplicateDeclarationError, MLNSyntaxError
from mlnplan.logic.formulas import Atom, Not
from mlnplan.logic.mln import (
    MLN, Argument, LayoutItem, Origin, Predicate, ProbabilityConstraint, WeightedFormula,
)
from mlnplan.syntax.conventions import detect, resolve
from mlnplan.syntax.diagnostics import located
from mlnplan.syntax.include import load_entries
from mlnplan.syntax.source import read_source
from mlnplan.syntax.statements import (
    MAX_GROUP_VARIANTS, RawTerm, Statement, count_variants, expand_groups, has_groups,
)
from mlnplan.syntax.validate import check_formula, check_groups, signature
from mlnplan.syntax.weights import evaluate_weight


def _is_candidate(stmt: Statement) -> bool:
    f = stmt.formula
    return (stmt.kind == "formula" and stmt.weight_text is None and not stmt.hard and isinstance(f, Atom)
            and all(isinstance(a, RawTerm) and a.kind == "name" and not a.template for a in f.args))


def _declared_predicate(stmt: Statement) -> Predicate:
    return Predicate(stmt.formula.predicate, tuple(Argument(a.text, a.marker) for a in stmt.formula.args))


def _classify(statements: list[Statement]) -> None:
    """Mark bare-atom lines that are declarations (``stmt.extra["declaration"]``)."""
    declared: dict[str, Predicate] = {}
    for stmt in statements:
        if stmt.kind != "formula":
            continue
        if not _is_candidate(stmt):
            for term in stmt.terms:
                if term.marker:
                    raise MLNSyntaxError(
                        f"'{term.text}{term.marker}': a '{term.marker}' after an argument belongs in a "
                        f"predicate declaration (a line with only the atom), not in a formula",
                        file=stmt.loc.file, line=term.line, column=term.column + len(term.text),
                        text=stmt.loc.text)
            continue
        pred = _declared_predicate(stmt)
        previous = declared.get(pred.name)
        if previous is not None and previous.arguments != pred.arguments:
            raise DuplicateDeclarationError(located(
                f"predicate {pred.name!r} is declared twice: {signature(previous)} and now "
                f"{signature(pred)} (a formula needs a weight or a trailing '.')", stmt.loc))
        stmt.extra["declaration"] = True
        declared[pred.name] = pred


def _weight(stmt: Statement, variables: dict[str, float]) -> float:
    col = stmt.weight_column
    return evaluate_weight(stmt.weight_text, file=stmt.loc.file, line=stmt.loc.line, column=col,
                           line_text=stmt.loc.text, variables=variables)


def _variables(statements: list[Statement]) -> tuple[dict[str, float], dict[str, str]]:
    """pracmln's weight variables (``$p = 0.6``): their values and their texts. A definition
    may use the variables defined before it; weights may use any."""
    values: dict[str, float] = {}
    texts: dict[str, str] = {}
    for stmt in statements:
        if stmt.kind != "variable":
            continue
        name, text = stmt.name, stmt.values[0]
        if not text:
            raise MLNSyntaxError(f"weight variable {name} has no value (write {name} = 0.5)",
                                 file=stmt.loc.file, line=stmt.loc.line, column=stmt.weight_column,
                                 text=stmt.loc.text)
        value = evaluate_weight(text, file=stmt.loc.file, line=stmt.loc.line, column=stmt.weight_column,
                                line_text=stmt.loc.text, variables=values)
        if name in texts and values[name] != value:
            raise DuplicateDeclarationError(located(
                f"weight variable {name} is defined twice: {texts[name]} and {text}", stmt.loc))
        values[name], texts[name] = value, text
    return values, texts


class _Builder:
    """Collects predicates, domains, formulas and the layout while walking the entries."""

    def __init__(self, convention: str, variables: dict[str, float]):
        self.convention = convention
        self.variables = variables
        self.predicates: dict[str, Predicate] = {}
        self.domains: dict[str, tuple[str, ...]] = {}
        self.formulas: list[WeightedFormula] = []
        self.formula_stmts: list[Statement] = []
        self.constraints: list[ProbabilityConstraint] = []
        self.constraint_stmts: list[Statement] = []
        self.layout: list[LayoutItem] = []
        self.pending: dict[str, Statement] = {}
        self.just_emitted = False  # the last entry was a statement with a layout item

    def _refuse_pending(self, stmt: Statement, allowed: tuple[str, ...]) -> None:
        for kind in self.pending:
            if kind not in allowed:
                target = "a predicate declaration" if kind == "fuzzy" else "a formula"
                raise MLNSyntaxError(
                    f"#{kind} must be followed by {target}, not by this line",
                    file=stmt.loc.file, line=stmt.loc.line, column=stmt.loc.column, text=stmt.loc.text)

    def domain(self, stmt: Statement) -> None:
        self._refuse_pending(stmt, ())
        values = tuple(dict.fromkeys(stmt.values))
        old = self.domains.get(stmt.name)
        if old is not None and old != values:
            raise DuplicateDeclarationError(located(
                f"domain {stmt.name!r} is declared twice with different constants: "
                f"{{{', '.join(old)}}} and {{{', '.join(values)}}}", stmt.loc))
        self.domains[stmt.name] = values
        self._item(LayoutItem("domain", ref=stmt.name))

    def declaration(self, stmt: Statement) -> None:
        self._refuse_pending(stmt, ("fuzzy",))
        pred = _declared_predicate(stmt)
        fuzzy = self.pending.pop("fuzzy", None) is not None
        if fuzzy and pred.block_positions:
            raise MLNSyntaxError(
                f"#fuzzy predicate {pred.name} cannot have '!' or '?' arguments (truth degrees are not "
                f"mutually exclusive values)", file=stmt.loc.file, line=stmt.loc.line,
                column=stmt.loc.column, text=stmt.loc.text)
        old = self.predicates.get(pred.name)
        self.predicates[pred.name] = replace(pred, fuzzy=fuzzy or (old is not None and old.fuzzy))
        self._item(LayoutItem("predicate", ref=pred.name))

    def directive(self, stmt: Statement) -> None:
        if stmt.kind == "fuzzy" or "fuzzy" in self.pending:
            self._refuse_pending(stmt, ())
        self.pending[stmt.kind] = stmt

    def group_directive(self, stmt: Statement) -> None:
        # pracmln 1.2.4 records #group / #group. and never uses them: kept for printing only
        text = "#group" if stmt.values == ("open",) else "#group."
        self._item(LayoutItem("directive", text=text))

    def variable(self, stmt: Statement) -> None:
        self._refuse_pending(stmt, ())
        self._item(LayoutItem("variable", ref=stmt.name))

    def constraint(self, stmt: Statement) -> None:
        self._refuse_pending(stmt, ())
        value = float(stmt.values[0])
        if not 0.0 <= value <= 1.0:
            raise MLNSyntaxError(f"probability {stmt.values[0]} is outside [0, 1]", file=stmt.loc.file,
                                 line=stmt.loc.line, column=stmt.weight_column, text=stmt.loc.text)
        if has_groups(stmt.formula):
            raise MLNSyntaxError("a probability constraint cannot contain a literal group (a|b(x))",
                                 file=stmt.loc.file, line=stmt.loc.line, column=stmt.loc.column,
                                 text=stmt.loc.text)
        formula = resolve(stmt.formula, self.convention, stmt=stmt)
        kind = "prior" if stmt.name == "P" else "posterior"
        self.constraints.append(ProbabilityConstraint(formula, value, kind,
                                                      origin=Origin(stmt.loc.file, stmt.loc.line)))
        self.constraint_stmts.append(stmt)
        self._item(LayoutItem("constraint", ref=len(self.constraints) - 1))

    def formula(self, stmt: Statement) -> None:
        self._refuse_pending(stmt, ("fixweight", "unique"))
        fixweight = self.pending.pop("fixweight", None) is not None
        unique_stmt = self.pending.pop("unique", None)
        unique = unique_stmt.values if unique_stmt is not None else ()
        written = resolve(stmt.formula, self.convention, stmt=stmt)
        hard = stmt.hard
        weight = None
        negate = False
        if stmt.weight_text is not None:
            weight = _weight(stmt, self.variables)
            if math.isinf(weight):
                hard, negate, weight = True, weight < 0, None
        elif not hard:
            weight = 0.0
        grouped = has_groups(written)
        if grouped:
            n = count_variants(written)
            if n > MAX_GROUP_VARIANTS:
                raise MLNSyntaxError(f"the literal groups of this formula make {n} formulas, more "
                                     f"than the limit of {MAX_GROUP_VARIANTS}", file=stmt.loc.file,
                                     line=stmt.loc.line, column=stmt.loc.column, text=stmt.loc.text)
        variants = expand_groups(written) if grouped else [written]
        first = len(self.formulas)
        origin = Origin(stmt.loc.file, stmt.loc.line)
        for formula in variants:
            wf = WeightedFormula(Not(formula) if negate else formula, weight=weight, hard=hard,
                                 fixweight=fixweight, weight_text=stmt.weight_text,
                                 unique=tuple(unique), origin=origin)
            self.formulas.append(wf)
            self.formula_stmts.append(stmt)
        if grouped:
            stored = tuple(wf.formula for wf in self.formulas[first:])
            self._item(LayoutItem("group", ref=(first, written, stored)))
        else:
            self._item(LayoutItem("formula", ref=first))

    def _item(self, item: LayoutItem) -> None:
        self.layout.append(item)
        self.just_emitted = True

    def comment(self, text: str, trailing: bool) -> None:
        ref = "trailing" if trailing and self.just_emitted else None
        self.layout.append(LayoutItem("comment", ref=ref, text=text))

    def finish(self) -> None:
        for kind, stmt in self.pending.items():
            target = "a predicate declaration" if kind == "fuzzy" else "a formula"
            raise MLNSyntaxError(f"#{kind} is not followed by {target}", file=stmt.loc.file,
                                 line=stmt.loc.line, column=stmt.loc.column, text=stmt.loc.text)


def parse_mln(source, *, grammar: str = "auto", allow_include_escape: bool = False) -> MLN:
    """Parse `.mln` text, or the file at a :class:`~pathlib.Path`, into an :class:`~mlnplan.logic.MLN`.

    Parameters
    ----------
    source : str or pathlib.Path
        The text itself, or the path of a file (then ``#include`` paths are relative to it and
        messages name it).
    grammar : {"auto", "alchemy", "prac"}
        The variable convention (see :mod:`mlnplan.syntax.conventions`).
    allow_include_escape : bool
        Allow ``#include`` of absolute paths and of paths outside the file's folder.

    Raises
    ------
    MLNSyntaxError, UnsafeExpressionError, IncludeError, VariableConventionError,
    UndeclaredPredicateError, ArityError, TypeClashError, DomainError, DuplicateDeclarationError

    Example
    -------
    >>> mln = parse_mln("Smokes(person)\\nCancer(person)\\n1.5 Smokes(x) => Cancer(x)\\n")
    >>> [p.name for p in mln.predicates], mln.formulas[0].weight
    (['Smokes', 'Cancer'], 1.5)
    >>> str(mln.formulas[0].formula)
    'Smokes(x) => Cancer(x)'
    """
    text, file, path = read_source(source)
    if path is None:
        entries = load_entries(text, file=file, path=path, allow_escape=allow_include_escape)
        return build_mln(entries, grammar=grammar, source=None)
    from mlnplan.syntax.parse_cache import parse_file

    # a file's parse is kept on disk when it was slow (mlnplan.syntax.parse_cache)
    return parse_file(path, text, file=file, grammar=grammar, allow_include_escape=allow_include_escape)


def build_mln(entries, *, grammar: str = "auto", source: str | None = None) -> MLN:
    """The :class:`~mlnplan.logic.MLN` of a file's layout entries (its includes read in, see
    :func:`mlnplan.syntax.include.load_entries`); ``source`` is recorded as ``MLN.source``."""
    statements = [e.stmt for e in entries if e.kind == "stmt"]
    _classify(statements)
    convention = detect(statements, grammar)
    values, texts = _variables(statements)
    builder = _Builder(convention, values)
    open_includes: list[list[int]] = []  # [layout index of the include item, entries left]
    for entry in entries:
        for frame in open_includes:
            frame[1] -= 1
        emitted_before = builder.just_emitted
        builder.just_emitted = False
        if entry.kind == "blank":
            builder.layout.append(LayoutItem("blank"))
        elif entry.kind == "comment":
            builder.just_emitted = emitted_before
            builder.comment(entry.text, entry.trailing)
            builder.just_emitted = False
        elif entry.kind == "include":
            builder.layout.append(LayoutItem("include", ref=0, text=entry.text))
            if entry.count:
                open_includes.append([len(builder.layout) - 1, entry.count + 1])
        else:
            stmt = entry.stmt
            if stmt.kind == "domain":
                builder.domain(stmt)
            elif stmt.kind in ("fuzzy", "fixweight", "unique"):
                builder.directive(stmt)
            elif stmt.kind == "group":
                builder.group_directive(stmt)
            elif stmt.kind == "variable":
                builder.variable(stmt)
            elif stmt.kind == "constraint":
                builder.constraint(stmt)
            elif stmt.extra.get("declaration"):
                builder.declaration(stmt)
            else:
                builder.formula(stmt)
        while open_includes and open_includes[-1][1] <= 1:
            index, _ = open_includes.pop()
            builder.layout[index] = LayoutItem("include", ref=len(builder.layout) - index - 1,
                                               text=builder.layout[index].text)
    builder.finish()
    checked_groups = set()
    for wf, stmt in zip(builder.formulas, builder.formula_stmts):
        if id(stmt) not in checked_groups and has_groups(stmt.formula):
            check_groups(stmt.formula, stmt, predicates=builder.predicates)
            checked_groups.add(id(stmt))
        check_formula(wf.formula, stmt, predicates=builder.predicates, domains=builder.domains)
    for c, stmt in zip(builder.constraints, builder.constraint_stmts):
        check_formula(c.formula, stmt, predicates=builder.predicates, domains=builder.domains)
    return MLN(
        predicates=tuple(builder.predicates.values()),
        formulas=tuple(builder.formulas),
        domains=tuple(builder.domains.items()),
        grammar=convention,
        layout=tuple(builder.layout),
        source=source,
        variables=tuple(texts.items()),
        constraints=tuple(builder.constraints),
    )


__all__ = ["parse_mln"]
