"""planner: DE global search refined by casadi, the plan, and the files robots load."""
