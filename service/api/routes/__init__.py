"""One router per family of operations."""
