"""The same sweep sent with --scheduler to a Dask scheduler and two workers started here as
subprocesses (studies/sweep.py)."""
import json
import os
import subprocess
import sys
import time

from sweep_support import STUDIES, TOY, python_path, run_sweep, samples_of, sweep, write  # noqa: F401


def test_the_sweep_runs_on_a_scheduler_and_workers_started_by_hand(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([python_path(), str(STUDIES)]), OMP_NUM_THREADS="1")
    scheduler_file = tmp_path / "scheduler.json"
    processes = [
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "dask",
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(scheduler_file),
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        deadline = time.time() + 30
        while not scheduler_file.exists() and time.time() < deadline:
            time.sleep(0.1)
        time.sleep(0.2)
        address = json.loads(scheduler_file.read_text())["address"]
        for _ in range(2):
            processes.append(
                subprocess.Popen(
                    [
                        sys.executable,
                        "-m",
                        "dask",
                        "worker",
                        address,
                        "--nthreads",
                        "1",
                        "--no-nanny",
                        "--no-dashboard",
                    ],
                    env=env,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                )
            )
        import distributed

        with distributed.Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=30)
        definition = {**TOY, "name": "toyremote", "samples": 4, "options": {"sleep": 0.3}}
        path = write(tmp_path / "toyremote.json", definition)
        out = tmp_path / "out"
        r = run_sweep(path, out, "--scheduler", address)
        assert r.returncode == 0, r.stderr
        assert f"on {address}" in r.stderr and "4 done, 0 failed, 0 remaining" in r.stderr
        samples = samples_of(out, "toyremote")
        assert all(s["status"] == "ok" for s in samples.values())
        # The work ran in the workers started here (no nanny: the worker is the process).
        pids = {s["result"]["pid"] for s in samples.values()}
        assert pids <= {p.pid for p in processes[1:]}, pids
    finally:
        for p in reversed(processes):
            p.terminate()
        for p in processes:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
