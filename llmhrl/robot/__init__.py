"""Real-robot backends: the uArm Swift Pro driver, state estimators and the run loop."""
