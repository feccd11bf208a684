"""``ltlplan sweep`` on real Dask processes: a scheduler and workers started as separate
processes on 127.0.0.1 (free ports), torn down after the tests.

* a 40-run campaign through ``--scheduler`` gives the same rows as the command's own local
  cluster (``--workers 2``);
* a worker killed (SIGKILL) while it holds tasks: every run still appears exactly once, with the
  same rows;
* ``--resume`` runs only the missing runs; Ctrl-C leaves whole rows.

The machine may be loaded (other test runs, benchmarks): every wait for something that will
happen (a process starting, a connection, rows appearing, processes ending) has a generous
deadline and ends as soon as the thing happens; Dask's own connection timeouts are raised
likewise (:data:`PATIENT`), in this process and in the processes started here.  Nothing waits
for a fixed time that assumes a fast machine.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

#: every test here starts Dask processes or runs the 40-run campaign: the slow tier
pytestmark = pytest.mark.slow

from ltlplan.campaign import load_campaign, sweep  # noqa: E402
from ltlplan.campaign.results import read_rows  # noqa: E402
from ltlplan.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "missions" / "paper_example.yaml"

#: seconds to wait for what will happen (on an idle machine: a few seconds at most)
START = 300.0

#: Dask settings for a loaded machine: a connection is declared dead only after 5 minutes
#: without an answer (the default 30 s lost workers under load: rows "worker-lost"), and a
#: worker waits that long for its scheduler
PATIENT = {"distributed.comm.timeouts.connect": "300s", "distributed.comm.timeouts.tcp": "300s",
           "distributed.scheduler.worker-ttl": "15 minutes"}


@pytest.fixture(scope="module", autouse=True)
def _patient_dask():
    import dask

    with dask.config.set(PATIENT):
        yield

CAMPAIGN = f"""
mission: {PAPER}
seed: 3
samples: 2
set:
  controller.params.rtol: 1.0e-4
  controller.params.atol: 1.0e-6
  simulation.hold_time: 1
vary:
  initial_state.x1: {{grid: [-2, 2, 5]}}
  initial_state.x2: {{grid: [-2, 2, 4]}}
  controller.params.beta: {{uniform: [0.1, 0.6]}}
"""


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[var] = "1"
    for key, value in PATIENT.items():  # dask reads DASK_A__B_C for a.b-c
        env["DASK_" + key.upper().replace(".", "__").replace("-", "_")] = value
    return env


def _die_with_parent() -> None:
    """In the child: get SIGKILL when the test process dies, even by SIGKILL (Linux), so a killed
    test run leaves no scheduler or workers behind (elsewhere the scheduler's idle timeout and the
    workers' death timeout end them)."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


class Cluster:
    """A scheduler and workers as subprocesses (each in its own process group)."""

    def __init__(self) -> None:
        self.port = _free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        self.procs: dict[str, subprocess.Popen] = {}
        self._start("scheduler", [sys.executable, "-m", "distributed.cli.dask_scheduler",
                                  "--host", "127.0.0.1", "--port", str(self.port), "--no-dashboard",
                                  "--dashboard-address", "127.0.0.1:0", "--idle-timeout", "600s"])

    def _start(self, name: str, cmd: list[str]) -> subprocess.Popen:
        p = subprocess.Popen(cmd, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True, cwd=str(ROOT), preexec_fn=_die_with_parent)
        self.procs[name] = p
        return p

    def worker(self, name: str) -> subprocess.Popen:
        # --no-nanny: the process started here is the worker itself (killing it kills the worker)
        return self._start(name, [sys.executable, "-m", "distributed.cli.dask_worker", self.address,
                                  "--no-nanny", "--nthreads", "1", "--name", name,
                                  "--host", "127.0.0.1", "--no-dashboard",
                                  "--death-timeout", f"{START:g}"])

    def client(self, n_workers: int):
        c = distributed.Client(self.address, timeout=f"{START:g}s")
        c.wait_for_workers(n_workers, timeout=START)
        return c

    def close(self) -> None:
        for p in reversed(list(self.procs.values())):
            if p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGTERM)
                except ProcessLookupError:
                    pass
        # SIGTERM, then SIGKILL after a short grace: a worker whose scheduler is gone can keep
        # retrying its connection (death timeout START) and used to hold every test run's
        # teardown for the whole 60 s this waited; no test here checks a graceful shutdown
        deadline = time.monotonic() + 5
        for p in self.procs.values():
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout=5)


@pytest.fixture(scope="module")
def cluster():
    c = Cluster()
    try:
        c.worker("w1")
        c.worker("w2")
        with c.client(2):
            pass
        yield c
    finally:
        c.close()


@pytest.fixture(scope="module")
def campaign_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("campaign") / "c40.yaml"
    p.write_text(CAMPAIGN)
    return p


def _strip(rows):
    return sorted(({k: v for k, v in r.items() if k != "wall_s"} for r in rows), key=lambda r: r["run_id"])


