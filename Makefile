# skillpaper: build, test and benchmark entry points.
#   make venv   create .venv with exactly the locked packages (uv.lock), [test,book] extras
#   make lock   re-resolve uv.lock from pyproject.toml (UPGRADE=1: newest versions allowed)
#   make lock-check  fail if uv.lock is out of date with pyproject.toml
#   make test   lint + format check + unit tests + every notebook under nbmake (smoke scale),
#               on JOBS cores (pytest-xdist; the book's smoke runs computed first, in parallel)
#   make book   build the executed Jupyter Book at paper scale into _build/html: the book's
#               runs first (one parallel sweep on JOBS cores), then the notebooks (JOBS at
#               once, into jupyter-book's execution cache), then Sphinx on JOBS cores, which
#               only reads
#   make bench  run the benchmarks, then report the book's run cost (runs, CPU s, wall on N cores)
#   make clean  remove build and cache artefacts (keeps .venv); distclean also removes .venv

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/install.stamp

# uv installs the lock. The one on PATH is used; without one, pip installs this version into
# a tools venv (.tools), so a machine with only Python 3.11+ can run every target.
UV_VERSION := 0.13.15
TOOLS      := .tools
UV         ?= $(or $(shell command -v uv 2>/dev/null),$(TOOLS)/bin/uv)
# uv builds the environment with $(PYTHON), never a downloaded interpreter.
UV_FLAGS   := --no-python-downloads
export UV_PROJECT_ENVIRONMENT := $(VENV)

# numba does not notice edits to the helpers it inlines from other modules, so compiled
# kernels are kept per version of the engine's source: a change to any file of
# skillpaper/engine/ gives a fresh, empty cache directory (older ones are removed by
# make test). A NUMBA_CACHE_DIR set in the environment is used as it is.
ENGINE_FP := $(shell find skillpaper/engine -name '*.py' | LC_ALL=C sort | xargs cat | sha256sum | cut -c1-16)
NUMBA_CACHE_ROOT := $(CURDIR)/.numba_cache
export NUMBA_CACHE_DIR ?= $(NUMBA_CACHE_ROOT)/engine-$(ENGINE_FP)

# Cores of the parallel steps: pytest-xdist workers, processes of the book's run sweep and
# of the notebooks' execution. --dist loadgroup: the tests that share a module-scoped fixture
# run on one worker (tests/conftest.py groups them), so it is computed once, not per worker.
# JOBS=1 runs everything in one process, one test after another.
JOBS ?= $(shell nproc 2>/dev/null || echo 1)
XDIST := $(if $(filter-out 1,$(JOBS)),-n $(JOBS) --dist loadgroup,-p no:xdist)

.PHONY: venv lock lock-check test book browser-test bench clean distclean

venv: $(STAMP)

$(TOOLS)/bin/uv:
	$(PYTHON) -m venv $(TOOLS)
	$(TOOLS)/bin/python -m pip install --quiet "uv==$(UV_VERSION)"

# Exactly the locked set, the package itself editable; packages not in the lock are removed.
# --locked refuses a uv.lock that is out of date with pyproject.toml (run `make lock`).
# Redone only when pyproject.toml or uv.lock changes (or the venv is missing).
# The packages' bytecode is compiled once here, on every core, except their own test suites
# (a third of the source, never imported by skillpaper): uv's --compile-bytecode compiles
# everything and costs a third more CPU. Without .pyc files every process would compile
# what it imports again when PYTHONDONTWRITEBYTECODE is set.
$(STAMP): pyproject.toml uv.lock | $(UV)
	$(UV) sync $(UV_FLAGS) --locked --all-extras --python $(PYTHON)
	$(PY) -m compileall -q -j 0 -x '/tests?/' \
		"$$($(PY) -c 'import sysconfig; print(sysconfig.get_path("purelib"))')" > /dev/null
	touch $@

lock: | $(UV)
	$(UV) lock $(UV_FLAGS) --python $(PYTHON) $(if $(UPGRADE),--upgrade)

lock-check: | $(UV)
	$(UV) lock $(UV_FLAGS) --python $(PYTHON) --check

