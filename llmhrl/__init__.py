"""llmhrl: LLM-augmented hierarchical agents (Prakash, Oates, Mohsenin, 2023).

Layers, each in its own package, wired together only by :mod:`llmhrl.runner`:

- :mod:`llmhrl.envs`     environments and their tasks (goal text, success, oracle plan)
- :mod:`llmhrl.skills`   temporally extended skills and the option (high-level) environment
- :mod:`llmhrl.priors`   the LLM prior ``p_CS = log_softmax(F)``: prompts and providers
- :mod:`llmhrl.learners` high-level learners (PPO on TorchRL) and the lambda schedule
- :mod:`llmhrl.runner`   config -> built parts -> training loop -> run directory
- :mod:`llmhrl.analysis` metrics -> tables and figures
"""

__version__ = "0.1.0"

# ``import llmhrl`` makes ``gym.make("llmhrl/UnlockReach-v0")`` work, as ``import minigrid`` does
# for MiniGrid's ids. Registration names entry points as strings: no task module, and nothing of
# torch, is imported until an environment is made.
from llmhrl.envs import register_all as _register_all  # noqa: E402

_register_all()


def train(overrides=(), out=None, config_dir=None) -> dict:
    """Train one run, as ``llmhrl train <overrides>`` does; returns its evaluation (:mod:`llmhrl.api`)."""
    from llmhrl.api import train as _train

    return _train(overrides, out=out, config_dir=config_dir)


def compose(overrides=(), config_dir=None):
    """The config that ``llmhrl train <overrides>`` would train (:mod:`llmhrl.api`)."""
    from llmhrl.api import compose as _compose

    return _compose(overrides, config_dir=config_dir)