@pytest.fixture(scope="module")
def remote_rows(cluster, campaign_file, tmp_path_factory):
    import ltlplan.campaign.engine as engine

    out = tmp_path_factory.mktemp("remote")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(engine, "CONNECT_TIMEOUT", START)  # a scheduler that runs: it will answer
        code = main(["sweep", str(campaign_file), "--scheduler", cluster.address, "--out", str(out),
                     "-q", "--no-plots"])
    assert code in (0, 1)
    return code, read_rows(out / "runs.csv", load_campaign(campaign_file, validate=False).keys), out


@pytest.mark.slow
def test_remote_cluster_gives_the_same_rows_as_the_local_one(remote_rows, campaign_file, tmp_path, capsys):
    code_r, rows_r, out_r = remote_rows
    assert len(rows_r) == 40 and sorted(r["run_id"] for r in rows_r) == list(range(40))
    assert (out_r / "summary.json").exists()
    out = tmp_path / "local"
    code_l = main(["sweep", str(campaign_file), "--workers", "2", "--out", str(out), "-q"])
    rows_l = read_rows(out / "runs.csv", load_campaign(campaign_file, validate=False).keys)
    assert code_l == code_r
    assert _strip(rows_l) == _strip(rows_r)
    assert sum(r["satisfied"] for r in rows_l) >= 30  # the paper example from most of [-2, 2]^2
    assert (out / "satisfaction_map.png").exists() and (out / "histograms.png").exists()
    assert f"{sum(r['satisfied'] for r in rows_l)}/40 satisfied" in capsys.readouterr().out


@pytest.mark.slow
def test_killed_worker_every_run_exactly_once(cluster, campaign_file, remote_rows, tmp_path):
    victim = cluster.worker("victim")
    with cluster.client(3) as client:
        victim_addr = next(a for a, w in client.scheduler_info()["workers"].items() if w["name"] == "victim")
        seen = {}

        def progress(done, total, satisfied, rate):
            if done == 4 and "killed" not in seen:
                seen["held"] = len(client.processing().get(victim_addr, ()))
                os.kill(victim.pid, signal.SIGKILL)
                seen["killed"] = done

        res = sweep(load_campaign(campaign_file), client=client, out=tmp_path / "kill", progress=progress,
                    plots=False)
        assert seen.get("killed") == 4 and seen["held"] >= 1  # it died holding work
        assert victim.wait(timeout=START) == -signal.SIGKILL
    ids = [r["run_id"] for r in read_rows(tmp_path / "kill" / "runs.csv")]
    assert sorted(ids) == list(range(40))  # every run exactly once
    assert _strip(res.rows) == _strip(remote_rows[1])
    assert res.complete and res.new_runs == 40


@pytest.mark.slow
def test_resume_and_interrupt_leave_whole_rows(cluster, campaign_file, remote_rows, tmp_path):
    camp = load_campaign(campaign_file)
    out = tmp_path / "int"
    with cluster.client(2) as client:
        def stop(done, total, satisfied, rate):
            if done == 7:
                raise KeyboardInterrupt

        from ltlplan.campaign import SweepInterrupted

        with pytest.raises(SweepInterrupted) as info:
            sweep(camp, client=client, out=out, progress=stop, plots=False)
        part = read_rows(out / "runs.csv", camp.keys)
        assert len(part) == 7 and info.value.result.summary["interrupted"] is True
        assert (out / "runs.csv").read_text().endswith("\n")
        # SIGTERM (as ltlplan's signal handling raises it) stops it the same way, exit code 143
        from ltlplan.execute.signals import Terminated

        def term(done, total, satisfied, rate):
            if done == 10:
                raise Terminated(signal.SIGTERM)

        with pytest.raises(SweepInterrupted) as info:
            sweep(camp, client=client, out=out, resume=True, progress=term, plots=False)
        assert info.value.exit_code == 143 and len(read_rows(out / "runs.csv", camp.keys)) == 10
        res = sweep(camp, client=client, out=out, resume=True, plots=False)
    assert res.new_runs == 30 and res.complete
    rows = read_rows(out / "runs.csv", camp.keys)
    assert sorted(r["run_id"] for r in rows) == list(range(40))
    assert _strip(rows) == _strip(remote_rows[1])


