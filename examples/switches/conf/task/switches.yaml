# Switches: press the two switches that the goal names, in its order.
name: switches
env: switches
env_steps: 100000     # default training budget in primitive steps (vanilla and llmxhrl reach 90% by about 70k)
