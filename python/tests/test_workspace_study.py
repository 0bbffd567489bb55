"""workspace() against `stewart workspace --json`, its per-point arrays,
certified bounds; run_study() against `stewart run`; read_table()."""

import threading

import numpy as np
import pytest

import stewart


@pytest.mark.parametrize("preset", ["table1", "table2"])
def test_volumes_equal_the_cli(preset, cli_json):
    d = stewart.Design.preset(preset)
    ref = cli_json("workspace", "--preset", preset, "--grid-step", "2")
    w = stewart.workspace(d, grid_step=2.0)
    assert w["theta_deg"].tolist() == [lv["theta_deg"] for lv in ref["levels"]]
    assert w["volume"].tolist() == [lv["volume"] for lv in ref["levels"]]
    assert w["volume_top"] == ref["volume"] and w["grid_points"] == ref["grid_points"]


def test_points_add_up_to_the_volumes(table1):
    w = stewart.workspace(table1, points=True, grid_step=3.0, theta_max_deg=10)
    p = w["points"]
    n = w["grid_points"]
    assert all(len(p[k]) == n for k in ("x", "y", "z", "level", "failure"))
    assert p["level"].dtype == np.int8 and p["failure"].dtype == np.uint8
    for k, v in enumerate(w["volume"]):
        assert (p["level"] >= k).sum() * 27.0 == v
    top = len(w["volume"]) - 1
    assert (p["failure"][p["level"] == top] == 0).all()
    assert (p["failure"][p["level"] < top] > 0).all()


def test_points_equal_the_cli_points_file(table1, cli, tmp_path):
    pl = pytest.importorskip("polars", reason="the CLI's points file is Parquet")
    w = stewart.workspace(table1, points=True, grid_step=3.0, theta_max_deg=10)
    p = w["points"]
    f = tmp_path / "points.parquet"
    r = cli("workspace", "--preset", "table1", "--grid-step", "3", "--theta-max", "10", "--points", f)
    assert r.returncode == 0, r.stderr
    ref = pl.read_parquet(f)
    names = np.array(stewart.FAILURE_NAMES)
    mine = pl.DataFrame(
        {"x": p["x"], "y": p["y"], "z": p["z"], "lv": p["level"].astype(np.int32), "ff": names[p["failure"]]}
    )
    j = ref.join(mine, on=["x", "y", "z"], how="left")
    assert len(ref) == w["grid_points"] and j["lv"].null_count() == 0
    np.testing.assert_array_equal(j["lv"].to_numpy(), j["level"].to_numpy())
    np.testing.assert_array_equal(j["ff"].to_numpy(), j["first_failure"].to_numpy())


def test_certified_bounds_bracket_the_grid(table1):
    w = stewart.workspace(table1, grid_step=2.0, certify=True, certify_gap=0.2)
    assert (w["volume_inner"] <= w["volume"]).all() and (w["volume"] <= w["volume_outer"]).all()
    assert w["gap_reached"] and (w["gap"] <= 0.2).all()


def test_bad_settings_raise(table1):
    with pytest.raises(ValueError, match="grid_step"):
        stewart.workspace(table1, grid_step=-1)
    with pytest.raises(ValueError, match="unknown workspace setting `no_such_setting`"):
        stewart.workspace(table1, no_such_setting=1)
    with pytest.raises(ValueError, match="invalid value for `grid_step`: \"2\""):
        stewart.workspace(table1, grid_step="2")
    with pytest.raises(ValueError, match="`theta_max_deg`: NaN"):
        stewart.workspace(table1, theta_max_deg=float("nan"))


def test_the_gil_is_released_while_computing(table1):
    """A Python thread keeps running while a workspace is evaluated: it
    counts during most of the call, not only in the one switch interval
    (5 ms) it would get if the call held the GIL."""
    import time

    ticks = [0]
    running = [True]

    def count():
        while running[0]:
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.3)
        a, t0 = ticks[0], time.perf_counter()
        time.sleep(0.3)
        rate = (ticks[0] - a) / (time.perf_counter() - t0)
        before, t0 = ticks[0], time.perf_counter()
        stewart.workspace(table1, grid_step=0.6)
        elapsed = time.perf_counter() - t0
        during = ticks[0] - before
    finally:
        running[0] = False
        t.join()
    assert elapsed > 0.2
    # held: at most a switch interval's worth (5 ms of ~0.5 s: 1 %)
    assert during > 0.1 * rate * elapsed, (during, rate, elapsed)


