# llmhrl: `make install` once, then `make test`.
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: install test test-fast bench reproduce-figures prior-quality clean

# make reproduce-figures            the paper's MiniGrid comparison, offline language-model prior
#                                   (minilm) and the simulated prior at a 10% error rate
# make reproduce-figures FAST=1     a few-minute version (tiny budgets, 2 seeds)
# make reproduce-figures PRIOR=openai   (or local / replay, with their prior.* settings in ARGS)
PRIOR ?=
ARGS ?=
EXP := $(if $(FAST),fig_minigrid_fast,fig_minigrid)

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

reproduce-figures:
ifeq ($(PRIOR),)
	$(BIN)/llmhrl train -m experiment=$(EXP) prior=minilm $(ARGS)
	$(BIN)/llmhrl train -m experiment=$(EXP) prior=simulated prior.error_rate=0.1 $(ARGS)
else
	$(BIN)/llmhrl train -m experiment=$(EXP) prior=$(PRIOR) $(ARGS)
endif
	$(BIN)/llmhrl plot multirun/$(EXP) --out figures/$(EXP)

prior-quality:
	$(BIN)/llmhrl train -m experiment=prior_quality $(ARGS)
	$(BIN)/llmhrl plot multirun/prior_quality --out figures/prior_quality

clean:
	rm -rf runs multirun outputs .pytest_cache
