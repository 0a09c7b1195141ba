# skillpaper: build, test and benchmark entry points.
#   make venv   create .venv and install the package with [test,book] extras
#   make test   lint + format check + unit tests + every notebook under nbmake (smoke scale)
#   make book   build the executed Jupyter Book at paper scale into _build/html
#   make bench  run the benchmarks
#   make clean  remove build and cache artefacts (keeps .venv); distclean also removes .venv

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/install.stamp

# numba does not notice edits to the helpers it inlines from other modules, so compiled
# kernels are kept per version of the engine's source: a change to any file of
# skillpaper/engine/ gives a fresh, empty cache directory (older ones are removed by
# make test). A NUMBA_CACHE_DIR set in the environment is used as it is.
ENGINE_FP := $(shell find skillpaper/engine -name '*.py' | LC_ALL=C sort | xargs cat | sha256sum | cut -c1-16)
NUMBA_CACHE_ROOT := $(CURDIR)/.numba_cache
export NUMBA_CACHE_DIR ?= $(NUMBA_CACHE_ROOT)/engine-$(ENGINE_FP)

.PHONY: venv test book browser-test bench clean distclean

venv: $(STAMP)

# Redone only when pyproject.toml changes (or the venv is missing).
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip
	$(PY) -m pip install -e ".[test,book]"
	touch $@

test: venv
	@find $(NUMBA_CACHE_ROOT) -mindepth 1 -maxdepth 1 \
		! -name 'engine-$(ENGINE_FP)' -exec rm -rf {} + 2>/dev/null || true
	@echo "NUMBA_CACHE_DIR=$$NUMBA_CACHE_DIR"
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	SKILLPAPER_SCALE=smoke $(PY) -m pytest tests
	@if [ -n "$$(find book -name '*.ipynb' -not -path '*/.ipynb_checkpoints/*' 2>/dev/null)" ]; then \
		echo "SKILLPAPER_SCALE=smoke $(PY) -m pytest --nbmake --nbmake-timeout=600 book"; \
		SKILLPAPER_SCALE=smoke $(PY) -m pytest --nbmake --nbmake-timeout=600 book; \
	else \
		echo "no notebooks under book/ yet: skipping nbmake"; \
	fi

# The execution cache of jupyter-book is keyed by the notebooks' code only: when the
# package's source changes, it is dropped so that no page shows results of older code.
book: venv
	@fp=$$(find skillpaper -name "*.py" | LC_ALL=C sort | xargs cat | sha256sum | cut -c1-16); \
	if [ "$$(cat _build/.package_fingerprint 2>/dev/null)" != "$$fp" ]; then \
		echo "package source changed: dropping the execution cache and the doctrees"; \
		rm -rf _build/.jupyter_cache _build/.doctrees _build/jupyter_execute; \
	fi; \
	echo "SKILLPAPER_SCALE=paper $(VENV)/bin/jupyter-book build . -W --keep-going"; \
	SKILLPAPER_SCALE=paper $(VENV)/bin/jupyter-book build . -W --keep-going && \
	echo "$$fp" > _build/.package_fingerprint

# Needs the built book and Debian's chromium (installed by .ci/run).
browser-test: venv
	$(PY) -m pytest tests_browser -v

bench: venv
	$(PY) -m benchmarks

clean:
	rm -rf _build .pytest_cache .ruff_cache .hypothesis .numba_cache .skillpaper_cache
	rm -rf *.egg-info benchmarks/out
	find . -path ./$(VENV) -prune -o \
		\( -name __pycache__ -o -name .ipynb_checkpoints \) -type d -print0 | xargs -0 -r rm -rf

distclean: clean
	rm -rf $(VENV)
