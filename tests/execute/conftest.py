"""Fixtures of the execution tests; the builders live in execute_fixtures.py (a uniquely named module)."""

from execute_fixtures import fake_env  # noqa: F401  (pytest fixture)
