# @package _global_
# learner=ppo on env=crafter: Hydra merges this file whenever both are chosen (conf/config.yaml:
# `optional _env_learner: ${env}_${learner}`); a command-line override still wins.
learner:
  # PPO discounts per decision by default, which learned faster on every MiniGrid task. On
  # MakeStonePickaxe (planner skills, vanilla, 300k steps, seeds 0-2) it did not: 90% at 154k /
  # 204k / 164k against smdp's 130k / 168k / 164k (IQM 174k against 154k, final eval 0.99 and
  # 0.98; docs/results/discount.md). So Crafter keeps the SMDP discount gamma**k, under which
  # its results (and the learned skills' settings) were measured.
  discount: smdp
