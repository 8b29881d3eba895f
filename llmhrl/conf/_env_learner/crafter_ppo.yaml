# @package _global_
# learner=ppo on env=crafter: Hydra merges this file whenever both are chosen (conf/config.yaml:
# `optional _env_learner: ${env}_${learner}`); a command-line override still wins.
learner:
  # PPO discounts per decision by default, which learned faster on every MiniGrid task. On
  # MakeStonePickaxe (planner skills, 300k steps, seeds 0-2) it did not, for any method: IQM
  # steps to 90% per decision against smdp, vanilla 174k / 154k, llmxhrl [minilm] 166k / 153k,
  # [simulated(0.1)] 103k / 80k, at final eval 0.98-0.99 either way (docs/results/discount.md).
  # So Crafter keeps the SMDP discount gamma**k, under which its results (and the learned
  # skills' settings) were measured.
  discount: smdp
