# llmhrl: `make install` once, then `make test`.
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: install test test-fast bench clean

install:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --upgrade "pip<27"
	$(BIN)/pip install -e ".[dev]"

test:
	$(BIN)/python -m pytest -q

test-fast:
	$(BIN)/python -m pytest -q -m "not slow"

bench:
	$(BIN)/python experiments/bench_option_env.py

clean:
	rm -rf runs multirun outputs .pytest_cache
