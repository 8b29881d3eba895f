"""Skills under a partly-oracle high level (a probe, not a test).

A high level that calls the oracle's next sub-task with probability ``p`` and a random skill
of the library otherwise, run over fresh episodes with one skill library: task success,
primitive steps per episode, the calls that ran out of their step budget (per skill verb
and object) and, in Crafter, the episodes that ended in the player's death. It stands in for a
high level part way through training, so it tells what a library costs the high level per
episode; the training runs are what decide.

    python experiments/skill_probe.py [env] [task] [p] [episodes] [overrides ...]
    python experiments/skill_probe.py minigrid key_corridor_v1 0.6 150 skills=learned
    python experiments/skill_probe.py minigrid key_corridor_v1 0.6 150 skills=learned skills.escape=null
"""

import collections
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from llmhrl.runner import build  # noqa: E402
from llmhrl.runner.evaluate import oracle_policy  # noqa: E402
from llmhrl.runner.prior_tools import compose_cfg  # noqa: E402
from llmhrl.skills.base import SkillStatus  # noqa: E402


def probe(env_name: str, task: str, p: float, episodes: int, overrides: list[str]) -> dict:
    cfg = compose_cfg([f"env={env_name}", f"task={task}", *overrides])
    env = build.option_env(cfg, shaped=False)
    lib = env.library
    rng = np.random.default_rng(0)
    success, steps, budget, deaths = [], [], collections.Counter(), 0
    for ep in range(episodes):
        env.reset(seed=1000 + ep)
        done, k = False, 0
        while not done:
            a = oracle_policy(None, env) if rng.random() < p else int(rng.integers(env.n_actions))
            _, _, term, trunc, info = env.step(a)
            if info["status"] == SkillStatus.BUDGET.value:
                d = lib.descriptions[a].split(":")
                budget[f"{d[0]}:{d[-1]}"] += 1
            k += info["duration"]
            done = term or trunc
        success.append(info["success"])
        steps.append(k)
        player = getattr(env.env.unwrapped, "player", None)  # Crafter's
        deaths += int(player is not None and player.health <= 0)
    return {"success": float(np.mean(success)), "steps_per_episode": float(np.mean(steps)),
            "budget_exhausted": sum(budget.values()), "by_skill": dict(budget), "deaths": deaths}


if __name__ == "__main__":
    args = sys.argv[1:]
    env_name = args[0] if args else "minigrid"
    task = args[1] if len(args) > 1 else "key_corridor_v1"
    p = float(args[2]) if len(args) > 2 else 0.6
    episodes = int(args[3]) if len(args) > 3 else 150
    overrides = args[4:] or ["skills=learned"]
    r = probe(env_name, task, p, episodes, overrides)
    print(f"{env_name} {task} p={p} {' '.join(overrides)}: success {r['success']:.3f}, "
          f"{r['steps_per_episode']:.1f} primitive steps per episode, "
          f"{r['budget_exhausted']} budget-exhausted calls {r['by_skill']}, {r['deaths']} deaths")
