# llmhrl: `make install` once, then `make test`.
PY ?= python3
VENV ?= .venv
BIN := $(VENV)/bin

.PHONY: install test test-fast bench reproduce-figures prior-quality pretrain-skills clean

# make reproduce-figures            the paper's MiniGrid, Crafter and SkillHack comparisons, offline
#                                   language-model prior (minilm) and the simulated prior at a
#                                   10% error rate
# make reproduce-figures FAST=1     a few-minute version (tiny budgets, 2 seeds)
# make reproduce-figures FIGS=fig_crafter   one figure only
# make reproduce-figures PRIOR=openai   (or local / replay, with their prior.* settings in ARGS)
PRIOR ?=
ARGS ?=
SUFFIX := $(if $(FAST),_fast,)
# one sweep preset per figure of the paper (conf/experiment/)
FIGS ?= fig_minigrid fig_crafter fig_skillhack fig_uarm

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
	$(BIN)/llmhrl bench --task make_stone_pickaxe

reproduce-figures:
	@for fig in $(FIGS); do exp=$${fig}$(SUFFIX); \
	  if [ -z "$(PRIOR)" ]; then \
	    $(BIN)/llmhrl train -m experiment=$$exp prior=minilm $(ARGS) || exit 1; \
	    $(BIN)/llmhrl train -m experiment=$$exp prior=simulated prior.error_rate=0.1 $(ARGS) || exit 1; \
	  else \
	    $(BIN)/llmhrl train -m experiment=$$exp prior=$(PRIOR) $(ARGS) || exit 1; \
	  fi; \
	  $(BIN)/llmhrl plot multirun/$$exp --out figures/$$exp || exit 1; \
	done

# retrain the shipped skill weights (llmhrl/skills/weights/<env>) from scratch
pretrain-skills:
	$(BIN)/llmhrl skills pretrain env=minigrid train.force=true --ship llmhrl/skills/weights/minigrid $(ARGS)
	$(BIN)/llmhrl skills pretrain env=crafter train.force=true --ship llmhrl/skills/weights/crafter $(ARGS)

prior-quality:
	$(BIN)/llmhrl train -m experiment=prior_quality $(ARGS)
	$(BIN)/llmhrl plot multirun/prior_quality --out figures/prior_quality

clean:
	rm -rf runs multirun outputs .pytest_cache