@pytest.mark.slow
@pytest.mark.parametrize("signum, code, group", [(signal.SIGINT, 130, True)], ids=["ctrl-c-to-the-process-group"])
def test_signal_to_the_command_leaves_whole_rows_and_no_processes(signum, code, group, campaign_file,
                                                                   tmp_path):
    out = tmp_path / "sig"
    p = subprocess.Popen([sys.executable, "-m", "ltlplan", "sweep", str(campaign_file), "--workers", "1",
                          "--out", str(out), "-q", "--no-plots"], env=_env(), cwd=str(ROOT),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    try:
        deadline = time.monotonic() + START  # the local cluster starts, then the rows come
        while time.monotonic() < deadline:
            if (out / "runs.csv").exists() and (out / "runs.csv").read_text().count("\n") >= 4:
                break
            assert p.poll() is None, p.communicate()
            time.sleep(0.05)
        else:
            pytest.fail(f"no 3 rows in {START:g} s")
        if group:  # as Ctrl-C in a terminal: the command and its worker processes
            os.killpg(p.pid, signum)
        else:
            p.send_signal(signum)
        _, err = p.communicate(timeout=START)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    assert p.returncode == code, err
    text = (out / "runs.csv").read_text()
    assert text.endswith("\n")
    rows = read_rows(out / "runs.csv", load_campaign(campaign_file, validate=False).keys)
    assert 3 <= len(rows) < 40 and len({r["run_id"] for r in rows}) == len(rows)
    import json

    s = json.loads((out / "summary.json").read_text())
    assert s["interrupted"] is True and s["runs"] == len(rows) and not (out / ".ltlplan-sweep.lock").exists()
    # the local cluster went with the command: nothing is left in its process group
    deadline = time.monotonic() + START
    while time.monotonic() < deadline:
        try:
            os.killpg(p.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.2)
    else:
        os.killpg(p.pid, signal.SIGKILL)
        pytest.fail("worker processes outlived the command")


@pytest.mark.slow
def test_scheduler_without_workers_or_unreachable_is_exit_2(campaign_file, tmp_path, capsys, monkeypatch):
    import ltlplan.campaign.engine as engine

    monkeypatch.setattr(engine, "WAIT_FOR_WORKERS", 1.0)  # no worker will ever come
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", START)  # the scheduler will answer
    lonely = Cluster()  # a scheduler, no workers
    try:
        deadline = time.monotonic() + START  # wait until it listens (slow to start on a busy machine)
        while time.monotonic() < deadline:
            try:
                socket.create_connection(("127.0.0.1", lonely.port), timeout=5).close()
                break
            except OSError:
                assert lonely.procs["scheduler"].poll() is None, "the scheduler did not start"
                time.sleep(0.1)
        code = main(["sweep", str(campaign_file), "--scheduler", lonely.address, "--out", str(tmp_path / "a"),
                     "-q"])
        assert code == 2 and "has no workers" in capsys.readouterr().err
    finally:
        lonely.close()
    monkeypatch.setattr(engine, "CONNECT_TIMEOUT", 2.0)  # nothing listens there: it never answers
    code = main(["sweep", str(campaign_file), "--scheduler", f"tcp://127.0.0.1:{_free_port()}",
                 "--out", str(tmp_path / "b"), "-q"])
    err = capsys.readouterr().err
    assert code == 2 and "cannot connect to the Dask scheduler" in err and "Traceback" not in err


@pytest.mark.slow
def test_a_lost_task_is_split_so_only_the_run_that_kills_its_worker_is_lost(campaign_file, remote_rows,
                                                                           tmp_path, monkeypatch):
    # Tasks of several runs that fail (as when Dask gives up on a task whose workers died: a
    # KilledWorker error; any error is handled the same way) come
    # back one run per task; the run that fails alone gets the only "worker-lost" row.  In-process
    # workers (threads) are enough here: what is checked is the engine's handling of the results.
    import ltlplan.campaign.engine as engine
    from ltlplan.campaign.task import run_rows

    poison = 7
    log = tmp_path / "tasks.txt"  # the sizes of the tasks tried (Dask may copy the function)

    def flaky(text, name, path, runs, fixed):
        with open(log, "a") as fh:
            fh.write(f"{len(runs)}\n")
        if len(runs) > 1 or runs[0][0] == poison:
            raise RuntimeError(f"the worker running {[r[0] for r in runs]} died")
        return run_rows(text, name, path, runs, fixed)

    monkeypatch.setattr(engine, "run_rows", flaky)
    monkeypatch.setattr(engine, "TASK_SECONDS", 1e6)  # tasks as large as the window allows
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as lc, distributed.Client(lc) as client:
        res = sweep(load_campaign(campaign_file), client=client, out=tmp_path / "lost", plots=False)
    sizes = [int(x) for x in log.read_text().split()]
    assert max(sizes) > 1 and sizes.count(1) >= 40  # tasks of several runs were tried ...
    rows = read_rows(tmp_path / "lost" / "runs.csv")
    assert sorted(r["run_id"] for r in rows) == list(range(40))  # ... and every run has one row
    lost = [r for r in rows if r["reason"] == "worker-lost"]
    assert [r["run_id"] for r in lost] == [poison] and lost[0]["exit_code"] == 3, [r["verdict"] for r in lost]
    assert lost[0]["verdict"] == f"ERROR: RuntimeError: the worker running [{poison}] died"
    good = {r["run_id"]: r for r in _strip(remote_rows[1])}
    assert all(r == good[r["run_id"]] for r in _strip(res.rows) if r["run_id"] != poison)
