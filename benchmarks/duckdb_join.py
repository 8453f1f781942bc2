"""The grounder's evidence join in DuckDB, for ``benchmarks/duckdb_grounding.py`` (issue 9.7).

A candidate grounding backend, kept here because it did not pay (the measurement is in
``benchmarks/results/duckdb_grounding.md``): the same join as
:func:`mlnplan.grounding.joins.join`, written as one SQL query over the same
sparse evidence relations (:mod:`mlnplan.grounding.sparse`): every positive relation is a table
of tuples (a numpy column per variable, scanned in place by DuckDB), joined on the shared
variables; every negative relation whose variables those bind is an ``ANTI JOIN`` on its
excluded tuples; the rows come back as numpy in lexicographic order of the joined variables.
Negative relations over variables no positive relation binds are left to the numpy chunk filters,
as in the numpy join, and everything after the join (equality patterns, slot ids, dropping the
decided groundings) is the numpy grounder's, so both backends build the same network.

:func:`swapped_join` puts it in place of the numpy join inside
:func:`mlnplan.grounding.grounder.ground_template` for one measurement. Needs ``pip install
duckdb`` (not a dependency of mlnplan).
"""

from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from mlnplan.errors import InvalidOptionError
from mlnplan.grounding.joins import deciding_literals, join as numpy_join, known_values
from mlnplan.grounding.limits import check_groundings
from mlnplan.grounding.sparse import EvidenceIndex


def connect():
    """A fresh in-memory DuckDB connection (an :class:`InvalidOptionError` saying how to install
    DuckDB when it is absent)."""
    try:
        import duckdb
    except ImportError:
        raise InvalidOptionError("the DuckDB join needs DuckDB: pip install duckdb") from None
    return duckdb.connect()


def _columns(lit, name) -> dict:
    """The literal's listed tuples (its allowed ones if positive, else its excluded ones) as
    ``{column name: column}``."""
    cols = np.unravel_index(lit.keys, lit.dims)
    return {name[v]: np.ascontiguousarray(c, dtype=np.int64) for v, c in zip(lit.vars, cols)}


def join(f, variables, types, sizes, layout, evidence, *, hard=False, max_rows=None, what="",
         index=None, con=None):
    """:func:`mlnplan.grounding.joins.join` computed by DuckDB (module docstring); the same
    return value: ``(joined variables, rows, other variables, filters, known)`` or None."""
    if any(sizes[v] == 0 for v in variables):
        return None
    index = EvidenceIndex(layout, evidence) if index is None else index
    known: dict = {}
    lits = deciding_literals(f, sizes, layout, index, hard=hard, known=known)
    if lits is None:
        return None
    positives = sorted((lit for lit in lits if lit.positive), key=lambda lit: lit.count)
    if len(positives) < 2:
        # nothing to join: the numpy join is a lookup or two
        return numpy_join(f, variables, types, sizes, layout, evidence, hard=hard,
                          max_rows=max_rows, what=what, index=index)
    known = known_values(f, index, known)
    bound = list(dict.fromkeys(v for lit in positives for v in lit.vars))
    anti = [lit for lit in lits if not lit.positive and set(lit.vars) <= set(bound)]
    filters = [lit for lit in lits if not lit.positive and lit not in anti]
    name = {v: f"v{i}" for i, v in enumerate(variables)}  # SQL-safe column names
    own = con is None
    con = connect() if own else con
    try:
        names = []
        for k, lit in enumerate(positives + anti):
            con.register(f"r{k}", _columns(lit, name))
            names.append(f"r{k}")
        source = {}  # variable -> the alias that binds it first
        sql = []
        for k, lit in enumerate(positives):
            on = [f"t{k}.{name[v]} = {source[v]}.{name[v]}" for v in lit.vars if v in source]
            if k == 0:
                sql.append(f"FROM {names[k]} t{k}")
            elif on:
                sql.append(f"JOIN {names[k]} t{k} ON {' AND '.join(on)}")
            else:
                sql.append(f"CROSS JOIN {names[k]} t{k}")
            for v in lit.vars:
                source.setdefault(v, f"t{k}")
        for j, lit in enumerate(anti):
            k = len(positives) + j
            on = " AND ".join(f"a{j}.{name[v]} = {source[v]}.{name[v]}" for v in lit.vars)
            sql.append(f"ANTI JOIN {names[k]} a{j} ON {on}")
        select = ", ".join(f"{source[v]}.{name[v]} AS {name[v]}" for v in bound)
        limit = None if max_rows is None else int(max_rows) + 1
        # no ORDER BY: DuckDB's sort took 4x its join; the rows are sorted below
        query = f"SELECT {select} {' '.join(sql)}" + (f" LIMIT {limit}" if limit else "")
        out = con.execute(query).fetchnumpy()
    finally:
        if own:
            con.close()
    n = int(out[name[bound[0]]].shape[0])
    check_groundings(n, max_groundings=max_rows, what=f"{what}, joining its evidence relations")
    if n == 0:
        return None
    # DuckDB's threads return the rows in no fixed order; the grounding must not depend on the
    # run, so they are put in lexicographic order (the bindings are distinct: so are the keys)
    dims = tuple(int(sizes[v]) for v in bound)
    order = np.argsort(np.ravel_multi_index(tuple(out[name[v]] for v in bound), dims))
    rows = np.empty((n, len(bound)), dtype=np.int64)
    for j, v in enumerate(bound):
        rows[:, j] = out[name[v]][order]
    return bound, rows, [v for v in variables if v not in bound], filters, known


@contextmanager
def swapped_join():
    """Within the block, :func:`mlnplan.grounding.grounder.ground_template` joins with
    :func:`join` (DuckDB) instead of numpy; everything else it does is unchanged."""
    from mlnplan.grounding import grounder

    saved = grounder.join
    grounder.join = join
    try:
        yield
    finally:
        grounder.join = saved


__all__ = ["join", "connect", "swapped_join"]
