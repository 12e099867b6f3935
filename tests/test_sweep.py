"""Design studies (cml-dluls sweep) on dask.distributed.

Short runs (tf of two steps on example3 with a 34 x 34 grid) on one LocalCluster of
two workers for the module, and one real cluster (``dask scheduler`` and two
``dask worker`` subprocesses on 127.0.0.1) for the same-results and Ctrl-C tests.
"""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")
pd = pytest.importorskip("pandas")

from cml_dluls import cli  # noqa: E402
from cml_dluls.io.deck import read_deck_file  # noqa: E402
from cml_dluls.io.study_results import read_table_rows  # noqa: E402
from cml_dluls.io.study_runs import write_deck  # noqa: E402
from cml_dluls.studies.driver import sweep  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
VOLATILE = ("wall_s", "worker")


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.update({"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"})
    return env


@pytest.fixture(scope="module")
def case_dir(tmp_path_factory):
    """example3 with a 34 x 34 fixed grid, started at 30 nm (on this coarse grid the 6-nm slider
    would start in contact): a run of two steps takes about a second."""
    d = tmp_path_factory.mktemp("sweep") / "case"
    shutil.copytree(ROOT / "example3", d, ignore=shutil.ignore_patterns("*.toml", "README.md"))
    deck = read_deck_file(d / "dynamics.def")
    deck.grid.nx = deck.grid.ny = 34
    deck.grid.iadapt = 0
    deck.initial.hm = 30e-9
    write_deck(deck, d / "dynamics.def")
    return d


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster
    import logging
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None, silence_logs=logging.ERROR,
                           env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def real_cluster(tmp_path_factory):
    """``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1 (TCP)."""
    d = tmp_path_factory.mktemp("cluster")
    sched_file = d / "scheduler.json"
    env = _env()
    procs = [subprocess.Popen([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                               "--port", "0", "--no-dashboard", "--scheduler-file", str(sched_file)],
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(600):
            if sched_file.is_file() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        import json
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "dask", "worker", "--scheduler-file", str(sched_file),
                 "--nthreads", "1", "--no-nanny", "--host", "127.0.0.1", "--no-dashboard"],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client
        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


GRID = """base = "case"
tf = 4.0e-7
[parameters]
"shock.amplitude" = [100.0, 300.0]
dt = [2.0e-7, -2.0e-7]
"""

THRESHOLD = """base = "case"
tf = 1.5e-6
[parameters]
"shock.amplitude" = [100.0]
[threshold]
parameter = "initial.fly_height"
low = 2.0e-8
high = 8.0e-8
rtol = 0.3
criterion = "{criterion}"
"""


class _NoClient:
    """A client that fails the test when a run is submitted."""

    def submit(self, *a, **k):
        raise AssertionError("a run was submitted")

    def scheduler_info(self):
        return {}


def _values(df):
    return df.drop(columns=list(VOLATILE))


@pytest.fixture(scope="module")
def grid_study(case_dir, client):
    f = _write(case_dir.parent / "grid.toml", GRID)
    df = sweep(f, client=client)
    return f, df


def test_grid_study_runs_every_combination_and_records_the_failing_runs(grid_study):
    f, df = grid_study
    folder = f.parent / "grid"
    assert list(df.columns[:3]) == ["id", "shock.amplitude", "dt"]
    assert list(df["shock.amplitude"]) == [100.0, 100.0, 300.0, 300.0]
    assert list(df["status"]) == ["ok", "input-error", "ok", "input-error"]
    bad = df[df["status"] == "input-error"]
    assert bad["message"].str.contains("dynamics.def:8").all()
    assert bad["message"].str.contains(r"dt \(s\) = -2e-07 must be > 0").all()
    ok = df[df["status"] == "ok"]
    assert (ok["min_clearance"] > 0).all() and (ok["fh_max"] >= ok["fh_min"]).all()
    assert set(ok["worker"]) <= set(df["worker"]) and ok["worker"].str.startswith("tcp://").all()
    # the table on disk is the returned one, values exact
    disk = pd.DataFrame(read_table_rows(folder / "results.csv",
                                        text_columns=("id", "status", "message", "worker")))
    pd.testing.assert_frame_equal(_values(disk), _values(df), check_dtype=False)
    assert (folder / "study.log").is_file()
    assert not (folder / "thresholds.csv").exists()


def test_second_call_runs_nothing_and_returns_the_same_table(grid_study):
    f, df = grid_study
    again = sweep(f, client=_NoClient())
    pd.testing.assert_frame_equal(again, df)


def test_same_results_on_a_real_cluster(grid_study, real_cluster, tmp_path):
    f, df = grid_study
    other = sweep(f, scheduler=real_cluster, out=tmp_path / "grid-tcp", keep_outputs="all")
    pd.testing.assert_frame_equal(_values(other), _values(df))
    assert set(other["worker"]) != set(df["worker"])
    run = tmp_path / "grid-tcp" / "runs" / other["id"][0]
    assert (run / "fhhist.dat").is_file() and (run / "cestatii.dat").is_file()


def test_threshold_study_bisects_within_the_bracket(case_dir, client):
    f = _write(case_dir.parent / "thr.toml", THRESHOLD.format(criterion="fh_max > 4.6e-8"))
    df = sweep(f, client=client)
    t = pd.read_csv(f.parent / "thr" / "thresholds.csv")
    assert list(t.columns) == ["shock.amplitude", "safe", "unsafe", "runs"]
    row = t.iloc[0]
    assert 2.0e-8 <= row["safe"] < row["unsafe"] <= 8.0e-8
    assert row["unsafe"] - row["safe"] <= 0.3 * row["unsafe"]
    assert row["runs"] == len(df) >= 3
    # low and high first, then midpoints of the bracket reached
    assert list(df["initial.fly_height"][:2]) == [2.0e-8, 8.0e-8]
    assert list(df["initial.fly_height"][2:3]) == [5.0e-8]
    # a reversed criterion on the same runs: the bracket is wrong, reported, not searched
    f2 = _write(case_dir.parent / "thr2.toml", THRESHOLD.format(criterion="fh_max < 4.6e-8"))
    df2 = sweep(f2, client=_NoClient(), out=f.parent / "thr")
    assert len(df2) == 2
    t2 = pd.read_csv(f.parent / "thr" / "thresholds.csv")
    assert pd.isna(t2["safe"][0]) and t2["unsafe"][0] == 2.0e-8 and t2["runs"][0] == 2
    assert "wrong bracket" in (f.parent / "thr" / "study.log").read_text()
    assert "wrong bracket" in df2.attrs["thresholds"]["note"][0]


def test_plots_of_a_study(case_dir, grid_study, tmp_path):
    f, _ = grid_study
    out = tmp_path / "sweep.png"
    rc = cli.main(["plot", str(f.parent / "grid"), "--what", "sweep", "--x", "shock.amplitude",
                   "--y", "min_clearance", "--out", str(out)])
    assert rc == 0 and out.stat().st_size > 1000
    thr = case_dir.parent / "thr"
    if (thr / "thresholds.csv").is_file():
        out2 = tmp_path / "safe.png"
        assert cli.main(["plot", str(thr), "--what", "safe-shock", "--out", str(out2)]) == 0
        assert out2.stat().st_size > 1000


def test_ctrl_c_keeps_finished_rows_and_the_next_call_completes(case_dir, real_cluster, client):
    f = _write(case_dir.parent / "int.toml", """base = "case"
tf = 1.5e-6
[parameters]
"shock.amplitude" = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0]
""")
    # ten runs on two workers: several seconds of work remain after the first row, so the
    # signal arrives mid-sweep even when this process is slow to notice that row
    results = f.parent / "int" / "results.csv"
    proc = subprocess.Popen([sys.executable, "-m", "cml_dluls", "sweep", str(f), "--scheduler",
                             real_cluster, "--quiet"], env=_env(), stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.time() + 300
        while time.time() < deadline and proc.poll() is None:
            if results.is_file() and len(results.read_text().splitlines()) >= 2:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read()
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    kept = read_table_rows(results, text_columns=("id", "status", "message", "worker"))
    assert 1 <= len(kept) < 10
    assert "interrupted" in (f.parent / "int" / "study.log").read_text()
    df = sweep(f, client=client)
    assert list(df["shock.amplitude"]) == [10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0,
                                           90.0, 100.0]
    assert (df["status"] == "ok").all()
    by_id = {r["id"]: r for r in kept}
    for _, r in df.iterrows():
        if r["id"] in by_id:            # a kept row is not run again
            assert r["wall_s"] == by_id[r["id"]]["wall_s"]
    log = (f.parent / "int" / "study.log").read_text().splitlines()
    assert log[-1].endswith(f"{10 - len(kept)} run now")


# ------------------------------------------------------------------ bad study files
@pytest.mark.parametrize("text, line, what", [
    ('base = "case"\n[parameters]\n"shock.amplitud" = [1.0]\n', 3, "unknown parameter"),
    ('base = "case"\n[threshold]\nparameter = "shock.amplitude"\nlow = 100.0\nhigh = 50.0\n'
     'criterion = "contact"\n', 5, "bad bracket"),
    ('base = "case"\n[threshold]\nparameter = "shock.amplitude"\nlow = 1.0\nhigh = 5.0\n'
     'criterion = "min_clearence < 2e-9"\n', 6, "unknown metric"),
    ('base = "case"\n[threshold]\nparameter = "shock.amplitude"\nlow = 1.0\nhigh = 5.0\n'
     'criterion = "contact and"\n', 6, "does not parse"),
    ('base = "case"\nprofle = "legacy"\n', 2, "unknown key"),
    ('base = "case"\n[parameters]\ndt = [1e-6,\n  2e-6]\nrpm = "fast"\n', 5, "non-empty list"),
    ('base = "case"\nstart = "steady"\n', 2, "not supported yet"),
    ('base = "case"\ntf = [1\n', 2, "not valid TOML"),
])
def test_bad_study_file_is_exit_2_naming_file_and_line(case_dir, capsys, text, line, what):
    f = _write(case_dir.parent / "bad.toml", text)
    from cml_dluls.studies import definition
    if what == "not supported yet" and definition.run_accepts_start():
        pytest.skip("the run accepts start=")
    assert cli.main(["sweep", str(f)]) == 2
    err = capsys.readouterr().err
    assert f"error: bad.toml:{line}:" in err and what in err, err


def test_list_parameters_is_the_same_in_both_deck_dialects(case_dir, tmp_path, capsys):
    d64 = tmp_path / "v64"
    d64.mkdir()
    assert cli.main(["convert", str(case_dir / "dynamics.def"), str(d64 / "dynluls.def")]) == 0
    capsys.readouterr()
    assert cli.main(["sweep", "--list-parameters", str(case_dir)]) == 0
    v51 = capsys.readouterr().out.splitlines()
    assert cli.main(["sweep", "--list-parameters", str(d64)]) == 0
    v64 = capsys.readouterr().out.splitlines()
    assert v51[1:] == v64[1:]
    names = {ln.split()[0]: ln.split()[1:3] for ln in v51[2:]}
    for name in ("shock.amplitude", "shock.pulse_width", "shock.start", "tf", "dt", "rpm",
                 "radius", "skew", "gram_load", "dimple.gap", "dimple.preload", "limiter1.gap",
                 "limiter1.preload", "actuator.speed", "ramp.scale"):
        assert name in names
    assert names["shock.amplitude"] == ["G", "125.0"]
    assert names["gram_load"] == ["kg", "0.00125"]


def test_example3_safe_shock_study_parses():
    from cml_dluls.studies.definition import read_study
    s = read_study(ROOT / "example3" / "safe-shock.toml")
    assert s.threshold.parameter == "shock.amplitude" and s.base == (ROOT / "example3").resolve()
    assert len(s.combinations()) == 5 and s.tf == 3.0e-3
