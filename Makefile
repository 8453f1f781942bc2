# mlnplan — `make test` sets everything up on a fresh Debian machine and runs the tests.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: test setup system-packages repl eval bench clean wheel peer-setup bench-peer kb

test: setup
	$(PY) -m pytest -q -p no:cacheprovider

setup: system-packages $(STAMP)

# WordNet 3.0 from Debian when nltk's own data is absent; needs root (CI runs as root).
system-packages:
	@if [ -d /usr/share/wordnet ] || [ -d "$$HOME/nltk_data/corpora/wordnet" ]; then :; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
		echo "installing WordNet 3.0 (Debian: wordnet-base wordnet-sense-index)"; \
		(apt-get install -y -qq wordnet-base wordnet-sense-index >/dev/null 2>&1 || \
		 (apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq wordnet-base wordnet-sense-index >/dev/null)) ; \
	else \
		echo "WordNet not found; WordNet tests will be skipped. Install it with:"; \
		echo "    sudo apt-get install wordnet-base wordnet-sense-index"; \
		echo "or: $(PY) -c \"import nltk; nltk.download('wordnet')\""; \
	fi

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	touch $(STAMP)

# The dialogue on the built-in household knowledge and kitchen workspace (ARGS=... passes
# options, e.g. ARGS="--world examples/plans/breakfast.json"); what it learns is kept in
# $XDG_DATA_HOME/mlnplan/learned.sheets.
repl: setup
	$(VENV)/bin/mlnplan repl $(ARGS)

# Full evaluations (need ../shared/data; DATA=... points elsewhere): RSS 2015 Tables I and II,
# the instruction parser's coverage on the CoRL 2018 instruction sheets, and CoRL 2018 Table 1
# (benchmarks/results/plans.md).
DATA ?= ../shared/data
eval: setup
	$(PY) benchmarks/eval_commands.py --data $(DATA) --out benchmarks/results
	$(PY) benchmarks/instructions_coverage.py --data $(DATA)
	$(PY) benchmarks/eval_plans.py --out benchmarks/results

# The plan model's learned weights (kb/household.learned.mln), learned from corpora/howtos by
# the engine's pseudo-likelihood learner, part by part; seeded, so the file is regenerated bit
# for bit (tests/test_plans_learned.py checks the training-data digests in its header).
kb: setup
	$(PY) -m mlnplan.plans.training --seed 0 -o kb/household.learned.mln

# every benchmarks/*.py with a bench() function; the summary (one table + plot) is
# benchmarks/results/summary.md / summary.png. A peer venv that is absent is skipped with a note.
bench: setup
	$(PY) benchmarks/run.py

# The peers in their own venvs, for the side-by-side benchmarks: pracmln 1.2.4 (.venv-peer/)
# and ProbLog 2 (.venv-problog/).
peer-setup:
	bash benchmarks/peers/setup_pracmln.sh
	bash benchmarks/peers/setup_problog.sh
	bash benchmarks/peers/setup_wfomc.sh

bench-peer: setup
	$(PY) benchmarks/peer_pracmln.py --out benchmarks/results

wheel: setup
	$(PY) -m build --wheel --outdir dist

clean:
	rm -rf $(VENV) dist build *.egg-info
