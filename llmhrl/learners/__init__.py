"""High-level learners. They see observation specs and action counts, never an environment."""
