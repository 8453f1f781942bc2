"""The run of a Markov-chain method: chains, burn-in, thinning, a time budget, diagnostics.

:func:`sample_marginals` drives a :class:`~mlnplan.inference.chains.Chains` with a method's
step (a Gibbs sweep; an MC-SAT step), and estimates every query: an atom by the average of its
conditional probability given the rest (Rao-Blackwellised, from the Gibbs sweep), a ground
formula by the fraction of samples in which it is true.

Convergence is judged from the chains themselves: each chain's samples are split in halves and
the split-R-hat of every query (Gelman et al., *Bayesian Data Analysis*, 3rd ed., 11.4) is
computed from running sums, with the largest spread between the chains' estimates. A run whose
largest split-R-hat exceeds :data:`RHAT_LIMIT` is reported as not mixed
(``diagnostics["mixed"] = False``, and a warning on the module's logger); the command line
prints a note.

Example
-------
>>> split_rhat(np.array([[[10.0], [10.0]], [[10.0], [10.0]]]),
...            np.array([[[5.5], [5.5]], [[5.5], [5.5]]]), np.array([20, 20]))
array([1.])
"""

from __future__ import annotations

import logging
import time

import numpy as np

from mlnplan.inference.chains import Chains, choose_backend
from mlnplan.inference.exact import check_weights
from mlnplan.inference.progress import progress_bar
from mlnplan.inference.result import Result
from mlnplan.inference.tables import refuse_truth_degrees
from mlnplan.inference.targets import resolve_targets

log = logging.getLogger(__name__)

#: A run whose largest split-R-hat is above this did not mix.
RHAT_LIMIT = 1.1
_TINY = 1e-12
#: Chains whose estimates of a query agree to this (an absolute difference of probabilities)
#: are never "at different constant values": where the within-chain variance is below
#: ``_TINY`` (Rao-Blackwellised values near 0 or 1 vary by less than 1e-6), split-R-hat is 1
#: unless the chains' means differ by more than this.
RESOLUTION = 1e-6


def split_rhat(sums, squares, counts) -> np.ndarray:
    """Split-R-hat per query from running sums.

    ``sums``, ``squares``: (n_chains, 2, n_queries) sums of the values and of their squares over
    the first and the second half of every chain; ``counts``: (2,) samples in each half.
    ``inf`` where the chains sit at different constant values, 1 where all are equal (to
    :data:`RESOLUTION`: a probability of 5e-7 in one chain and 7e-7 in another is not a chain
    that did not mix).
    """
    counts = np.asarray(counts, dtype=float)
    if counts.min() < 2:
        return np.full(sums.shape[-1], np.nan)
    n = counts.mean()
    means = sums / counts[None, :, None]
    var = (squares - counts[None, :, None] * means ** 2) / (counts[None, :, None] - 1)
    seq_means = means.reshape(-1, sums.shape[-1])
    w = np.maximum(var.reshape(-1, sums.shape[-1]).mean(axis=0), 0.0)
    b = n * seq_means.var(axis=0, ddof=1)
    out = np.ones(sums.shape[-1])
    ok = w > _TINY
    out[ok] = np.sqrt(((n - 1) / n * w[ok] + b[ok] / n) / w[ok])
    spread = seq_means.max(axis=0) - seq_means.min(axis=0)
    out[~ok & (b > _TINY) & (spread > RESOLUTION)] = np.inf
    return out


