# IMPALA-style learner on TorchRL (paper Sec. 4.2): asynchronous actor processes, V-trace.
# The network is PPO's (same fields); each actor runs num_envs option envs.
defaults:
  - /schema/learner/impala@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: impala
lr: 0.0005            # Adam learning rate
num_actors: 2         # actor processes; the policy lag is num_actors - 1 updates
num_envs: 8           # option environments per actor
rollout_len: 16       # high-level steps per env per rollout
epochs: 2             # passes over each rollout (V-trace targets computed once, before them)
minibatch_size: 64    # transitions per gradient step (a rollout has num_envs * rollout_len)
normalize_advantage: true  # divide by the rollout's std (sparse task rewards give tiny advantages)
lr_decay: true        # anneal lr linearly to 0 over the budget, as IMPALA does
gamma: 0.99           # per primitive step (discount: smdp) or per decision (discount: decision)
discount: smdp       # the next value's discount after an option of k primitive steps: smdp gamma**k,
                     # decision gamma (one per high-level decision; llmhrl/learners/discount.py);
                     # SkillHack, 5 seeds (docs/results/discount.md): no difference these seeds can
                     # show (every P of decision against smdp has a CI holding 0.5; llmxhrl [minilm]
                     # on Battle reaches 90% at a median 64k per decision against 38k), so smdp is kept
rho_thresh: 1.0       # V-trace rho-bar (clips the importance ratio of the TD error)
c_thresh: 1.0         # V-trace c-bar (clips the trace)
entropy_coeff: 0.01   # entropy bonus
critic_coeff: 0.5     # value-loss weight
max_grad_norm: 0.5    # gradient clipping
hidden: 256           # MLP width
embed_dim: 8          # embedding size of every observation symbol
word_dim: 16          # word embedding shared by goal tokens and skill descriptions
skill_head: true      # score each skill from its description (false: one output per skill)
head_hidden: 64       # width of the per-skill scoring MLP
bootstrap_truncated: true  # a truncated episode (the task's decision or step limit) bootstraps from
                     # its next state's value; false: it ends there (value 0), so a policy that
                     # burns the limit with skills that fail at once is not valued as the state
