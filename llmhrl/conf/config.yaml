# llmhrl: one run = env + task + method + prior + learner + logger.
# Every group below is a menu (see `llmhrl train --help`); override any field on the command line.
defaults:
  # the typed schema of the run (llmhrl/schema.py): seed, train and eval are typed and checked
  - /schema/run@_here_
  - env: minigrid
  - task: unlock_reach
  - method: llmxhrl
  - prior: minilm
  - learner: ppo
  - skills: planner
  # settings of one task on one skill library, merged when both are chosen (Hydra's specialized
  # config): conf/_task_skills/<task>_<skills>.yaml, e.g. make_stone_pickaxe_learned
  - optional _task_skills: ${task}_${skills}
  # settings of one prior on one env, merged the same way: conf/_env_prior/<env>_<prior>.yaml (the
  # answer map chosen per env for prior=smollm, docs/priors.md)
  - optional _env_prior: ${env}_${prior}
  # and of one learner on one env: conf/_env_learner/<env>_<learner>.yaml (Crafter's discount)
  - optional _env_learner: ${env}_${learner}
  - logger: jsonl
  - _self_
  - experiment: null   # presets in conf/experiment/: llmhrl train -m experiment=fig_minigrid
  - override hydra/launcher: joblib   # sweeps run one job per local core (hydra.launcher.n_jobs=N)

seed: 0

train:
  env_steps: ${oc.select:task.env_steps,null}   # total budget in PRIMITIVE environment steps (figures' x-axis)
  episodes: ${oc.select:task.episodes,null}     # budget in episodes of learner=qlearning (the uArm tasks)
  device: auto                   # the learner's: auto (a GPU where torch sees one) | cpu | cuda
  torch_threads: auto            # auto: all cores for one run, cores // n_jobs in a joblib sweep
  checkpoint_every: 5            # iterations between checkpoints (resume point) ...
  checkpoint_interval_s: 30      # ... and at least this many seconds apart (0: every checkpoint_every);
                                 # the last iteration always writes one. Results do not depend on it.
  progress: true                 # a tqdm bar on a terminal; elsewhere a plain line per 5% or 30 s
  force: false                   # retrain even if eval.json exists

eval:
  episodes: 100                  # fresh seeded layouts, lambda = 0, no prior built
  greedy: false                  # sample from pi (argmax can repeat a failing skill forever)
  batch: 16                      # episodes run side by side (one forward per step); results do not
                                 # depend on it: episode k has its own layout seed and generator
  every: 0                       # during training, evaluate the deployed policy (lambda 0, no prior)
                                 # every this many primitive steps: eval_success in metrics.jsonl;
                                 # 0: at the end only. Training does not depend on it.
  every_episodes: 20             # episodes of each of those evaluations (the final eval's first ones)

hydra:
  run:
    # skills=learned, learner=impala|qlearning add -learned, -impala, -qlearning to the method
    dir: runs/${task.name}/${method.name}${run_variant:${skills.name},${learner.name}}/${prior.name}/seed${seed}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}
    # a method that builds no prior is named "none", the simulated prior with its error rate
    subdir: ${hydra.job.num}_${task.name}_${method.name}_${prior_tag:${prior.name},${oc.select:prior.error_rate,null},${method.use_prior},${oc.select:prior.answers,soft}}_seed${seed}
  job:
    chdir: false
    name: train          # the job log is <run dir>/train.log
