"""``mlnplan query`` and ``mlnplan check``: the engine on the command line.

``mlnplan query MODEL.mln [--db EVIDENCE.db] -q Smokes,Cancer [--method NAME] [--json]``
prints a table of marginals (or the MAP world); ``--json`` prints one line of JSON, the same shape
for one database and for several: ``{"databases": [{"marginals": {"Smokes(Ann)": 0.4368, ...},
"diagnostics": {"method": "exact", "ground_atoms": 8, ...}}, ...]}`` (``"map"`` instead of
``"marginals"`` for MAP methods; :func:`result_json`).
``mlnplan check MODEL.mln [--db EVIDENCE.db] [-q ...]`` validates the files and prints counts;
it grounds exactly as ``query`` does with the same options and ``-q`` (query predicates are
open-world), so its "ground factors" is the count ``query`` reports (for several databases:
the largest).
(``mlnplan learn`` lives in :mod:`mlnplan.cli.learn`.)
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mlnplan.cli.options import add_input_limit


def register(subparsers) -> None:
    """Add the ``query`` and ``check`` sub-commands."""
    q = subparsers.add_parser(
        "query", help="marginal probabilities or the MAP world of query atoms",
        description="Ground MODEL with the evidence and answer queries: predicate names "
                    "(every grounding), ground atoms such as Friends(Bob,Ann), or ground "
                    "formulas such as 'Smokes(Ann) ^ Cancer(Ann)'.")
    _model_arguments(q)
    q.add_argument("-q", "--queries", action="append", default=[], metavar="Q[,Q...]",
                   help="comma-separated queries (repeatable); default: every unknown atom")
    q.add_argument("--method", default=None,
                   help="inference method: exact (default), map (MaxWalkSAT), exact-map, wcsp "
                        "(exact MAP by toulbar2, the wcsp extra), mcsat, gibbs, lifted (exact, "
                        "on the first-order model); each takes only its own options below")
    q.add_argument("--json", action="store_true", help="print JSON instead of a table")
    _method_arguments(q)
    q.add_argument("--no-context", action="store_true",
                   help="ground the full network, not only the part connected to the queries "
                        "(the answers are the same; the default grounds less)")
    q.set_defaults(run=run_query)

    c = subparsers.add_parser("check", help="validate a model (and evidence) and print counts",
                              description="Parse MODEL (and EVIDENCE), ground it and print the "
                                          "numbers of predicates, formulas, ground atoms and "
                                          "ground factors. The grounding is the one `mlnplan "
                                          "query` does with the same options and -q, so the "
                                          "counts are those query reports.")
    _model_arguments(c)
    c.add_argument("-q", "--queries", action="append", default=[], metavar="Q[,Q...]",
                   help="ground as `mlnplan query` with these queries would (query predicates "
                        "are open-world), so the counts match what query reports")
    c.add_argument("--no-context", action="store_true",
                   help="count the full network, not only the part connected to the queries "
                        "(as query --no-context)")
    c.add_argument("--json", action="store_true", help="print JSON instead of text")
    c.set_defaults(run=run_check)


# flag -> (option name, type, help); a flag the chosen method does not take is an error
# (mlnplan.inference.options: every method declares its options)
_METHOD_FLAGS = {
    "--seed": ("seed", "non_negative", "random seed of the sampling/search methods (default 0, "
                                       "so a run repeats exactly)"),
    "--max-worlds": ("max_worlds", "positive", "exact, exact-map: limit of enumeration (worlds "
                                               "in the largest component; default 2**22)"),
    "--max-flips": ("max_flips", "positive", "map: MaxWalkSAT flips per restart (default 20 x "
                                             "unknown atoms, between 200 and 100000)"),
    "--restarts": ("restarts", "positive", "map: MaxWalkSAT restarts (default 5)"),
    "--noise": ("noise", "probability", "map: probability of a random move (default 0.5)"),
    "--samples": ("samples", "positive", "samplers: samples kept per chain (default 250)"),
    "--burn-in": ("burn_in", "non_negative", "samplers: steps discarded at the start of each "
                                             "chain (default 100)"),
    "--chains": ("chains", "positive", "samplers: independent chains (their spread is the "
                                       "convergence diagnostic; default 16)"),
    "--thin": ("thin", "positive", "samplers: keep every N-th step (default 1)"),
    "--time-limit": ("time_limit", "seconds", "samplers: stop after this many seconds with the "
                                              "samples so far; wcsp: seconds of search per "
                                              "component"),
    "--max-terms": ("max_terms", "positive", "lifted: largest array of cell-count vectors "
                                             "summed (default 2**24)"),
}


def _method_arguments(q: argparse.ArgumentParser) -> None:
    types = {"positive": _positive, "non_negative": _non_negative, "seconds": _seconds,
             "probability": _probability}
    for flag, (dest, kind, text) in _METHOD_FLAGS.items():
        metavar = {"seconds": "S", "probability": "P"}.get(kind, "N")
        q.add_argument(flag, dest=dest, type=types[kind], default=None, metavar=metavar,
                       help=text)


def _method_options(args, spec) -> dict:
    """The method options given on the command line, checked against ``spec``'s declaration;
    the seed defaults to 0 and a progress bar is shown when stderr is a terminal."""
    from mlnplan.errors import InvalidOptionError

    given = {dest: getattr(args, dest) for dest, _, _ in _METHOD_FLAGS.values()
             if getattr(args, dest, None) is not None}
    refused = [flag for flag, (dest, _, _) in _METHOD_FLAGS.items()
               if dest in given and not spec.takes(dest)]
    if refused:
        takes = [flag for flag, (dest, _, _) in _METHOD_FLAGS.items() if spec.takes(dest)]
        raise InvalidOptionError(
            f"method {spec.name} does not take {', '.join(refused)}; its options: "
            f"{', '.join(takes) if takes else 'none'}")
    if spec.takes("seed") and "seed" not in given:
        given["seed"] = 0
    if spec.takes("progress"):
        given["progress"] = sys.stderr.isatty()
    return given


def _model_arguments(p: argparse.ArgumentParser) -> None:
    add_input_limit(p)
    p.add_argument("model", type=Path, metavar="MODEL",
                   help="a .mln file, or a pracmln project (.pracmln): then its query.conf gives "
                        "the model, evidence, queries, logic, grammar, world and method the "
                        "flags do not set")
    p.add_argument("--db", type=Path, default=None, metavar="EVIDENCE.db",
                   help="evidence (several databases separated by '---' are answered in turn; "
                        "with a project, a file or the name of one of its dbs/)")
    p.add_argument("--allow-include-escape", action="store_true",
                   help="allow #include of absolute paths and of files outside the model's folder")
    world = p.add_mutually_exclusive_group()
    world.add_argument("--ow-all", action="store_true",
                       help="pracmln's default: every atom the evidence does not mention is "
                            "unknown")
    world.add_argument("--cw-all", action="store_true",
                       help="close every predicate that is not queried")
    p.add_argument("--cw", default="", metavar="PRED[,PRED...]",
                   help="close these predicates (overrides --ow-all)")
    p.add_argument("--ow", default="", metavar="PRED[,PRED...]",
                   help="open these predicates (overrides --cw-all)")
    p.add_argument("--logic", choices=("fol", "fuzzy"), default=None,
                   help="fol (default) or fuzzy (pracmln's FuzzyLogic: truth degrees in [0, 1])")
    p.add_argument("--grammar", choices=("auto", "alchemy", "prac"), default=None,
                   help="variable convention: alchemy (lower-case variables), prac (?x), or "
                        "auto-detect (default)")
    p.add_argument("--semantics", choices=("pracmln", "alchemy"), default="pracmln",
                   help="soft formulas: pracmln keeps a formula whole (default); alchemy splits "
                        "it into clauses and divides its weight")
    p.add_argument("--max-atoms", type=_positive, default=None, metavar="N",
                   help="refuse to ground more than N ground atoms (default 16777216 = 2**24)")
    p.add_argument("--max-groundings", type=_positive, default=None, metavar="N",
                   help="refuse a formula with more than N candidate groundings, or a network "
                        "with more than N ground factors (default 16777216 = 2**24)")
    p.add_argument("--max-templates", type=_positive, default=None, metavar="N",
                   help="refuse a formula whose +x variables, or one of whose EXIST/FORALL, make "
                        "more than N copies of it (default 131072 = 2**17)")


def _integer(text: str, least: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, not {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"expected {what}, not {text!r}")
    return value


def _positive(text: str) -> int:
    return _integer(text, 1, "a positive integer")


def _non_negative(text: str) -> int:
    return _integer(text, 0, "a non-negative integer")


def _number(text: str, what: str, ok) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, not {text!r}") from None
    if not ok(value):
        raise argparse.ArgumentTypeError(f"expected {what}, not {text!r}")
    return value


def _seconds(text: str) -> float:
    return _number(text, "a positive number of seconds", lambda v: 0 < v < float("inf"))


def _probability(text: str) -> float:
    return _number(text, "a probability between 0 and 1", lambda v: 0.0 <= v <= 1.0)


def _names(text: str) -> tuple[str, ...]:
    return tuple(n.strip() for n in text.split(",") if n.strip())


def _settle(args) -> None:
    """Fill in what the flags leave open: from a pracmln project's ``query.conf`` when MODEL is
    one (:mod:`mlnplan.syntax.project`; a note on stderr says what was taken), else the
    defaults (grammar auto, logic fol, method exact)."""
    args.project = args.project_db = None
    if str(args.model).endswith(".pracmln"):
        from mlnplan.syntax.project import read_project

        args.project = read_project(args.model)
        s = args.project.query_settings()
        taken = [f"model mlns/{s.mln}"]
        if args.db is None and s.db:
            args.project_db = s.db
            taken.append(f"evidence dbs/{s.db}")
        if not args.queries and s.queries:
            args.queries = list(s.queries)
            taken.append(f"queries {','.join(s.queries)}")
        if args.grammar is None:
            args.grammar = s.grammar
            taken.append(f"grammar {s.grammar}")
        if args.logic is None:
            args.logic = s.logic
            taken.append(f"logic {s.logic}")
        if not (args.ow_all or args.cw_all):
            args.cw_all, args.ow_all = s.closed_world, not s.closed_world
            taken.append("closed world (cw)" if s.closed_world else "open world")
        if not args.cw and s.closed:
            args.cw = ",".join(s.closed)
            args.cw_from_project = True
            taken.append(f"closed {args.cw}")
        if getattr(args, "method", "") is None and s.method:
            args.method = s.method
            taken.append(f"method {s.method} (pracmln's {s.pracmln_method})")
        print(f"note: {args.model}: from query.conf: {', '.join(taken)}", file=sys.stderr)
        for note in s.notes:
            print(f"note: {args.model}: {note}", file=sys.stderr)
    args.grammar = args.grammar or "auto"
    args.logic = args.logic or "fol"
    if hasattr(args, "method"):
        args.method = args.method or "exact"


def _load(args):
    from mlnplan.api import load_db, load_mln
    from mlnplan.logic import Database

    if args.project is not None:
        return _load_project(args)
    mln = load_mln(args.model, grammar=args.grammar, allow_include_escape=args.allow_include_escape)
    dbs = load_db(args.db, mln) if args.db is not None else [Database()]
    return mln, dbs or [Database()]


def _load_project(args):
    from mlnplan.api import load_db
    from mlnplan.errors import MLNError
    from mlnplan.logic import Database
    from mlnplan.syntax.project import load_project_db, load_project_mln

    project, s = args.project, args.project.query_settings()
    mln = load_project_mln(project, grammar=args.grammar, extension=s.emln,
                           allow_include_escape=args.allow_include_escape)
    db = args.db
    if db is None:
        dbs = load_project_db(project, args.project_db, mln,
                              ignore_unknown_predicates=s.ignore_unknown_predicates) \
            if args.project_db else [Database()]
    elif db.is_file():
        dbs = load_db(db, mln, ignore_unknown_predicates=s.ignore_unknown_predicates)
    elif str(db) in project.names("dbs"):
        dbs = load_project_db(project, str(db), mln, ignore_unknown_predicates=s.ignore_unknown_predicates)
    else:
        raise MLNError(f"--db {db}: neither a file nor one of the project's dbs/ "
                       f"({', '.join(project.names('dbs')) or 'none'})")
    return mln, dbs or [Database()]


def _open_queried_project_predicates(args, mln, queries) -> None:
    """A project's ``cw_preds`` may name a queried predicate; pracmln then answers 0 for every
    atom of it the evidence does not mention. Closing a queried predicate by hand is an error
    (``--cw``); from a project it is left open with a note, so the project's queries mean
    something."""
    if not getattr(args, "cw_from_project", False):
        return
    from mlnplan.grounding.queries import parse_query

    queried = {q.predicate for q in (parse_query(text, mln) for text in queries)
               if q.predicate is not None}
    closed = _names(args.cw)
    kept = [n for n in closed if n not in queried]
    if len(kept) < len(closed):
        opened = ", ".join(n for n in closed if n in queried)
        print(f"note: {args.model}: query.conf closes the queried {opened}; left open "
              f"(pracmln would answer 0 for each of its atoms the evidence does not give)",
              file=sys.stderr)
        args.cw = ",".join(kept)


def _world_options(args) -> dict:
    closed_world = None
    if args.ow_all:
        closed_world = False
    elif args.cw_all:
        closed_world = True
    return {"closed_world": closed_world, "closed": _names(args.cw),
            "open_world": _names(args.ow), "logic": args.logic, "semantics": args.semantics,
            "max_atoms": args.max_atoms, "max_groundings": args.max_groundings,
            "max_templates": args.max_templates}


def run_query(args) -> int:
    from mlnplan.inference import get_method, query

    _settle(args)
    spec = get_method(args.method)
    options = _method_options(args, spec)
    mln, dbs = _load(args)
    queries = _queries(args)
    _open_queried_project_predicates(args, mln, queries)
    _print_hints(mln, dbs, queries)
    results = []
    for db in dbs:
        results.append(query(mln, db, queries=queries, method=args.method,
                             context=not args.no_context, **_world_options(args), **options))
        _note_mixing(results[-1])
    if args.json:
        return _emit([json.dumps({"databases": [result_json(r) for r in results]})])
    lines = []
    for k, r in enumerate(results):
        if len(results) > 1:
            lines.append(f"# database {k + 1}")
        lines.extend(_table(r))
    return _emit(lines)


def result_json(r) -> dict:
    """One database's answer as JSON-ready data: ``{"marginals" | "map": {...}, "diagnostics":
    {...}}``; the diagnostics hold the method, the network's size, the timings and whatever the
    method reports in ``Result.diagnostics`` (numpy values as plain numbers, a value that is not
    finite as ``null``, so the output is always valid JSON).

    Example
    -------
    >>> from mlnplan.inference import Result
    >>> result_json(Result(method="exact", marginals={"P(A)": 0.5}, diagnostics={"log_z": 1.0}))
    {'marginals': {'P(A)': 0.5}, 'diagnostics': {'method': 'exact', 'ground_atoms': 0, \
'ground_factors': 0, 'grounding_seconds': 0.0, 'inference_seconds': 0.0, 'log_z': 1.0}}
    """
    out = _jsonable(r.as_dict())
    out["diagnostics"] = {"method": r.method, "ground_atoms": int(r.n_ground_atoms),
                          "ground_factors": int(r.n_ground_factors),
                          "grounding_seconds": round(float(r.grounding_seconds), 6),
                          "inference_seconds": round(float(r.seconds), 6),
                          **_jsonable(dict(r.diagnostics))}
    return out


def _jsonable(value):
    """``value`` with numpy scalars and arrays as Python numbers and lists, tuples as lists,
    non-finite floats as ``None`` and anything else that JSON cannot hold as its text."""
    import math

    import numpy as np

    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if value is None or isinstance(value, (bool, int, str)):
        return value
    return str(value)


def _note_mixing(r) -> None:
    """A note on stderr when a sampler's chains did not mix (``diagnostics["mixed"]``)."""
    d = r.diagnostics
    if d.get("mixed") is False:
        rhat = d.get("max_rhat")
        print(f"note: {r.method} did not mix: split-R-hat "
              f"{'inf' if rhat is None else f'{rhat:.3g}'} for {d.get('worst')}, chains "
              f"differ by up to {d.get('max_spread', 0):.3g}; the answers are unreliable (more "
              "--samples or --chains, or another --method)", file=sys.stderr)


