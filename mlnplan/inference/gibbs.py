"""Gibbs sampling: every variable redrawn from its conditional given the rest.

The variables, their colouring and the vectorised update are those of
:mod:`mlnplan.inference.chains`: unknown atoms, mutex blocks (``!``/``?``) as one variable
each, evidence clamped, soft evidence as a unit factor, and the free atoms of every hard (or
strongly weighted) ground formula moved jointly, so that a chain started from a world satisfying
the hard formulas (MaxWalkSAT on them) stays in the feasible set and can still move. A sweep
updates one colour class after another; atoms are estimated by the average of their conditional
probabilities (Rao-Blackwellised), ground-formula queries by the fraction of samples in which
they hold. Several chains, split-R-hat and the between-chain spread are reported in
``Result.diagnostics`` (:mod:`mlnplan.inference.sampling`).

Single-variable moves mix slowly where near-deterministic soft formulas chain many atoms
together (a strong ferromagnet): cluster moves and whole-component flips
(:mod:`mlnplan.inference.clusters`) cover the symmetric cases, and where neither applies the
diagnostic says ``mixed: False``.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Variable
>>> from mlnplan.grounding import ground
>>> mln = MLN(predicates=(Predicate("P", (Argument("t"),)),), domains=(("t", ("A",)),),
...           formulas=(WeightedFormula(Atom("P", (Variable("x"),)), 1.0),))
>>> r = gibbs(ground(mln, None, queries=("P",)), seed=1)
>>> round(r.marginals[next(iter(r.marginals))], 3)   # exp(1) / (1 + exp(1)), exactly: RB
0.731
"""

from __future__ import annotations

from mlnplan.inference.options import BURN_IN, CHAINS, SAMPLER_OPTIONS, SAMPLES
from mlnplan.inference.result import Result
from mlnplan.inference.sampling import sample_marginals

#: Gibbs's options (:mod:`mlnplan.inference.options`).
GIBBS_OPTIONS = SAMPLER_OPTIONS


def gibbs(net, *, queries=None, seed=None, samples=SAMPLES.default, burn_in=BURN_IN.default,
          chains=CHAINS.default, thin=1,
          time_limit=None, progress=False) -> Result:
    """Marginals by Gibbs sampling (module docstring).

    Parameters
    ----------
    net : GroundNetwork
    queries : optional
        What to report (default: the network's queries, else every unknown atom).
    seed : int or numpy.random.Generator, optional
    samples, burn_in, chains, thin : int
        ``chains`` chains of ``burn_in`` discarded sweeps and ``samples`` kept ones (every
        ``thin``-th sweep).
    time_limit : float, optional
        Seconds; stop with the samples so far (``diagnostics["stopped"]``).
    progress : bool
        A tqdm bar on stderr.
    """
    return sample_marginals(net, method="gibbs", queries=queries, seed=seed, samples=samples,
                            burn_in=burn_in, chains=chains, thin=thin, time_limit=time_limit,
                            progress=progress,
                            make_step=_step)


def _step(chains):
    """A Gibbs sweep, after a cluster move (:mod:`mlnplan.inference.clusters`) where the network
    has couplings it can flip."""
    from mlnplan.inference.clusters import ClusterMove

    move = ClusterMove(chains)
    if not move.useful and not move.flip_useful:
        return chains.gibbs_sweep

    def step(record: bool) -> None:
        if move.useful:
            move(chains.select())
        if move.flip_useful:
            move.flip()
        chains.gibbs_sweep(record)

    step.diagnostics = move.diagnostics
    return step


__all__ = ["gibbs", "GIBBS_OPTIONS"]
