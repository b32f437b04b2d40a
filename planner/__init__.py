"""planner: arrives with its issue."""