def test_parallel_calls_from_threads_agree(table1, table2):
    from concurrent.futures import ThreadPoolExecutor

    from conftest import path_poses

    poses = path_poses(20_000, 70.0)
    want = [stewart.ik(d, poses) for d in (table1, table2)]
    with ThreadPoolExecutor(8) as ex:
        got = list(ex.map(lambda k: stewart.ik((table1, table2)[k % 2], poses), range(16)))
    for k, g in enumerate(got):
        np.testing.assert_array_equal(g.lengths, want[k % 2].lengths)
        np.testing.assert_array_equal(g.failure, want[k % 2].failure)


STUDY = """schema: 1
name: pystudy
kind: workspace
design:
  preset: table1
sweep:
  product:
    r2: [20, 25]
    lmax: [85, 90]
workspace:
  grid_step: 4.0
  theta_max_deg: 10
  theta_step_deg: 5
  azimuths: 6
output:
  formats: [parquet, csv]
"""


def test_a_study_from_python_equals_the_cli_run(tmp_path, cli):
    f = tmp_path / "s.yaml"
    f.write_text(STUDY)
    out, report = stewart.run_study(f, out=tmp_path / "py", threads=2, progress=False)
    assert out == tmp_path / "py" and report["units"] == 4 and report["failed"] == 0
    assert report["evaluated"] == 4 and any(p.name == "designs.parquet" for p in report["files"])
    p = cli("run", f, "--out", tmp_path / "cli", "--progress", "none")
    assert p.returncode == 0, p.stderr
    from conftest import read_csv

    a = read_csv(out / "designs.csv")
    b = read_csv(tmp_path / "cli" / "designs.csv")
    assert a.keys() == b.keys() and len(a["volume"]) == 4
    for c in a:
        if c != "eval_seconds":
            np.testing.assert_array_equal(a[c], b[c], err_msg=c)
    frames = [m for m in ("polars", "pandas") if _importable(m)]
    if frames:
        t = stewart.read_table(out)
        assert type(t).__module__.split(".")[0] == frames[0]
        assert list(t.columns) == list(a.keys()) and len(t) == 4
        assert stewart.read_table(out, "designs").shape == t.shape
    # a second run resumes from the journal and evaluates nothing
    _, again = stewart.run_study(f, out=tmp_path / "py", progress=False)
    assert (again["skipped"], again["evaluated"]) == (4, 0)


def _importable(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


def test_study_errors(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(STUDY.replace("grid_step: 4.0", "grid_step: -4.0"))
    with pytest.raises(ValueError, match="grid_step"):
        stewart.run_study(f, out=tmp_path / "o", progress=False)
    with pytest.raises(ValueError, match="missing.yaml"):
        stewart.run_study(tmp_path / "missing.yaml")
    with pytest.raises(ValueError, match="threads"):
        stewart.run_study(f, threads=0)
    with pytest.raises(ValueError, match="threads"):
        stewart.run_study(f, threads=-3)
    with pytest.raises(ValueError, match="run.json"):
        stewart.read_table(tmp_path)


def test_ctrl_c_stops_a_study_and_a_rerun_resumes(tmp_path):
    import os
    import signal
    import time

    f = tmp_path / "s.yaml"
    f.write_text(
        STUDY.replace("r2: [20, 25]", "r2: [16, 18, 20, 22, 24, 26, 28, 30]")
        .replace("lmax: [85, 90]", "lmax: [84, 86, 88, 90]")
        .replace("grid_step: 4.0", "grid_step: 1.0")
        .replace("theta_max_deg: 10", "theta_max_deg: 20")
    )
    out = tmp_path / "o"
    timer = threading.Timer(0.4, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        stewart.run_study(f, out=out, threads=2, progress=False)
    stopped_after = time.perf_counter() - t0
    journal = (out / "journal.jsonl").read_text().splitlines()
    _, report = stewart.run_study(f, out=out, progress=False)
    assert report["units"] == 32 and report["failed"] == 0
    # some designs were kept from the stopped run, the rest evaluated now
    assert 0 < report["skipped"] < 32, (report["skipped"], stopped_after, len(journal))
    assert report["skipped"] + report["evaluated"] == 32
