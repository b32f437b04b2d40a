"""objectives: arrives with its issue."""
