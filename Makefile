# Two entry points for a fresh clone: `make demo` and `make test`; `make docs` builds the documentation.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.docs-installed

.PHONY: demo test test-slow test-fast bench docs docs-deps clean

$(STAMP): pyproject.toml
	@echo "== first run: creating $(VENV) and installing cdpr (editable) with numpy, scipy, matplotlib, PyYAML"
	@echo "== and the test extra (pytest, pytest-xdist, hypothesis, highspy, dask, numba) from PyPI; a few minutes on a small machine"
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	@echo "== compiling the numba kernels into their cache (once, about half a minute)"
	$(BIN)/python -m cdpr._numba
	@echo "== installed into $(VENV)"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/cdpr demo --out cdpr-demo --force

# The suite without the large randomized runs (marked slow); those are `make test-slow`. One
# pytest-xdist worker per core, each test file on one worker (a file's module fixtures, such as
# the one demo run of tests/test_demo.py, are computed once), the files in collection order:
# tests/conftest.py collects the longest first, so the run does not end on one long file.
# Bytecode is written (into the git-ignored __pycache__ folders) even where the environment sets
# PYTHONDONTWRITEBYTECODE: otherwise every worker, and every `python -m cdpr` a test starts,
# compiles the package and the rewritten test modules again (about 6 s per worker at collection).
test: $(STAMP)
	PYTHONDONTWRITEBYTECODE= $(BIN)/python -m pytest -q -m 'not slow' -n auto --dist loadfile --no-loadscope-reorder

# The large randomized cross-checks, each test named as it runs, and the property tests of
# `make test` on fresh examples: hypothesis's 'random' profile (tests/conftest.py) with a new
# seed each run, printed first; `CDPR_SEED=N make test-slow` repeats a run.
test-slow: $(STAMP)
	@seed=$${CDPR_SEED:-$$($(BIN)/python -c 'import secrets; print(secrets.randbelow(2**32))')}; \
	echo "== hypothesis seed $$seed (CDPR_SEED=$$seed make test-slow draws the same examples)"; \
	CDPR_HYPOTHESIS_PROFILE=random $(BIN)/python -m pytest -v -m 'slow or hypothesis' --hypothesis-seed=$$seed

# Kept for scripts that call it: the same as `make test`.
test-fast: test

BENCH_STAMP := $(VENV)/.bench-installed

$(BENCH_STAMP): $(STAMP) pyproject.toml
	@echo "== installing the bench extra (toppra, the time-optimal peer) into $(VENV)"
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(BENCH_STAMP)

# The speed figures of BENCHMARKS.md, with the external peers installed.
bench: $(BENCH_STAMP)
	$(BIN)/python benchmarks/run.py

$(DOCS_STAMP): $(STAMP) pyproject.toml
	@echo "== installing the docs extra (Sphinx, numpydoc, MyST, an offline MathJax) into $(VENV)"
	$(BIN)/python -m pip install --quiet -e '.[test,docs]'
	touch $(DOCS_STAMP)

# Sphinx, numpydoc, MyST and sphinx-mathjax-offline: with them installed, `make test` also builds the docs (tests/test_docs.py).
docs-deps: $(DOCS_STAMP)

# The pages of docs/ and the API reference from the docstrings; any warning fails the build.
docs: $(DOCS_STAMP)
	MPLBACKEND=Agg $(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html
	@echo "open docs/_build/html/index.html"

clean:
	rm -rf $(VENV) cdpr-demo docs/_build
