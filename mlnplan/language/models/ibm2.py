"""IBM Model 2 from machine-language strings to English commands (RSS 2015's Task (IBM2)).

``P(e | f) = P(m | l) * prod_j sum_i a(i | j, l, m) t(e_j | f_i)`` with a NULL token ``f_0``.
Trained by EM on every (command, machine string) pair weighted by its IRL probability
(fractional counts), initialised by an IBM Model 1 iteration (uniform alignments). P(e | f) is
computed exactly, not by sampling alignments.

Example
-------
>>> from mlnplan.language.models import WeightedCommand
>>> data = [WeightedCommand.make(["go", "red"], [(["agentInRoom", "roomIsRed"], 1.0)]),
...         WeightedCommand.make(["go", "blue"], [(["agentInRoom", "roomIsBlue"], 1.0)])]
>>> m = IBMModel2().fit(data)
>>> m.log_probability(["go", "red"], ["agentInRoom", "roomIsRed"]) > \\
...     m.log_probability(["go", "red"], ["agentInRoom", "roomIsBlue"])
True
"""

from __future__ import annotations

from mlnplan.language.models.alignment import AlignmentModel

__all__ = ["IBMModel2"]


class IBMModel2(AlignmentModel):
    """IBM Model 2 with a length model, trained by EM on weighted pairs.

    Parameters
    ----------
    iterations : int
        IBM2 EM iterations after the IBM1 ones (9).
    ibm1_iterations : int
        Leading EM iterations with uniform alignments (IBM Model 1) that initialise the word and
        alignment tables (1). The default 1 + 9 = 10 iterations are the released code's: its first
        iteration also starts from uniform alignments. More iterations over-fit the small data
        (15 in all lose 5-8 points on the expert data).
    reweight : bool
        Use the posterior over machine strings in the E-step instead of fixed IRL weights
        (default False, as the paper).
    word_smoothing : float
        Additive constant of the word-table M-step (0.1).
    prune : float
        Relative weight below which a pair is dropped from training.
    length_alpha, length_tail : float
        Smoothing of the length model, see :class:`~mlnplan.language.models.alignment.LengthModel`.
    distortion_backoff : float
        Weight of the uniform distortion mixed into the learned one when scoring (0: none).
    length_estimate : {"original", "smoothed"}
        The length model: the released code's maximum-likelihood table (default; an unseen
        (l, m) has probability 0, a command length never seen in training probability 1 for
        every l), or smoothed (``length_alpha``, ``length_tail``).
    min_weight : float
        Pairs whose weight is at most this are dropped from training (the released LOO
        experiment used 1e-20).
    alignment_samples, sample_seed : int
        Estimate the alignment sum from this many sampled alignments, as the released code
        (1000 there), instead of exactly (0, the default); a sensitivity option.
    lexical : float
        Backoff for word pairs never seen in training (:mod:`mlnplan.language.models.lexical`;
        0, the default: uniform).
    relatedness : {"named", "wordnet"}
        What the backoff relates an English word to (:mod:`mlnplan.language.models.lexical`).
    """

    name = "ibm2"

    def __init__(self, *, iterations: int = 9, ibm1_iterations: int = 1, reweight: bool = False,
                 word_smoothing: float = 0.1, prune: float = 1e-10, length_alpha: float = 1.0,
                 length_tail: float = 0.05, distortion_backoff: float = 0.0, length_estimate: str = "original",
                 min_weight: float = 0.0, alignment_samples: int = 0, sample_seed: int = 0,
                 lexical: float = 0.0, relatedness: str = "named", **fixed_options):
        super().__init__(iterations=iterations, ibm1_iterations=ibm1_iterations, learn_distortion=True,
                         length_model=True, reweight=reweight, word_smoothing=word_smoothing,
                         prune=prune, length_alpha=length_alpha, length_tail=length_tail,
                         distortion_backoff=distortion_backoff, length_estimate=length_estimate,
                         min_weight=min_weight, alignment_samples=alignment_samples,
                         sample_seed=sample_seed, lexical=lexical, relatedness=relatedness)
        # a saved model passes back every option of the alignment core; others are refused
        self._check_fixed_options(fixed_options)
