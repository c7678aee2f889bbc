# decalmaps: `make demo` renders the embedded demo, `make test` runs the tests.
# Both create the virtual environment (.venv) and, as root on Debian/Ubuntu without a Vulkan
# driver, install Mesa's software driver (lavapipe).

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
DECALMAPS_DATA ?= $(abspath ../shared/data)
# pytest processes (pytest-xdist; a test file stays in one process, so its fixtures are made once)
TEST_WORKERS ?= 2
export DECALMAPS_DATA

.PHONY: demo test lint vulkan venv clean bench-gpu docs

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $@

venv: $(BIN)/.installed

# the site's tools in the same environment (without the test extra, so a docs-only clone is quicker)
$(BIN)/.docs-installed: pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[docs]'
	touch $@

vulkan:
	@sh tools/ensure-vulkan.sh

demo: venv vulkan
	$(BIN)/decalmaps demo -o out/demo.png

lint: venv
	$(BIN)/ruff check src tests examples benchmarks
	$(BIN)/ruff format --check src tests examples benchmarks

test: venv vulkan lint
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

# On a machine with a GPU: Table 1 and a million decals at 1920x1080, both methods, in one run,
# then the scale grid beside PyVista (10^5..10^7 triangles, 10^4..10^6 decals, 720p..4K); under
# 5 minutes there. It first checks that the adapter is a GPU (BENCH_ALLOW_CPU=1 runs it anyway)
# and writes benchmarks/results/{table1-gpu,scale-gpu}.{json,md}.
bench-gpu: venv vulkan
	$(BIN)/python -m pip install -q -e '.[bench]' || echo "bench-gpu: PyVista not installed; the peer columns say so"
	$(BIN)/decalmaps bench gpu --frames 5 --runs 1
	$(BIN)/decalmaps bench scale --frames 5 --out benchmarks/results --gpu

# The site (docs/_build/html/index.html): the pages of docs/, the API reference, the gallery of
# examples/ run on this machine (those whose data are absent show their committed picture);
# warnings are errors. DECALMAPS_DOCS_QUICK=1 runs only the examples that need no data (as CI does).
docs: $(BIN)/.docs-installed vulkan
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs docs/_build/html
	@echo "open docs/_build/html/index.html"

clean:
	rm -rf $(VENV) out .pytest_cache docs/_build docs/auto_examples
