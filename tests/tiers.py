"""Hypothesis profiles of the suite and the example count of its property tests.

``default``: each property test's own number of examples, the same examples every run
(``derandomize``), no deadline (the tests simulate). ``thorough``: ten times as many examples,
fresh ones each run: ``pytest --hypothesis-profile=thorough`` (or ``HYPOTHESIS_PROFILE=thorough``).
A property test takes its count from :func:`examples`::

    from tiers import examples

    @settings(max_examples=examples(60))
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("default", deadline=None, derandomize=True, max_examples=100)
settings.register_profile("thorough", deadline=None, derandomize=False, max_examples=1000)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


def examples(n: int) -> int:
    """``max_examples`` of a property test: ``n`` in the ``default`` profile, ``10 n`` in the
    ``thorough`` one (``n`` scaled by the active profile's ``max_examples`` over 100; read when
    the test module is imported, after pytest has loaded the profile)."""
    return max(1, n * settings.default.max_examples // 100)
