# Everything sets itself up from nothing: a virtual environment in .venv with the project and
# its test extras installed (re-installed when pyproject.toml changes).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
READY  := $(VENV)/.installed

.PHONY: demo test lint golden bench clean

$(READY): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(READY)

## make demo: the mission's example, writing out/mecanum.csv, .png and .gif
demo: $(READY)
	$(BIN)/wheelsim info robots/mecanum.yaml
	$(BIN)/wheelsim run robots/mecanum.yaml --omega 1.5,-1.5,1.5,-1.5 --out out

# The browser test (tests/test_html.py) drives Debian's Chromium through its chromedriver:
# installed with apt when missing and we are root (as CI is); without them the browser tests
# fail, saying why (under CI and everywhere else: they never skip).
BROWSER := /usr/bin/chromedriver
$(BROWSER):
	@if [ "$$(id -u)" = 0 ]; then \
	  apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium chromium-driver; \
	else echo "make: not root, so not installing chromium chromium-driver (the browser test needs them)"; fi

## make test: the linters (ruff, mypy --strict on wheelsim/), then the whole suite
test: $(READY) $(BROWSER) lint
	$(BIN)/python -m pytest

## make lint: ruff and mypy (strict on wheelsim/)
lint: $(READY)
	$(BIN)/ruff check wheelsim wheelsim_start.py tests bench
	$(BIN)/mypy

## make golden: rewrite tests/golden/ from the current CLI (review the diff like code)
golden: $(READY)
	$(BIN)/python -m tests.golden_cases

## make bench: speed of integration, pictures, start-up and drift studies on this machine
bench: $(READY)
	$(BIN)/python bench/bench_startup.py
	$(BIN)/python bench/bench_integrate.py
	$(BIN)/python bench/bench_pictures.py
	$(BIN)/python bench/bench_outputs.py
	$(BIN)/python bench/bench_odometry.py
	$(BIN)/python bench/bench_limits.py

clean:
	rm -rf $(VENV) out .pytest_cache .hypothesis
