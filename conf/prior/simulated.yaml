# NOT a language model: the task's oracle plan, each yes/no answer flipped with error_rate.
name: simulated
error_rate: 0.1
seed: 0
