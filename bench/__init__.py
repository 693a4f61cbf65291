"""Benchmarks and measurements that print figures (not tests: nothing here asserts)."""