test: venv
	@find $(NUMBA_CACHE_ROOT) -mindepth 1 -maxdepth 1 \
		! -name 'engine-$(ENGINE_FP)' -exec rm -rf {} + 2>/dev/null || true
	@echo "NUMBA_CACHE_DIR=$$NUMBA_CACHE_DIR"
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	SKILLPAPER_SCALE=smoke $(PY) -m skillpaper.book --workers $(JOBS)
	@# The notebooks run after the unit tests, not beside them: run side by side, the tests
	@# that time a signal's effect (Ctrl-C, interrupted execution) become unreliable.
	SKILLPAPER_SCALE=smoke $(PY) -m pytest $(XDIST) tests
	@if [ -n "$$(find book -name '*.ipynb' -not -path '*/.ipynb_checkpoints/*' 2>/dev/null)" ]; then \
		echo "SKILLPAPER_SCALE=smoke SKILLPAPER_BOOK_RUNS_STRICT=1 $(PY) -m pytest $(XDIST) --nbmake --nbmake-timeout=600 book"; \
		SKILLPAPER_SCALE=smoke SKILLPAPER_BOOK_RUNS_STRICT=1 $(PY) -m pytest $(XDIST) --nbmake --nbmake-timeout=600 book; \
	else \
		echo "no notebooks under book/ yet: skipping nbmake"; \
	fi

# The execution cache of jupyter-book is keyed by the notebooks' code only: when the
# package's source (its .py files, and the .md files that hold the verdicts' words) or the
# locked packages change, it is dropped so that no page shows results of older code. The
# book's runs are computed first, all at once on JOBS cores (skillpaper.book.book_runs); in
# strict mode a page that asks for any other run fails. Then the notebooks the execution
# cache lacks are executed into it, JOBS at once (skillpaper.book.book_execute; a failing
# notebook stops the build here), and Sphinx only reads them (the Data page,
# `execution_mode: force`, is still executed by Sphinx), in JOBS processes:
# skillpaper.book.book_html is `jupyter-book build . -W --keep-going` with Sphinx's jobs.
book: venv
	@fp=$$( { find skillpaper -name "*.py" -o -name "*.md" | LC_ALL=C sort | xargs cat; cat uv.lock; } | sha256sum | cut -c1-16); \
	if [ "$$(cat _build/.package_fingerprint 2>/dev/null)" != "$$fp" ]; then \
		echo "package source or uv.lock changed: dropping the execution cache and the doctrees"; \
		rm -rf _build/.jupyter_cache _build/.doctrees _build/jupyter_execute; \
	fi; \
	echo "SKILLPAPER_SCALE=paper $(PY) -m skillpaper.book --workers $(JOBS)"; \
	SKILLPAPER_SCALE=paper $(PY) -m skillpaper.book --workers $(JOBS) && \
	echo "SKILLPAPER_SCALE=paper SKILLPAPER_BOOK_RUNS_STRICT=1 $(PY) -m skillpaper.book.book_execute --workers $(JOBS)" && \
	SKILLPAPER_SCALE=paper SKILLPAPER_BOOK_RUNS_STRICT=1 $(PY) -m skillpaper.book.book_execute --workers $(JOBS) && \
	echo "SKILLPAPER_SCALE=paper SKILLPAPER_BOOK_RUNS_STRICT=1 $(PY) -m skillpaper.book.book_html --workers $(JOBS)" && \
	SKILLPAPER_SCALE=paper SKILLPAPER_BOOK_RUNS_STRICT=1 $(PY) -m skillpaper.book.book_html --workers $(JOBS) && \
	echo "$$fp" > _build/.package_fingerprint

# Needs the built book and Debian's chromium (installed by .ci/run).
browser-test: venv
	$(PY) -m pytest tests_browser -v

bench: venv
	$(PY) -m benchmarks
	SKILLPAPER_SCALE=paper $(PY) -m benchmarks.book_cost --workers $(JOBS)

clean:
	rm -rf _build .pytest_cache .ruff_cache .hypothesis .numba_cache .skillpaper_cache
	rm -rf *.egg-info benchmarks/out
	find . -path ./$(VENV) -prune -o \
		\( -name __pycache__ -o -name .ipynb_checkpoints \) -type d -print0 | xargs -0 -r rm -rf

distclean: clean
	rm -rf $(VENV) $(TOOLS)
