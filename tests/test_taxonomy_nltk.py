"""The compact index answers as nltk does, on a seeded sample of the real WordNet 3.0.

nltk (the ``wordnet`` session fixture's reader) is the oracle: synset records, words with
morphy, name resolution, Wu–Palmer similarity (with and without the simulated root), lowest
common hypernyms (max- and min-depth), shortest-path distances and hypernym paths. A full run
over every synset and ~20,000 pairs agreed exactly during development; this is a sample of it.
"""

import random

import pytest

from mlnplan.taxonomy.taxonomy import Taxonomy, _pos

SEED = 2024


@pytest.fixture(scope="module")
def both(wordnet):
    """nltk's reader, a Taxonomy over the index, and 3,000 nltk synsets drawn by id."""
    from mlnplan.taxonomy.index import load_index

    ix = load_index()
    ids = random.Random(SEED).sample(range(ix.count), 3000)
    # looked up by (pos, offset), so a wrong name in the index cannot hide a synset
    synsets = [wordnet.synset_from_pos_and_offset(ix.pos(i), ix.offset(i)) for i in ids]
    return wordnet, Taxonomy(ix), synsets


def _sample(seq, k, salt):
    return random.Random(f"{SEED}-{salt}").sample(seq, k)


def test_synset_records_equal_nltks(both):
    wn, tx, synsets = both
    ix = tx.index
    assert ix.count == 117659
    for s in _sample(synsets, 400, "records"):
        name = s.name()
        i = ix.synset_id(name)
        assert ix.names[i] == name
        sense = tx.sense(name)
        assert (sense.pos, sense.lemmas, sense.definition, sense.lexname) == (
            _pos(s.pos()), tuple(s.lemma_names()), s.definition(), s.lexname()), name
        assert ix.pos(i) == s.pos()
        # nltk 3.10 returns related synsets in set order; ours are sorted by name.
        assert tx.hypernyms(name) == tuple(
            sorted(h.name() for h in s.hypernyms()) + sorted(h.name() for h in s.instance_hypernyms()))
        assert tx.hyponyms(name) == {h.name() for h in s.hyponyms() + s.instance_hyponyms()}
        assert (tx.depth(name), tx.depth(name, longest=False)) == (s.max_depth(), s.min_depth())
        assert ix.lemma_counts(i) == [lem.count() for lem in s.lemmas()], name
        assert tx.hypernym_closure(name) == {s.name()} | {h.name() for h in s.closure(
            lambda x: x.hypernyms() + x.instance_hypernyms())}
    for s in _sample(synsets, 100, "paths"):
        assert set(tx.hypernym_paths(s.name())) == {tuple(x.name() for x in p) for p in s.hypernym_paths()}


def test_words_and_names_resolve_as_in_nltk(both):
    wn, tx, _ = both
    words = sorted(wn.all_lemma_names())
    inflected = ["cups", "eggs", "using", "geese", "better", "running", "tea bags", "Dogs", "axes",
                 "went", "glasses", "mice", "boxes", "knives", "fried", "ate", "stopped", "best"]
    for w in _sample(words, 300, "words") + inflected:
        key = w.strip().replace(" ", "_")
        for p in (None, "n", "v", "a", "r"):
            expected = []
            for s in wn.synsets(key):
                if (p is None or _pos(s.pos()) == p) and s.name() not in expected:
                    expected.append(s.name())
            assert [s.name for s in tx.senses(w, pos=p)] == expected, (w, p)
        for p in "nvar":
            assert tx.index.morphy(key.lower(), p) == wn._morphy(key.lower(), p), (w, p)
    for w in _sample(words, 200, "aliases"):
        for p in "nvasr":
            for k in (1, 2):
                name = f"{w}.{p}.{k:02d}"
                try:
                    expected = wn.synset(name).name()
                except Exception:
                    expected = None
                got = tx.canonical_name(name) if tx.has_synset(name) else None
                assert got == expected, name