def _print_hints(mln, dbs, queries) -> None:
    """Notes on stderr for queries that ground nothing or invent constants
    (:mod:`mlnplan.grounding.hints`); each note once over the databases."""
    from mlnplan.grounding.hints import query_hints

    notes = dict.fromkeys(n for db in dbs for n in query_hints(mln, db, queries=queries))
    for note in notes:
        print(f"note: {note}", file=sys.stderr)


def _emit(lines) -> int:
    """Write ``lines`` to stdout (a reader that went away, ``| head``, is handled once for every
    command by :func:`mlnplan.cli.main`: quiet, status 141)."""
    sys.stdout.write("".join(line + "\n" for line in lines))
    return 0


def _table(r) -> list[str]:
    rows = r.map if r.map is not None else r.marginals
    head = "value" if r.map is not None else "P"
    width = max([len(str(k)) for k in rows] + [4])
    lines = [f"{'query':<{width}}  {head}"]
    for key, v in rows.items():
        val = str(int(round(v))) if r.map is not None else f"{v:.6f}"
        lines.append(f"{str(key):<{width}}  {val}")
    extra = ", ".join(_diagnostic(k, v) for k, v in r.diagnostics.items())
    lines.append(f"-- {r.method}: {r.n_ground_atoms} ground atoms, {r.n_ground_factors} ground "
                 f"factors, grounding {r.grounding_seconds:.3f} s, inference {r.seconds:.3f} s"
                 + (f", {extra}" if extra else ""))
    return lines


