"""localize: arrives with its issue."""
