# LLMxHRL (paper Sec. 3.2): a ~ Categorical(pi(s) + lambda * p_CS), lambda annealed to 0.
defaults:
  - /schema/method@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: llmxhrl
use_prior: true
learns: true          # trains a high-level policy (oracle and saycan do not)
policy: learned
shaping_reward: 0.0
lambda_schedule:
  kind: linear        # linear | cosine | exponential | constant
  start: 1.0
  end: 0.0
  end_frac: 0.8       # lambda reaches `end` at this fraction of train.env_steps
