"""ltlplan/budget.py: the wall-clock budget of a run (simulation.wall_time)."""

from __future__ import annotations

import threading
import time

import pytest

from ltlplan.budget import BudgetExceeded, check_wall, remaining, wall_clock, wall_message
from ltlplan.errors import LtlplanError


def test_no_deadline_outside_a_run():
    assert remaining() is None
    check_wall("anything")                   # no deadline: never raises
    with wall_clock(None):
        assert remaining() is None
        check_wall()


def test_remaining_counts_down_and_the_deadline_ends_with_the_block():
    with wall_clock(600.0):
        left = remaining()
        assert 599.0 < left <= 600.0
        time.sleep(0.01)
        assert remaining() < left
        check_wall()
    assert remaining() is None


def test_a_used_up_budget_raises_with_reason_exit_code_and_the_setting_to_change():
    with wall_clock(0.0):
        time.sleep(0.001)
        with pytest.raises(BudgetExceeded) as info:
            check_wall("stage 2")
    exc = info.value
    assert isinstance(exc, LtlplanError) and isinstance(exc, RuntimeError)
    assert exc.reason == "wall-time" and exc.exit_code == 1
    assert str(exc) == wall_message(0.0, "stage 2")
    assert "during stage 2" in str(exc) and "simulation.wall_time" in str(exc)
    assert "--set simulation.wall_time=" in str(exc)


def test_nested_budgets_restore_the_outer_one():
    with wall_clock(600.0):
        with wall_clock(0.0):
            time.sleep(0.001)
            with pytest.raises(BudgetExceeded):
                check_wall()
        assert remaining() > 500.0           # the outer deadline again
        check_wall()


def test_the_deadline_is_the_running_context_s_own():
    # a context variable: another thread (a run of its own) has no deadline
    seen = []
    with wall_clock(0.0):
        time.sleep(0.001)
        t = threading.Thread(target=lambda: seen.append(remaining()))
        t.start()
        t.join()
        with pytest.raises(BudgetExceeded):
            check_wall()
    assert seen == [None]


def test_wall_message_formats_the_seconds_compactly():
    assert wall_message(1800.0, "planning").startswith(
        "the wall-clock budget of 1800 s (simulation.wall_time) ran out during planning; ")
    assert "of 0.5 s" in wall_message(0.5, "x")
