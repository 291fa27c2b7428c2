"""Sweeps flown for real: the local pool, a Dask cluster on loopback, resume, interrupt."""
from __future__ import annotations

import csv
import json
import os
import signal
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from hil.config import load_config
from hil.runner import run_bench
from hil.sweep.local_pool import LocalPool
from hil.sweep.run import prepare, run_sweep
from hil.sweep.spec import SweepError
from tests.sweep.conftest import GRID_2X2

HIL = [sys.executable, "-m", "hil"]
REPO = Path(__file__).resolve().parents[2]


def rows(out: Path) -> list[dict]:
    with open(out / "results.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def test_local_pool_rows_equal_runs_flown_alone(write_sweep, tmp_path):
    spec, runs = prepare(write_sweep(GRID_2X2))
    out = tmp_path / "out"
    result = run_sweep(spec, runs, out, LocalPool(2), keep="all", plots=False)
    got = {int(r["index"]): r for r in rows(out)}
    assert sorted(got) == [0, 1, 2, 3]
    assert result.summary["totals"]["finished"] == 4
    # Run 3 again alone, in this process, with the command's overrides: the same bytes.
    alone = run_bench(load_config(spec.base, runs[3].overrides), tmp_path / "alone", progress="none")
    assert got[3]["uart0_tx_sha256"] == alone.summary["uart0_tx_sha256"]
    assert float(got[3]["cross_track_rms_m"]) == alone.summary["cross_track_rms_m"]
    assert got[3]["exit_code"] == str(alone.exit_code)
    # Every row has its swept values and the derived seed; every run dir was kept.
    assert got[1]["ir.roll_vmax_v"] == "2.8" and got[1]["wind.east_mps"] == "3.0"
    assert got[1]["seed"] == str(runs[1].seed)
    assert len(list((out / "runs").iterdir())) == 4
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["runs"][3]["command"] == runs[3].command(spec.base)
    assert len((out / "tracks.jsonl").read_text().splitlines()) == 4


def test_keep_failed_removes_the_directories_of_passed_runs(write_sweep, tmp_path):
    # 130 s flies the square (passes); 12 s cannot make 8 switches (fails).
    spec, runs = prepare(write_sweep("""
        [sweep]
        mode = "list"
        set = ["output.plots=false"]
        [[sweep.param]]
        key = "scenario.duration_s"
        values = [130.0, 12.0]
    """))
    out = tmp_path / "out"
    result = run_sweep(spec, runs, out, LocalPool(2), keep="failed", plots=False, run_plots=True)
    by_index = {int(r["index"]): r for r in rows(out)}
    assert by_index[0]["passed"] == "1" and by_index[1]["passed"] == "0"
    kept = [p.name for p in (out / "runs").iterdir()]
    assert kept == [f"00001-{runs[1].run_id}"]
    assert (out / "runs" / kept[0] / "ground_track.png").is_file()   # failed runs get their plots
    assert (out / "runs" / kept[0] / "track.kml").is_file() and (out / "runs" / kept[0] / "report.html").is_file()
    assert result.exit_code == 1
    worst = result.summary["worst"]["min_waypoint_switches"][0]
    assert worst["index"] == 1 and worst["passed"] is False


def test_keep_none_runs_write_only_their_record_and_give_the_same_rows(write_sweep, tmp_path):
    spec, runs = prepare(write_sweep(GRID_2X2))
    run_sweep(spec, runs, tmp_path / "all", LocalPool(2), keep="all", plots=False)
    run_sweep(spec, runs, tmp_path / "none", LocalPool(2), keep="none", plots=False)
    # The lean runs (output.logs = false) leave no directory, and their rows are the
    # full runs' rows but for the wall clock.
    assert not (tmp_path / "none" / "runs").exists() or not any((tmp_path / "none" / "runs").iterdir())
    wall = {"wall_s", "wall_seconds", "real_time_factor", "startup_seconds"}
    def by_index(out):
        return {r["index"]: {k: v for k, v in r.items() if k not in wall} for r in rows(out)}
    assert by_index(tmp_path / "none") == by_index(tmp_path / "all")
    # plots=False: no PNG anywhere, not even for the kept failed runs (6 s cannot pass).
    assert any(r["passed"] == "0" for r in rows(tmp_path / "all"))
    assert not list((tmp_path / "all").rglob("*.png"))

    def tracks(out):     # in the order the runs finished
        return sorted((out / "tracks.jsonl").read_text().splitlines())
    assert tracks(tmp_path / "none") == tracks(tmp_path / "all")


def test_a_dead_worker_costs_one_retry_then_the_run_is_lost(monkeypatch):
    import hil.sweep.task
    def fake(task, warm=True, deliver=None):
        if task["index"] == 1 or task["attempt"] == 1:
            os._exit(9)        # the worker dies under the task
        return {"index": task["index"], "run_id": task["run_id"], "exit_code": 0, "attempt": task["attempt"]}
    monkeypatch.setattr(hil.sweep.task, "run_task", fake)    # forked workers see it
    tasks = [{"index": i, "run_id": f"r{i}"} for i in range(3)]
    pool = LocalPool(2)
    try:
        records = {r["index"]: r for r in pool.run(tasks)}
    finally:
        pool.close()
    assert records[0]["attempt"] == 2 and records[2]["attempt"] == 2     # retried once, then fine
    assert records[1]["lost"] is True and records[1]["exit_code"] == 3
    assert "its worker died twice (last: exit status 9)" in records[1]["error"]


@pytest.mark.parametrize("fast", [True, False])
def test_workers_are_forked_warm_or_one_flies_cold_while_the_kernel_loads(monkeypatch, fast):
    # A native kernel object maps in a tenth of a second: the parent loads it and every
    # worker is warm. numba takes half a second: one worker flies the first run cold
    # (Python kernel, same bits) meanwhile.
    import hil.sweep.local_pool as local_pool
    import hil.sweep.task
    monkeypatch.setattr(local_pool, "_kernel_loads_fast", lambda: fast)
    monkeypatch.setattr(hil.sweep.task, "run_task",
                        lambda task, warm=True, deliver=None: {"index": task["index"], "warm": warm})
    pool = LocalPool(2)
    try:
        records = list(pool.run([{"index": i, "run_id": f"r{i}"} for i in range(6)]))
    finally:
        pool.close()
    assert sorted(r["index"] for r in records) == list(range(6))
    cold = sorted(r["index"] for r in records if not r["warm"])
    if fast:
        assert cold == []
    else:
        # The first run, and any more the cold worker flew before the parent was warm.
        assert cold and cold[0] == 0


def test_resume_flies_only_the_missing_runs_and_refuses_without_the_flag(write_sweep, tmp_path):
    spec, runs = prepare(write_sweep(GRID_2X2))
    out = tmp_path / "out"
    run_sweep(spec, runs[:2], out, LocalPool(1), plots=False)          # half of it
    with pytest.raises(SweepError, match="pass --resume"):
        run_sweep(spec, runs, out, LocalPool(1), plots=False)
    result = run_sweep(spec, runs, out, LocalPool(2), resume=True, plots=False)
    got = rows(out)
    assert sorted(int(r["index"]) for r in got) == [0, 1, 2, 3]          # no run twice
    assert result.summary["complete"] is True
    again = run_sweep(spec, runs, out, LocalPool(1), resume=True, plots=False)
    assert len(rows(out)) == 4 and again.summary["totals"]["finished"] == 4


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_cluster(tmp_path):
    """A real scheduler and a worker, as separate processes, on 127.0.0.1 only."""
    dask_bin = Path(sys.executable).with_name("dask")
    port = _free_port()
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="True")
    procs = [subprocess.Popen([str(dask_bin), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env,
                              cwd=tmp_path)]
    address = f"tcp://127.0.0.1:{port}"
    procs.append(subprocess.Popen([str(dask_bin), "worker", address, "--nworkers", "2", "--nthreads", "1",
                                   "--host", "127.0.0.1", "--no-dashboard"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=tmp_path))
    from distributed import Client
    try:
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_a_dask_cluster_gives_the_local_pools_rows(write_sweep, tmp_path, dask_cluster):
    from hil.sweep.dask_pool import DaskExecutor
    spec, runs = prepare(write_sweep(GRID_2X2))
    run_sweep(spec, runs, tmp_path / "local", LocalPool(2), plots=False)
    result = run_sweep(spec, runs, tmp_path / "dask", DaskExecutor(dask_cluster), plots=False)
    assert result.summary["executor"] == "dask"
    key = ("index", "run_id", "seed", "exit_code", "uart0_tx_sha256", "cross_track_rms_m", "altitude_rms_m")
    local = sorted(tuple(r[k] for k in key) for r in rows(tmp_path / "local"))
    remote = sorted(tuple(r[k] for k in key) for r in rows(tmp_path / "dask"))
    assert local == remote and len(local) == 4


def test_cli_interrupt_keeps_finished_runs_and_resume_finishes(write_sweep, tmp_path):
    path = write_sweep(GRID_2X2.replace('values = [0.0, 3.0]', 'values = [0.0, 1.0, 2.0, 3.0]'))
    out = tmp_path / "out"
    proc = subprocess.Popen(HIL + ["sweep", str(path), "--out", str(out), "--workers", "1",
                                   "--progress", "lines", "--no-plots"],
                            stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    first = proc.stderr.readline()          # a run has landed: stop the sweep now
    assert first.startswith("run 1/8 ")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "--resume" in err
    done = rows(out)
    assert 1 <= len(done) < 8
    summary = json.loads((out / "sweep.json").read_text())
    assert summary["complete"] is False
    again = subprocess.run(HIL + ["sweep", str(path), "--out", str(out), "--resume", "--no-plots", "--json"],
                           capture_output=True, text=True, timeout=300)
    assert again.returncode == 1, again.stderr            # the runs fail min_waypoint_switches in 6 s
    assert sorted(int(r["index"]) for r in rows(out)) == list(range(8))
    assert json.loads(again.stdout)["complete"] is True


def test_cli_bad_sweep_file_exits_2_naming_the_param(write_sweep):
    path = write_sweep('[sweep]\n[[sweep.param]]\nkey = "ir.roll_vmax_v"\nvalues = [1.0]\n')
    proc = subprocess.run(HIL + ["sweep", str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.startswith(f'hil sweep: {path}: [[sweep.param]] #1 (key = "ir.roll_vmax_v"), value 1.0: ')
    assert "Traceback" not in proc.stderr


def test_a_renewed_board_gives_the_bytes_of_a_fresh_one(tmp_path):
    # A worker's runs share one board process, renewed (N) between them: each run's
    # files are those of the run flown alone on a board of its own, whatever came before.
    from hil.sweep.spare import SpareBoards
    bench = Path(__file__).resolve().parents[2] / "bench.toml"
    base = ["scenario.duration_s=6", "output.plots=false"]
    # The first run ends 50 ms into a fix's burst: bytes written ahead, never released,
    # which the renewed board must not take into the next run.
    cfgs = [load_config(bench, base + extra) for extra in
            (["gps.pos_noise_m=1", "scenario.duration_s=6.05"],
             ["wind.east_mps=3", "faults.uart_garbage=[{t_s=2.5,nbytes=30}]"], ["gps.pos_noise_m=1"])]
    spares = SpareBoards(tmp_path / "runs")
    try:
        runs = [run_bench(cfg, tmp_path / "runs" / f"r{i}", progress="none", boards=spares)
                for i, cfg in enumerate(cfgs)]
    finally:
        spares.close()
    for i, (cfg, r) in enumerate(zip(cfgs, runs)):
        alone = run_bench(cfg, tmp_path / f"alone{i}", progress="none")
        for name in ("io.log", "uart0-tx.bin", "uart0-rx.bin", "epochs.csv", "states.csv"):
            assert (r.run_dir / name).read_bytes() == (alone.run_dir / name).read_bytes(), (i, name)
    assert len({r.flight.board["pid"] for r in runs}) == 1      # one process for the three
    assert all((r.run_dir / "board-stderr.log").read_bytes() == b"" for r in runs)
    assert not list((tmp_path / "runs").glob(".spare-*"))     # closed: nothing left


def test_a_board_that_wrote_to_stderr_is_not_renewed(tmp_path):
    from hil.sweep.spare import SpareBoards
    cfg = load_config(Path(__file__).resolve().parents[2] / "bench.toml",
                      ["scenario.duration_s=3", "output.plots=false"])

    def says_something(bench, done):     # as a board's warning would land in its stderr
        with open(bench.writer.run_dir / "board-stderr.log", "ab") as fh:
            fh.write(b"a warning\n")
    spares = SpareBoards(tmp_path / "runs")
    try:
        first = run_bench(cfg, tmp_path / "runs" / "a", progress="none", boards=spares, on_epoch=says_something)
        second = run_bench(cfg, tmp_path / "runs" / "b", progress="none", boards=spares)
        third = run_bench(cfg, tmp_path / "runs" / "c", progress="none", boards=spares)
    finally:
        spares.close()
    assert (first.run_dir / "board-stderr.log").read_bytes().startswith(b"a warning\n")   # kept with its run
    assert first.flight.board["pid"] != second.flight.board["pid"] == third.flight.board["pid"]
    assert (third.run_dir / "board-stderr.log").read_bytes() == b""


def test_a_spare_whose_scratch_file_is_gone_is_replaced(tmp_path):
    from hil.sweep.spare import SpareBoards
    cfg = load_config(Path(__file__).resolve().parents[2] / "bench.toml",
                      ["scenario.duration_s=3", "output.plots=false"])
    spares = SpareBoards(tmp_path / "runs")
    try:
        first = run_bench(cfg, tmp_path / "runs" / "a", progress="none", boards=spares)
        for left in (tmp_path / "runs").glob(".spare-*"):
            left.unlink()       # as when the sweep that started it has cleaned up
        second = run_bench(cfg, tmp_path / "runs" / "b", progress="none", boards=spares)
    finally:
        spares.close()
    assert first.summary["uart0_tx_sha256"] == second.summary["uart0_tx_sha256"]
    assert (tmp_path / "runs" / "b" / "board-stderr.log").is_file()


def test_a_sweep_flies_its_boards_in_memory_by_default_with_the_rows_of_pty(write_sweep, tmp_path):
    # The rows are compared whole but for wall time: the same flights, the same bytes.
    spec, runs = prepare(write_sweep(GRID_2X2))
    memory = run_sweep(spec, runs, tmp_path / "memory", LocalPool(2), plots=False)
    pty = run_sweep(spec, runs, tmp_path / "pty", LocalPool(2), plots=False, link="pty")
    assert memory.summary["board_link"] == "memory" and pty.summary["board_link"] == "pty"
    assert json.loads((tmp_path / "memory" / "sweep.json").read_text())["board_link"] == "memory"
    drop = ("wall_s", "wall_seconds", "real_time_factor", "startup_seconds")
    got = [{k: v for k, v in r.items() if k not in drop} for r in rows(tmp_path / "memory")]
    want = [{k: v for k, v in r.items() if k not in drop} for r in rows(tmp_path / "pty")]
    assert sorted(got, key=lambda r: r["index"]) == sorted(want, key=lambda r: r["index"])


def test_a_sweep_draws_its_own_plots_and_no_run_plots_unless_asked(write_sweep, tmp_path):
    spec, runs = prepare(write_sweep("""
        [sweep]
        mode = "list"
        set = ["output.plots=false"]
        [[sweep.param]]
        key = "scenario.duration_s"
        values = [12.0, 10.0]
    """))
    result = run_sweep(spec, runs, tmp_path / "out", LocalPool(2), keep="failed")
    assert result.exit_code == 1 and len(list((tmp_path / "out" / "runs").iterdir())) == 2   # both kept
    assert not list((tmp_path / "out" / "runs").rglob("*.png"))
    assert result.summary["plots"] and all(Path(p).is_file() for p in result.summary["plots"])


def test_a_worker_has_its_next_run_before_the_last_record_is_handed_on(tmp_path):
    # The caller writes and syncs each record's rows (some ms) while the worker that
    # returned it already flies the next run. Runs refused at once (no base file) keep it
    # quick: exit code 2, as a refused configuration is recorded.
    tasks = [{"index": i, "run_id": f"r{i}", "base": str(tmp_path / "missing.toml"), "overrides": [],
              "run_dir": str(tmp_path / "runs" / f"r{i}"), "keep": "none"} for i in range(3)]
    pool = LocalPool(1)
    seen = []
    try:
        for record in pool.run(tasks):
            seen.append((record["run_id"], record["exit_code"], pool.in_flight))
    finally:
        pool.close()
    assert seen == [("r0", 2, ["r1"]), ("r1", 2, ["r2"]), ("r2", 2, [])]


def test_a_warmed_sweep_process_has_imported_what_a_run_imports(tmp_path):
    # Workers are forked after warm_up: whatever a run would import on its first flight
    # they should have already, or each pays for it again.
    script = f"""
import json, sys
from hil.sweep.local_pool import warm_up
from hil.sweep.task import run_task
warm_up()
before = set(sys.modules)
record = run_task({{"index": 0, "run_id": "r0", "base": {str(REPO / "bench.toml")!r}, "keep": "none",
                   "overrides": ["scenario.duration_s=5"], "link": "memory",
                   "run_dir": {str(tmp_path / "runs" / "r0")!r}}})
new = sorted(m for m in set(sys.modules) - before if m.split(".")[0] in ("hil", "firmware_model", "nmea"))
print(json.dumps([record["exit_code"], new]))
"""
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    exit_code, new = json.loads(proc.stdout.splitlines()[-1])
    assert exit_code in (0, 1) and new == []
