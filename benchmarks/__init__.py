"""Benchmark suites: ``python -m benchmarks`` lists them; each prints a table (see _harness)."""
