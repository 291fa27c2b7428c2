"""The closed loop's parts: the board exchange and its two pacing strategies
(docs/architecture.md)."""
