# NOT a language model: Yes to the next switch that the goal names (RulePrior in switches.py).
name: rule
plugin: switches
answers: soft
