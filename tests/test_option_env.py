"""The option environment's SMDP reward and duration against a hand computation."""

from llmhrl.envs import make_task
from llmhrl.skills.minigrid import minigrid_skills, plan_to_face
from llmhrl.skills.option_env import OptionEnv


def test_discounted_return_and_duration_by_hand():
    gamma = 0.9
    env = OptionEnv(make_task("unlock_reach"), minigrid_skills(), gamma=gamma)
    for seed in range(10):
        env.reset(seed=seed)
        u, lib = env.unwrapped, env.library.index
        c = u.door.color
        env.step(lib[f"pick:{c}:key"])
        env.step(lib[f"unlock:{c}:door"])
        g = u.goal_obj
        k = len(plan_to_face(u, {tuple(g.cur_pos)}))
        before = env.env_steps
        _, R, term, _, info = env.step(lib[f"goto:{g.color}:{g.type}"])
        # reward 1 arrives on the k-th primitive step: R = gamma ** (k - 1)
        assert term and info["duration"] == k and env.env_steps - before == k
        assert abs(R - gamma ** (k - 1)) < 1e-9


def test_failed_skill_costs_one_step_and_traj_keeps_last_two_successes():
    env = OptionEnv(make_task("unlock_reach"), minigrid_skills())
    env.reset(seed=0)
    u, lib = env.unwrapped, env.library.index
    c = u.door.color
    _, R, _, _, info = env.step(lib[f"unlock:{c}:door"])
    assert info["status"] == "failure" and info["duration"] == 1 and R == 0
    assert env.l_traj == ""
    env.step(lib[f"pick:{c}:key"])
    env.step(lib[f"unlock:{c}:door"])
    assert env.l_traj == f"pick:{c}:key, unlock:{c}:door"
    obs = env._observe(env._obs)
    assert list(obs["last_skills"]) == [lib[f"pick:{c}:key"], lib[f"unlock:{c}:door"]]


def test_max_decisions_truncates():
    env = OptionEnv(make_task("unlock_reach"), minigrid_skills(), max_decisions=3)
    env.reset(seed=0)
    bad = env.library.index["drop"]
    outs = [env.step(bad) for _ in range(3)]
    assert [o[3] for o in outs] == [False, False, True]


def test_option_env_from_an_older_checkpoint_gets_its_trajectory_words():
    """An env pickled before skills reported outcomes (no ``traj_words``) still loads."""
    import pickle

    from llmhrl.envs import make_task
    from llmhrl.skills.minigrid import minigrid_skills
    from llmhrl.skills.option_env import OptionEnv

    env = OptionEnv(make_task("unlock_reach"), minigrid_skills())
    env.reset(seed=0)
    env.traj = [env.library.index["pick:green:key"]]
    state = env.__dict__.copy()
    del state["traj_words"]
    old = OptionEnv.__new__(OptionEnv)
    old.__setstate__(pickle.loads(pickle.dumps(state)))
    assert old.l_traj == "pick:green:key"
