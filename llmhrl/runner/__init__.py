"""The runner: the only layer that wires environments, skills, priors and learners together."""
