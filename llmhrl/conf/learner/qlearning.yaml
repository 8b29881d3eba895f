# Tabular Q-learning over skills (paper Sec. 4.4), budgeted in episodes (train.episodes).
defaults:
  - /schema/learner/qlearning@_here_   # the typed schema (llmhrl/schema.py)
  - _self_
name: qlearning
alpha: 0.5            # learning rate of the table
gamma: 0.95           # per primitive step (discount: smdp) or per decision (discount: decision)
discount: smdp       # the next value's discount after an option of k primitive steps: smdp gamma**k,
                     # decision gamma (one per high-level decision; llmhrl/learners/discount.py);
                     # uArm SwapBlocks, 20 seeds: no difference (docs/results/discount.md), kept
temperature: 0.1      # behaviour policy softmax(Q / temperature + lambda * p_CS)
state_key: state      # the observation array that indexes the table
