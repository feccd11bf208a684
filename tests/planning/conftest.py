"""Fixtures of the planning tests (the builders live in planning_fixtures.py, a uniquely named
module, so that `import` of them cannot collide with another test folder's helpers)."""

from planning_fixtures import paper  # noqa: F401  (pytest fixture)
