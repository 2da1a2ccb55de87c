"""Round-robin tournaments of RBT bots: schedule, SQLite store, statistics and reports."""
