"""The bag-of-words mixture language model of the RSS 2015 paper.

Each English word is drawn independently: first a topic from the machine-language string's
tokens (in proportion to their frequency, plus a NULL topic), then the word from that topic's
unigram distribution. There is no length model and no word order. EM treats the task as latent:
the IRL weights are the prior of each machine string, and the E-step posterior also uses the
language likelihood.

Example
-------
>>> from mlnplan.language.models import WeightedCommand
>>> data = [WeightedCommand.make(["red"], [(["roomIsRed"], 1.0)]),
...         WeightedCommand.make(["blue"], [(["roomIsBlue"], 1.0)])]
>>> m = BagOfWords(iterations=5).fit(data)
>>> m.log_probability(["red"], ["roomIsRed"]) > m.log_probability(["red"], ["roomIsBlue"])
True
"""

from __future__ import annotations

from mlnplan.language.models.alignment import AlignmentModel

__all__ = ["BagOfWords"]


class BagOfWords(AlignmentModel):
    """Bag-of-words mixture model P(e | m) = prod_j sum_k p(k | m) t(e_j | k), trained by EM.

    Parameters
    ----------
    iterations : int
        EM iterations (10).
    reweight : bool
        Use the posterior over machine strings (prior = IRL weight) in the E-step (default, as
        the paper's mixture model) rather than the fixed IRL weights.
    word_smoothing : float
        Additive constant of the M-step (0.1).
    prune : float
        Relative weight below which a pair is dropped from training.
    lexical : float
        Backoff for word pairs never seen in training (:mod:`mlnplan.language.models.lexical`).
    relatedness : {"named", "wordnet"}
        What the backoff relates an English word to (:mod:`mlnplan.language.models.lexical`).
    """

    name = "bow"

    def __init__(self, *, iterations: int = 10, reweight: bool = True, word_smoothing: float = 0.1,
                 prune: float = 1e-10, lexical: float = 0.0, relatedness: str = "named", **fixed_options):
        super().__init__(iterations=iterations, ibm1_iterations=0, learn_distortion=False,
                         length_model=False, reweight=reweight, word_smoothing=word_smoothing,
                         prune=prune, lexical=lexical, relatedness=relatedness)
        # a saved model passes back every option of the alignment core; others are refused
        self._check_fixed_options(fixed_options)
