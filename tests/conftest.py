"""Test tiers and fixtures shared by several test folders.

Two tiers (the scheme of pytest's documentation, "Control skipping of tests according to command
line option"): ``pytest`` runs the fast tier, every test not marked ``@pytest.mark.slow``;
``pytest --runslow`` runs both tiers (CI does). Mark a test ``slow`` when it takes more than about
half a second on its own (end-to-end runs, long simulations, subprocesses, the Dask cluster): the fast
tier must stay under a minute on 2 cores.

Hypothesis profiles (tests/tiers.py): ``default``, each property test's own number of fixed
examples; ``pytest --hypothesis-profile=thorough``, ten times as many, new ones each run.
"""

from __future__ import annotations

import textwrap

import pytest

import tiers  # noqa: F401  (registers and loads the Hypothesis profiles)


def pytest_addoption(parser):
    parser.addoption("--runslow", action="store_true", default=False,
                     help="also run the slow tier (tests marked slow); CI runs both tiers")


def pytest_collection_modifyitems(config, items):
    slow = [item for item in items if item.get_closest_marker("slow") is not None]
    if not config.getoption("--runslow"):
        if slow:
            config.hook.pytest_deselected(items=slow)
            items[:] = [item for item in items if item.get_closest_marker("slow") is None]
        return
    # both tiers: the files with slow tests first (each file's tests stay together and in order,
    # so module fixtures are set up once), so that pytest-xdist hands the long tests out at the
    # start and the last minutes are not one worker finishing a long test while the others idle
    with_slow = {item.path for item in slow}
    items.sort(key=lambda item: item.path not in with_slow)


def pytest_report_header(config):
    if not config.getoption("--runslow"):
        return "tiers: the fast one (tests marked slow are deselected; --runslow runs both tiers)"
    return "tiers: fast and slow (--runslow)"


#: a double integrator in an arena with two fixed targets: `pa` near a = (1, 0), `pb` near
#: b = (1, 1), `inside` the arena
TWO_TARGETS = textwrap.dedent("""\
    name: NAME
    system: {model: double_integrator_2d}
    initial_state: {px: 0.0, py: 0.0, vx: 0.0, vy: 0.0}
    trajectories:
      a: {type: constant, point: {px: 1.0, py: 0.0, vx: 0.0, vy: 0.0}}
      b: {type: constant, point: {px: 1.0, py: 1.0, vx: 0.0, vy: 0.0}}
    regions:
      arena: {type: box, bounds: {px: [-5, 5], py: [-5, 5], vx: [-5, 5], vy: [-5, 5]}}
    predicates:
      pa: {track: a, epsilon: 0.2, states: [px, py]}
      pb: {track: b, epsilon: 0.2, states: [px, py]}
      inside: {inside: arena}
    """)


@pytest.fixture
def two_targets_mission(tmp_path):
    """``write(name, specification, extra="")``: the :data:`TWO_TARGETS` mission with that
    name, ``specification:`` (YAML flow text) and extra top-level lines, written to
    ``tmp_path / "<name>.yaml"``; returns the path."""
    def write(name: str, specification: str, extra: str = ""):
        path = tmp_path / f"{name}.yaml"
        path.write_text(TWO_TARGETS.replace("NAME", name) + f"specification: {specification}\n"
                        + textwrap.dedent(extra), encoding="utf-8")
        return path

    return write


@pytest.fixture(scope="session")
def quick_run():
    """The :class:`~ltlplan.execute.MissionResult` of
    tests/execute/missions/replan_start_satisfies_second.yaml, run once per test process (about
    2 s of CPU): a replan at t0, one stage (accepted, 30 samples), then the 1 s hold (8 samples).
    Shared by every test that asks: read it, never change it."""
    from pathlib import Path

    import ltlplan

    path = Path(__file__).resolve().parent / "execute" / "missions" / "replan_start_satisfies_second.yaml"
    return ltlplan.run(str(path), plots=False)
