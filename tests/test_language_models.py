"""Language models of the commands-to-rewards system: EM, normalisation, exactness, persistence."""

from __future__ import annotations

import itertools
import json
import math
import os
import re

import numpy as np
import pytest

from mlnplan.errors import (DataError, InvalidOptionError, ModelFileError, ModelNotTrainedError,
                            UnknownMethodError)
from mlnplan.language.models import (
    BagOfWords, IBMModel2, WeightedCommand, load_model, make_model, model_names, save_model,
)
from mlnplan.language.models.alignment import NULL, LengthModel

ENGLISH = ["go", "to", "red", "blue", "room", "star", "take", "push", "into"]
MACHINE = ["agentInRoom", "agent", "room", "roomIsRed", "roomIsBlue", "blockInRoom", "block"]


def synthetic(n=40, seed=0):
    """Random weighted (command, machine strings) instances."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        tokens = list(rng.choice(ENGLISH, size=int(rng.integers(2, 7))))
        machines = [tuple(rng.choice(MACHINE, size=int(rng.integers(1, 5)))) for _ in range(3)]
        out.append(WeightedCommand.make(tokens, zip(machines, rng.dirichlet([1.0, 1.0, 1.0]))))
    return out


def structured():
    """Commands whose words follow their machine strings, with an ambiguous (IRL-like) weight."""
    red = ("agentInRoom", "agent", "room", "roomIsRed", "room")
    blue = ("agentInRoom", "agent", "room", "roomIsBlue", "room")
    data = []
    for k in range(12):
        data.append(WeightedCommand.make(["go", "to", "red", "room"], [(red, 0.8), (blue, 0.2)]))
        data.append(WeightedCommand.make(["go", "to", "blue", "room"], [(blue, 0.7), (red, 0.3)]))
    return data, red, blue


def test_registry_names_and_unknown():
    assert model_names() == ("bow", "ibm2")
    assert isinstance(make_model("bow"), BagOfWords)
    assert isinstance(make_model("ibm2"), IBMModel2)
    with pytest.raises(UnknownMethodError, match="known: bow, ibm2"):
        make_model("ibm3")


def test_weighted_command_validation():
    with pytest.raises(DataError):
        WeightedCommand(tokens=("a",), machines=(("x",),), weights=(0.5, 0.5))
    with pytest.raises(DataError):
        WeightedCommand.make(["a"], [(["x"], -1.0)])
    with pytest.raises(DataError):
        WeightedCommand.make(["a"], [([], 1.0)])


@pytest.mark.parametrize("name", ["bow", "ibm2"])
@pytest.mark.parametrize("reweight", [False, True])
def test_em_objective_increases_every_iteration(name, reweight):
    data = synthetic()
    model = make_model(name, reweight=reweight, iterations=12).fit(data)
    h = np.array(model.history)
    assert len(h) >= 12
    assert np.all(np.diff(h) >= -1e-9), h
    assert h[-1] > h[0] + 1.0  # EM actually moved
    # The history is the objective evaluated at each iteration's parameters; the final
    # parameters are at least as good as the last recorded ones.
    assert model.objective(data) >= h[-1] - 1e-9


def test_em_plain_likelihood_increases_without_smoothing():
    data = synthetic(seed=3)
    model = make_model("ibm2", word_smoothing=0.0, iterations=8, ibm1_iterations=3).fit(data)
    assert np.all(np.diff(model.history) >= -1e-9)


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_word_tables_normalise(name):
    model = make_model(name).fit(synthetic())
    assert np.allclose(model.t.sum(axis=1), 1.0)
    assert np.all(model.t > 0)
    if name == "ibm2":
        assert model.distortion
        for (l, m), a in model.distortion.items():
            assert a.shape == (m, l + 1)
            assert np.allclose(a.sum(axis=1), 1.0)


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_probabilities_sum_to_one_over_all_commands_of_a_length(name):
    # Over every English sentence of length 2 built from the training vocabulary, P(e | f)
    # sums to P(m = 2 | l) (IBM2) or to 1 (bag of words has no length model).
    model = make_model(name).fit(synthetic())
    machine = ("agentInRoom", "agent", "room")
    total = sum(model.probability(list(e), machine) for e in itertools.product(model.english, repeat=2))
    expected = math.exp(model.length.log_prob(2, len(machine))) if name == "ibm2" else 1.0
    assert total == pytest.approx(expected, rel=1e-9)


def test_length_model_normalises_for_seen_and_unseen_lengths():
    lm = LengthModel.estimate([(3, 4, 2.0), (3, 6, 1.0), (5, 9, 0.5)], alpha=1.0, tail=0.05)
    for l in (3, 5, 7):
        total = sum(math.exp(lm.log_prob(m, l)) for m in range(1, 2000))
        assert total == pytest.approx(1.0, abs=1e-9)
    assert lm.log_prob(4, 3) > lm.log_prob(9, 3)
    assert lm.log_prob(0, 3) == -math.inf


def _brute_force(model, english, machine):
    f = [model._f_index[NULL]] + [model._f_index[x] for x in machine]
    l, m = len(machine), len(english)
    a = model.distortion.get((l, m)) if model.learn_distortion else None
    total = 0.0
    for alignment in itertools.product(range(l + 1), repeat=m):
        p = 1.0
        for j, i in enumerate(alignment):
            p *= (a[j, i] if a is not None else 1.0 / (l + 1)) * model.t[f[i], model._e_index[english[j]]]
        total += p
    if model.length is not None:
        total *= math.exp(model.length.log_prob(m, l))
    return total


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_exact_probability_equals_brute_force_alignment_enumeration(name):
    data = synthetic(seed=5)
    data.append(WeightedCommand.make(["go", "red", "room"], [(("agentInRoom", "room", "roomIsRed"), 1.0)]))
    model = make_model(name).fit(data)
    english, machine = ["go", "red", "room"], ("agentInRoom", "room", "roomIsRed")
    if name == "ibm2":
        assert (3, 3) in model.distortion  # a learned, non-uniform table is used
        assert not np.allclose(model.distortion[(3, 3)], 0.25)
    assert model.probability(english, machine) == pytest.approx(_brute_force(model, english, machine), rel=1e-12)


def test_unknown_words_and_tokens():
    model = make_model("ibm2").fit(synthetic())
    machine = ("agentInRoom", "agent", "room")
    # An unseen English word is skipped: it changes P only through the length model.
    with_unknown = model.log_probability(["go", "zzz"], machine)
    alone = model.log_probability(["go"], machine)
    diff = model.length.log_prob(2, 3) - model.length.log_prob(1, 3)
    assert with_unknown - alone == pytest.approx(diff + math.log(_first_word_factor(model, "go", machine, 2))
                                                 - math.log(_first_word_factor(model, "go", machine, 1)))
    # An unseen machine token gets a uniform word row and does not crash.
    assert math.isfinite(model.log_probability(["go", "room"], ("teleport", "room")))


def _first_word_factor(model, word, machine, m):
    f = [0] + [model._f_index[x] for x in machine]
    col = model.t[f, model._e_index[word]]
    a = model.distortion.get((len(machine), m))
    return float(a[0] @ col) if a is not None else float(col.mean())


def test_learns_word_meanings_from_weak_labels():
    data, red, blue = structured()
    for name in ("bow", "ibm2"):
        model = make_model(name).fit(data)
        assert model.log_probability(["go", "to", "red", "room"], red) > \
            model.log_probability(["go", "to", "red", "room"], blue)
        assert model.log_probability(["go", "to", "blue", "room"], blue) > \
            model.log_probability(["go", "to", "blue", "room"], red)


def test_untrained_model_raises():
    with pytest.raises(ModelNotTrainedError):
        make_model("ibm2").log_probability(["go"], ("agentInRoom",))
    with pytest.raises(ModelNotTrainedError):
        make_model("bow").fit([WeightedCommand.make(["go"], [(("x",), 0.0)])])


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_save_and_load_round_trip(tmp_path, name):
    data, red, blue = structured()
    model = make_model(name).fit(data)
    path = tmp_path / "model.json"
    save_model(model, path, metadata={"dataset": "synthetic"})
    loaded, meta = load_model(path)
    assert meta == {"dataset": "synthetic"}
    assert type(loaded) is type(model)
    for e in (["go", "to", "red", "room"], ["go", "blue"]):
        for f in (red, blue):
            assert loaded.log_probability(e, f) == pytest.approx(model.log_probability(e, f), rel=1e-12)


@pytest.mark.parametrize("name, options, says", [
    ("ibm2", {"lexcial": 0.5}, "unknown option(s) lexcial"),          # a misspelt option
    ("bow", {"length_estimate": "original"}, "length_estimate are fixed"),  # BoW has no length model
    ("bow", {"learn_distortion": True}, "learn_distortion are fixed"),
    ("ibm2", {"length_model": False}, "length_model are fixed"),
])
def test_options_a_model_does_not_take_are_refused(name, options, says):
    with pytest.raises(InvalidOptionError, match=re.escape(says)):
        make_model(name, **options)


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_every_saved_option_is_taken_back(name):
    model = make_model(name, lexical=0.25)
    again = make_model(name, **model.options())
    assert again.options() == model.options()


def test_save_is_atomic(tmp_path, monkeypatch):
    data, _, _ = structured()
    model = make_model("ibm2").fit(data)
    path = tmp_path / "model.json"
    path.write_text("previous contents")

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(ModelFileError, match="disk full"):  # a user error, not a traceback
        save_model(model, path)
    # The old file is untouched and no temporary file is left behind.
    assert path.read_text() == "previous contents"
    assert [p.name for p in tmp_path.iterdir()] == ["model.json"]
    monkeypatch.undo()
    save_model(model, path)
    assert json.loads(path.read_text())["model"] == "ibm2"


def test_load_rejects_bad_files(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ModelFileError, match="not a JSON model file"):
        load_model(bad)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"hello": 1}))
    with pytest.raises(ModelFileError, match="train-commands"):
        load_model(other)
    data, _, _ = structured()
    good = tmp_path / "good.json"
    save_model(make_model("bow").fit(data), good)
    doc = json.loads(good.read_text())
    doc["t"] = doc["t"][:1]
    good.write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match="malformed"):
        load_model(good)


def test_original_length_model_is_the_released_codes_table():
    # MTEMModule.primeMTModuleParameters: eta(m | l) = c(l, m) / c(l), no smoothing;
    # MTModule.computeNaturalCommandProb: an unseen (l, m) is 0 unless no l was seen with m (then 1).
    lm = LengthModel.estimate([(3, 4, 2.0), (3, 6, 1.0), (5, 9, 0.5)], estimate="original")
    assert math.exp(lm.log_prob(4, 3)) == pytest.approx(2.0 / 3.0)
    assert math.exp(lm.log_prob(9, 5)) == pytest.approx(1.0)
    assert lm.log_prob(9, 3) == -math.inf          # m = 9 was seen, but not with l = 3
    assert lm.log_prob(4, 7) == -math.inf          # l = 7 never seen, m = 4 seen
    assert lm.log_prob(11, 3) == 0.0               # m = 11 never seen with any l
    back = LengthModel.from_dict(json.loads(json.dumps(lm.to_dict())))
    assert back.estimate == "original" and back.log_prob(9, 3) == -math.inf
    with pytest.raises(ValueError):
        LengthModel.estimate([(3, 4, 1.0)], estimate="laplace")


def test_ibm2_length_estimates_differ_only_in_the_length_factor():
    machine = ("agentInRoom", "agent", "room")
    data = [WeightedCommand.make(["go", "room"], [(machine, 1.0)]),
            WeightedCommand.make(["go", "to", "room"], [(machine, 1.0)]),
            WeightedCommand.make(["go", "to", "red", "room"], [(("roomIsRed",), 1.0)])]
    orig = IBMModel2().fit(data)
    smooth = IBMModel2(length_estimate="smoothed").fit(data)
    assert orig.length.estimate == "original" and smooth.length.estimate == "smoothed"
    assert np.allclose(orig.t, smooth.t)            # eta is fixed, EM does not see it
    # 4 words were seen, but never with a 3-token machine string: probability 0 in the original.
    assert orig.log_probability(["go", "to", "red", "room"], machine) == -math.inf
    assert math.isfinite(smooth.log_probability(["go", "to", "red", "room"], machine))
    assert math.exp(orig.length.log_prob(2, 3)) == pytest.approx(0.5)


def test_unaligned_fallback_score():
    model = IBMModel2().fit(synthetic())
    machine = ("agentInRoom", "roomIsRed")
    words = ["go", "red", "zzz"]
    f = [0] + [model._f_index[x] for x in machine]
    expected = sum(math.log(model.t[f, model._e_index[w]].max()) for w in words[:2]) - 3 * math.log(3)
    assert model.log_probability_unaligned(words, machine) == pytest.approx(expected)


def test_sampled_alignment_estimate_is_reproducible_and_close_to_exact():
    data = synthetic()
    exact = IBMModel2().fit(data)
    sampled = IBMModel2(alignment_samples=4000, sample_seed=3).fit(data)
    cmd, machine = ["go", "red", "room"], ("agentInRoom", "agent", "room")
    assert sampled.log_probability(cmd, machine) == pytest.approx(exact.log_probability(cmd, machine), abs=0.05)
    assert sampled.log_probability(cmd, machine) == sampled.log_probability(cmd, machine)
    other = IBMModel2(alignment_samples=4000, sample_seed=4).fit(data)
    assert other.log_probability(cmd, machine) != sampled.log_probability(cmd, machine)


@pytest.mark.parametrize("module", ["base", "alignment", "bow", "ibm2", "registry", "files"])
def test_docstring_examples(module):
    import doctest
    import importlib

    mod = importlib.import_module(f"mlnplan.language.models.{module}")
    result = doctest.testmod(mod, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0 and (result.attempted > 0 or module == "base")


def test_the_language_models_do_not_import_the_reward_application():
    """The plan system can use them: a fresh interpreter fits and scores a model without
    ``mlnplan.rewards`` ever being imported."""
    import subprocess
    import sys

    code = ("import sys\n"
            "from mlnplan.language.models import make_model, WeightedCommand\n"
            "m = make_model('ibm2').fit([WeightedCommand.make(['pick', 'cup'], [(('grasp', 'cup'), 1.0)])])\n"
            "assert m.log_probability(['pick', 'cup'], ('grasp', 'cup')) <= 0.0\n"
            "print(sorted(k for k in sys.modules if k.startswith('mlnplan.rewards')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("name", ["bow", "ibm2"])
def test_vectorised_scores_equal_one_by_one(name):
    data = synthetic(60, seed=3)
    m = make_model(name).fit(data)
    machines = [tuple(x) for inst in data[:20] for x in inst.machines] + [("never", "seen"), ("agentInRoom",)]
    for tokens in (data[0].tokens, data[5].tokens, ("zzz", "go", "qq"), ("zzz",)):
        vec = m.log_probabilities(tokens, machines)
        one = [m.log_probability(tokens, f) for f in machines]
        assert np.allclose(vec, one, rtol=1e-12, atol=0) or all(
            (a == b) or abs(a - b) <= 1e-12 * abs(b) for a, b in zip(vec, one))


@pytest.mark.parametrize("name", ["ibm2", "bow"])
def test_lexical_backoff_scores_words_never_seen_by_the_word_they_name(name):
    """Trained where the rooms are red and blue, tested where the machine words are new
    (roomIsTeal, roomIsOrange) and so are the English words: without backoff the two readings
    tie; with it, "teal" goes with roomIsTeal. Seen pairs keep their trained probability."""
    from mlnplan.language.models.lexical import named_word

    data = [WeightedCommand.make(["go", "to", "red", "room"], [(["agentInRoom", "agent", "room", "roomIsRed", "room"], 1.0)]),
            WeightedCommand.make(["go", "to", "blue", "room"], [(["agentInRoom", "agent", "room", "roomIsBlue", "room"], 1.0)])]
    teal = ["agentInRoom", "agent", "room", "roomIsTeal", "room"]
    orange = ["agentInRoom", "agent", "room", "roomIsOrange", "room"]
    plain = make_model(name).fit(data)
    lex = make_model(name, lexical=0.5).fit(data)
    cmd = ["go", "to", "teal", "room"]
    assert plain.log_probability(cmd, teal) == pytest.approx(plain.log_probability(cmd, orange))
    assert lex.log_probability(cmd, teal) > lex.log_probability(cmd, orange) + 0.4
    got = lex.log_probabilities(cmd, [teal, orange])
    assert got == pytest.approx([lex.log_probability(cmd, teal), lex.log_probability(cmd, orange)])
    seen = ["go", "to", "red", "room"]
    red = ["agentInRoom", "agent", "room", "roomIsRed", "room"]
    assert lex.log_probability(seen, red) == pytest.approx(plain.log_probability(seen, red))
    assert named_word("roomIsTeal") == "teal" and named_word("shapeStar") == "star"
    assert make_model(name, lexical=0.5).options()["lexical"] == 0.5
    with pytest.raises(ValueError):
        make_model(name, lexical=1.0)