def _pairs(synsets, k):
    by_pos = {}
    for s in synsets:
        by_pos.setdefault(s.pos(), []).append(s)
    rng = random.Random(f"{SEED}-pairs")
    pairs = [(rng.choice(by_pos[p]), rng.choice(by_pos[p])) for p, n in
             (("n", k), ("v", k), ("a", k // 10), ("s", k // 10), ("r", k // 10)) for _ in range(n)]
    assert all(len(by_pos[p]) > 20 for p in "nvasr")
    pairs += [(rng.choice(synsets), rng.choice(synsets)) for _ in range(k // 4)]
    # near pairs: a synset with its hypernym, a sibling, itself
    for s in rng.sample(by_pos["n"], k // 4) + rng.sample(by_pos["v"], k // 4):
        hs = s.hypernyms() + s.instance_hypernyms()
        pairs.append((s, s))
        if hs:
            h = sorted(hs)[0]
            pairs += [(s, h), (h, s)]
            pairs.append((s, rng.choice(sorted(h.hyponyms() + h.instance_hyponyms()))))
    return pairs


def test_similarity_and_common_hypernyms_equal_nltks(both):
    _, tx, synsets = both
    g = tx.graph
    pairs = _pairs(synsets, 120)
    assert len(pairs) > 400
    verbs_rooted = 0
    for a, b in pairs:
        i, j = tx.index.synset_id(a.name()), tx.index.synset_id(b.name())
        for sr in (True, False):
            # exact equality: the same integers in the same formula
            assert g.wup(i, j, simulate_root=sr) == a.wup_similarity(b, simulate_root=sr), (a, b, sr)
            assert tx.wup_similarity(a.name(), b.name(), simulate_root=sr) == a.wup_similarity(b, simulate_root=sr)
            for min_depth in (True, False):
                assert tx.lowest_common_hypernyms(a.name(), b.name(), simulate_root=sr, use_min_depth=min_depth) == \
                    tuple(x.name() for x in a.lowest_common_hypernyms(b, simulate_root=sr, use_min_depth=min_depth))
            assert g.shortest_path_distance(i, j, simulate_root=sr) == a.shortest_path_distance(b, simulate_root=sr)
        both_verbs = a.pos() == "v" and b.pos() == "v"
        verbs_rooted += both_verbs and not (set(a.closure(lambda x: x.hypernyms())) | {a}) & (
            set(b.closure(lambda x: x.hypernyms())) | {b})
        assert tx.similarity(a.name(), b.name()) == float(a.wup_similarity(b, simulate_root=both_verbs) or 0.0)
        lch = a.lowest_common_hypernyms(b)
        assert tx.lowest_common_hypernym(a.name(), b.name()) == (lch[0].name() if lch else None)
        assert tx.path_length(a.name(), b.name()) == a.shortest_path_distance(b, simulate_root=False)
        assert tx.is_a(a.name(), b.name()) == (b in set(a.closure(
            lambda x: x.hypernyms() + x.instance_hypernyms())) | {a})
    assert verbs_rooted > 10  # the simulated verb root was exercised, not only nouns


def test_tagged_counts_equal_nltks(both):
    wn, tx, _ = both
    for w in ["serve", "cup", "run", "slice", "good", "well", "fast", "pan", "set", "water"]:
        for p in "nvar":
            expected = sum(lem.count() for f in tx.lemmas(w, pos=p) for s in wn.synsets(f, p)
                           for lem in s.lemmas() if lem.name().lower() == f)
            assert tx.tagged_count(w, pos=p) == expected, (w, p)


def test_antonyms_equal_nltks_lemma_antonyms(both):
    # every synset with an antonym in the sample (about 1 in 15), and a few known pairs
    wn, tx, synsets = both
    checked = 0
    for s in synsets:
        expected = tuple(sorted({a.synset().name() for lem in s.lemmas() for a in lem.antonyms()}))
        assert tx.antonyms(s.name()) == expected, s.name()
        checked += bool(expected)
    assert checked > 50
    assert tx.antonyms("switch_on.v.01") == ("switch_off.v.01",)
    assert tx.antonyms("empty.a.01") == ("full.a.01",)