def sample_marginals(net, *, method: str, queries, seed, samples: int, burn_in: int,
                     chains: int, thin: int, time_limit, progress: bool, make_step,
                     sweeps_per_step: int = 1) -> Result:
    """Marginals of ``queries`` from ``chains`` chains; ``make_step(chains) -> step(record)``
    gives the method's transition (``record``: refresh the Rao-Blackwellised estimates), which
    costs about ``sweeps_per_step`` sweeps (the backend is chosen from that,
    :func:`~mlnplan.inference.chains.choose_backend`)."""
    t0 = time.perf_counter()
    refuse_truth_degrees(net, method)
    check_weights(net)
    targets = resolve_targets(net, queries)
    linked = [t.ids for t in targets if t.ids is not None]
    sampler = Chains(net, chains=chains, rng=seed, linked=linked)
    total = burn_in + samples * thin
    sampler.backend = choose_backend(sampler, total * sweeps_per_step)
    step = make_step(sampler)
    atom_k = np.array([k for k, t in enumerate(targets) if t.atom_id is not None], dtype=np.int64)
    atom_ids = np.array([targets[k].atom_id for k in atom_k], dtype=np.int64)
    formula_k = [k for k, t in enumerate(targets) if t.atom_id is None]
    n_t = len(targets)
    sums = np.zeros((chains, 2, n_t))
    squares = np.zeros((chains, 2, n_t))
    counts = np.zeros(2, dtype=np.int64)
    bar = progress_bar(progress, total=total, desc=method, unit="sweep")
    every = max(1, total // 200)
    kept, sweeps, stopped, last = 0, 0, None, False
    try:
        for it in range(total):
            record = last or (it >= burn_in and (it - burn_in) % thin == thin - 1)
            step(record)
            sweeps += 1
            if record:
                vals = np.empty((chains, n_t))
                vals[:, atom_k] = sampler.rb[:, atom_ids]
                if formula_k:
                    xf = sampler.x.astype(float)
                    for k in formula_k:
                        vals[:, k] = targets[k].value(xf)
                half = 0 if kept < samples // 2 else 1
                sums[:, half] += vals
                squares[:, half] += vals * vals
                counts[half] += 1
                kept += 1
                if last:
                    break
            if bar is not None and sweeps % every == 0:
                bar.update(every)
            if time_limit is not None and time.perf_counter() - t0 > time_limit:
                stopped = "time_limit"
                if kept:
                    break
                last = True  # out of time in the burn-in: keep one sample and stop
    finally:
        if bar is not None:
            bar.close()
    est = sums.sum(axis=(0, 1)) / (chains * kept)
    marg = {t.key: float(v) for t, v in zip(targets, est)}
    diagnostics = {"chains": int(chains), "samples": int(kept), "burn_in": int(burn_in),
                   "thin": int(thin), "sweeps": int(sweeps), "colours": sampler.n_colours,
                   "variables": sampler.n_variables, "backend": sampler.backend}
    if hasattr(step, "diagnostics"):
        diagnostics.update(step.diagnostics())
    diagnostics.update(_convergence(targets, sums, squares, counts, kept))
    if stopped:
        diagnostics["stopped"] = stopped
    if diagnostics.get("mixed") is False:
        rhat = diagnostics["max_rhat"]
        log.info("%s did not mix: split-R-hat %s for %s (more samples or chains, or another "
                 "method)", method, "inf" if rhat is None else f"{rhat:.3g}",
                 diagnostics["worst"])
    return Result(method=method, marginals=marg, n_ground_atoms=net.n_atoms,
                  n_ground_factors=net.n_factors, seconds=time.perf_counter() - t0,
                  diagnostics=diagnostics)


def _convergence(targets, sums, squares, counts, kept) -> dict:
    """``max_rhat`` (None when it cannot be computed or is infinite), ``max_spread`` (largest
    difference between two chains' estimates), ``worst`` query, ``mixed``."""
    if not targets or kept == 0:
        return {}
    per_chain = sums.sum(axis=1) / kept
    spread = per_chain.max(axis=0) - per_chain.min(axis=0)
    out = {"max_spread": float(spread.max())}
    rhat = split_rhat(sums, squares, counts)
    if np.isnan(rhat).all():
        return out
    worst = int(np.nanargmax(rhat))
    top = float(rhat[worst])
    out["max_rhat"] = top if np.isfinite(top) else None
    out["worst"] = str(targets[worst].key)
    out["mixed"] = bool(np.isfinite(top) and top <= RHAT_LIMIT)
    return out


__all__ = ["sample_marginals", "split_rhat", "RHAT_LIMIT", "RESOLUTION"]
