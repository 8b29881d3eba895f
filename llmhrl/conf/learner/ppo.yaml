# PPO on TorchRL for the high-level policy (paper Sec. 4.1).
defaults:
  - /schema/learner/ppo@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: ppo
lr: 0.0003            # Adam learning rate
num_envs: 16          # option environments stepped in lockstep
rollout_len: 32       # high-level steps per env per iteration
epochs: 4             # PPO epochs per iteration
minibatch_size: 256   # transitions per gradient step
gamma: 0.99           # per primitive step (discount: smdp) or per decision (discount: decision)
discount: decision   # the next value's discount after an option of k primitive steps: decision gamma
                     # (one per high-level decision), smdp gamma**k (llmhrl/learners/discount.py);
                     # decision learned faster on every MiniGrid task (docs/results/discount.md)
gae_lambda: 0.95      # GAE lambda
clip_epsilon: 0.2     # PPO ratio clip
entropy_coeff: 0.01   # entropy bonus
critic_coeff: 0.5     # value-loss weight
max_grad_norm: 0.5    # gradient clipping
hidden: 256           # MLP width
embed_dim: 8          # embedding size of every observation symbol
word_dim: 16          # word embedding shared by goal tokens and skill descriptions
skill_head: true      # score each skill from its description (false: one output per skill)
head_hidden: 64       # width of the per-skill scoring MLP (runs once per skill per state)
bootstrap_truncated: true  # a truncated episode (the task's decision or step limit) bootstraps from
                     # its next state's value; false: it ends there (value 0), so a policy that
                     # burns the limit with skills that fail at once is not valued as the state