def _diagnostic(key, value) -> str:
    if isinstance(value, float):
        return f"{key} {value:.6g}"
    if isinstance(value, dict):  # e.g. context: (atoms 12, factors 30, ...)
        return f"{key} (" + ", ".join(_diagnostic(k, v) for k, v in value.items()) + ")"
    return f"{key} {value}"


def _queries(args) -> tuple[str, ...]:
    from mlnplan.grounding.queries import split_queries

    return tuple(q for text in args.queries for q in split_queries(text))


def run_check(args) -> int:
    from mlnplan.grounding import ground

    _settle(args)
    mln, dbs = _load(args)
    queries = _queries(args)
    _print_hints(mln, dbs, queries)
    report = {
        "predicates": len(mln.predicates),
        "formulas": len(mln.formulas),
        "hard formulas": sum(1 for f in mln.formulas if f.hard),
        "databases": len(dbs) if args.db is not None or args.project_db else 0,
        "evidence atoms": sum(len(db) for db in dbs),
    }
    atoms = factors = unknown = 0
    full = {}
    for db in dbs:
        # the same call as `query` makes (mlnplan.inference.query), so the counts agree
        net = ground(mln, db, queries=queries, context=bool(queries) and not args.no_context,
                     **_world_options(args))
        atoms = max(atoms, net.n_atoms)
        factors = max(factors, net.n_factors)
        unknown = max(unknown, int(len(net.unknown_atoms())))
        if net.context is not None:
            full["full unknown atoms"] = max(full.get("full unknown atoms", 0),
                                             net.context["full_atoms"])
            full["full factors at most"] = max(full.get("full factors at most", 0),
                                               net.context["full_factors_bound"])
    report["ground atoms"] = atoms
    report["ground factors"] = factors
    report["unknown atoms"] = unknown
    report.update(full)  # with -q only the queries' context is ground, as query does
    if args.json:
        return _emit([json.dumps({k.replace(" ", "_"): v for k, v in report.items()})])
    lines = [f"{args.model}: ok"]
    width = max(len(k) for k in report)
    lines.extend(f"  {k:<{width}}  {v}" for k, v in report.items())
    if len(dbs) > 1:
        lines.append("  (ground counts: the largest over the databases)")
    return _emit(lines)


__all__ = ["register", "run_query", "run_check", "result_json"]
