# Switches: press the two switches that the goal names, in its order.
name: switches
env: switches
env_steps: 20000      # default training budget in primitive steps
