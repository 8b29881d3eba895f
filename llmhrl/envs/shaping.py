"""Sub-task reward shaping (the paper's "Shaped HRL" baseline).

Wraps a task whose unwrapped env reports ``subtasks_done()`` (declared next to each task) and
adds ``reward`` each time the number of completed sub-tasks exceeds its highest value so far in
the episode, so a sub-task undone and redone pays once.
"""

from __future__ import annotations

import gymnasium as gym


class SubtaskShaping(gym.Wrapper):
    def __init__(self, env: gym.Env, reward: float = 0.1):
        super().__init__(env)
        if not hasattr(env.unwrapped, "subtasks_done"):
            raise ValueError(f"{env.unwrapped.__class__.__name__} declares no subtasks_done(); "
                             f"it cannot be shaped")
        self.bonus, self._best = float(reward), 0

    def reset(self, **kwargs):
        out = self.env.reset(**kwargs)
        self._best = self.env.unwrapped.subtasks_done()
        return out

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        done = self.env.unwrapped.subtasks_done()
        if done > self._best:
            r += self.bonus * (done - self._best)
            self._best = done
        return obs, r, term, trunc, info
