"""MC-SAT (Poon & Domingos 2006): slice sampling over the ground factors.

Every soft ground factor ``j`` (a grounding of a soft formula with weight ``w_j``, or a
soft-evidence atom with weight ``log(p / (1 - p))``) is, in the current world ``x``, *selected*
with probability ``1 - exp(-|w_j|)`` if it is satisfied in the direction of its weight (true for
``w_j > 0``, false for ``w_j < 0``); hard groundings are always kept. The next world is drawn
among the worlds that keep every selected factor as it is.

The original draws that world with SampleSAT (WalkSAT mixed with simulated annealing), which is
only near-uniform (``h(x) v s(x).`` alone came out 0.63 instead of 2/3) and sequential. Here
the current world, which satisfies the selection by construction, is moved by a sweep of uniform
moves inside the selection's solutions (:meth:`~mlnplan.inference.chains.Chains.slice_sweep`:
each variable, a colour class at a time and vectorised over the chains, redrawn uniformly among
its states that keep every selected and hard factor): a kernel that leaves the uniform
distribution on the slice exactly invariant, so the chain's stationary distribution is the
model's. Mutex blocks move as blocks; the free atoms of hard and strongly weighted ground formulas
move jointly too.

MC-SAT moves little where a strong weight keeps one factor selected (``10 P(x)`` with
``10 !P(x)`` stays at its start) or where a mutex block is pinned by many selected factors; so
every MC-SAT step is followed by a Gibbs sweep (:mod:`mlnplan.inference.gibbs`), which leaves
the same distribution invariant and moves exactly those variables. The Gibbs sweep also gives
the Rao-Blackwellised estimates. Several chains, split-R-hat and the between-chain spread are
reported in ``Result.diagnostics``.

Example
-------
>>> from mlnplan.logic import MLN, Predicate, Argument, WeightedFormula, Atom, Variable
>>> from mlnplan.grounding import ground
>>> mln = MLN(predicates=(Predicate("P", (Argument("t"),)),), domains=(("t", ("A",)),),
...           formulas=(WeightedFormula(Atom("P", (Variable("x"),)), 1.0),))
>>> r = mcsat(ground(mln, None, queries=("P",)), queries=None, seed=1)
>>> round(r.marginals[next(iter(r.marginals))], 3)   # exp(1) / (1 + exp(1))
0.731
"""

from __future__ import annotations

from mlnplan.inference.chains import Chains
from mlnplan.inference.clusters import ClusterMove
from mlnplan.inference.options import BURN_IN, CHAINS, SAMPLER_OPTIONS, SAMPLES
from mlnplan.inference.result import Result
from mlnplan.inference.sampling import sample_marginals
from mlnplan.inference.tables import refuse_truth_degrees

__all__ = ["MCSAT", "mcsat", "MCSAT_OPTIONS"]

#: MC-SAT's options (:mod:`mlnplan.inference.options`).
MCSAT_OPTIONS = SAMPLER_OPTIONS


def _step(chains: Chains):
    move = ClusterMove(chains)

    def step(record: bool) -> None:
        selected = chains.select()
        chains.slice_sweep(selected)
        if move.useful:
            move(selected)
        if move.flip_useful:
            move.flip()
        chains.gibbs_sweep(record)

    step.diagnostics = move.diagnostics
    return step


class MCSAT:
    """One MC-SAT chain over a :class:`~mlnplan.grounding.GroundNetwork`, for learning.

    Parameters
    ----------
    net : GroundNetwork
    seed : int or numpy.random.Generator, optional

    The soft weights can be replaced per call of :meth:`samples` (``weights``, one per factor
    group), so learning reuses one sampler while its weights change.
    """

    def __init__(self, net, *, seed=None):
        refuse_truth_degrees(net, "MC-SAT")
        self.net = net
        self.chains = Chains(net, chains=1, rng=seed)
        self._step = _step(self.chains)

    def samples(self, n_samples, *, burn_in=0, weights=None, thin=1):
        """Yield ``n_samples`` worlds (float arrays over all atoms) after ``burn_in`` steps.

        ``weights``: one weight per factor group of the network (default: the groups' own).
        The chain continues from the last world of the previous call.
        """
        if weights is not None:
            self.chains.set_weights(weights)
        for step in range(burn_in + n_samples * thin):
            self._step(False)
            if step >= burn_in and (step - burn_in) % thin == 0:
                yield self.chains.x[0].astype(float)


def mcsat(net, *, queries=None, seed=None, samples=SAMPLES.default, burn_in=BURN_IN.default,
          chains=CHAINS.default, thin=1,
          time_limit=None, progress=False) -> Result:
    """Marginals by MC-SAT (module docstring); the options are those of
    :func:`~mlnplan.inference.gibbs.gibbs`."""
    return sample_marginals(net, method="mcsat", queries=queries, seed=seed, samples=samples,
                            burn_in=burn_in, chains=chains, thin=thin, time_limit=time_limit,
                            progress=progress, make_step=_step, sweeps_per_step=2)
