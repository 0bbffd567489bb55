"""ik, lengths, fk and fk_all against the CLI on the Table 1 and Table 2
designs; shapes and dtypes; bad input raises ValueError."""

import numpy as np
import pytest

import stewart
from conftest import path_poses, read_csv, write_csv

COLS = ["x", "y", "z", "roll", "pitch", "yaw"]


def _write_poses(path, poses):
    write_csv(path, {c: poses[:, i] for i, c in enumerate(COLS)})


@pytest.mark.parametrize("preset,z0", [("table1", 70.0), ("table2", 60.0)])
def test_batch_ik_equals_the_cli(preset, z0, cli, tmp_path):
    d = stewart.Design.preset(preset)
    poses = path_poses(2000, z0)
    poses[::7, 2] += 40  # some unreachable
    poses[3::7, 2] -= 35
    _write_poses(tmp_path / "p.csv", poses)
    p = cli("ik", "--preset", preset, "--poses", tmp_path / "p.csv", "--out", tmp_path / "o.csv", "--condition")
    assert p.returncode == 0, p.stderr
    ref = read_csv(tmp_path / "o.csv")
    r = stewart.ik(d, poses, condition=True)
    prefix = "l" if preset == "table1" else "s"
    want = np.column_stack([ref[f"{prefix}{i}"] for i in range(1, 7)])
    np.testing.assert_array_equal(np.isnan(r.lengths), np.isnan(want))
    np.testing.assert_array_equal(r.lengths[~np.isnan(want)], want[~np.isnan(want)])
    np.testing.assert_array_equal(r.reachable, ref["reachable"])
    names = np.array(stewart.FAILURE_NAMES)[r.failure]
    np.testing.assert_array_equal(names, ref["first_failure"])
    assert 0 < r.reachable.sum() < len(poses)
    np.testing.assert_allclose(r.condition, ref["condition"], rtol=1e-12)
    # lengths() is ik's first column alone
    np.testing.assert_array_equal(stewart.lengths(d, poses), r.lengths)


@pytest.mark.parametrize("preset,pose", [("table1", [3, 1, 72, 5, 2, 1]), ("table2", [2, -1, 40, 5, 0, 3])])
def test_one_pose_equals_cli_ik(preset, pose, cli_json):
    d = stewart.Design.preset(preset)
    ref = cli_json("ik", "--preset", preset, "--pose", ",".join(map(str, pose)))
    key = "length" if preset == "table1" else "s"
    r = stewart.ik(d, pose)
    assert r.lengths.shape == (6,)
    assert r.lengths.tolist() == [s[key] for s in ref["struts"]]
    assert r.reachable is ref["reachable"]
    assert isinstance(r.failure, int) and np.isnan(r.condition)


def test_shapes_and_dtypes(table1):
    poses = path_poses(10, 70.0)
    r = stewart.ik(table1, poses)
    assert r.lengths.shape == (10, 6) and r.lengths.dtype == np.float64
    assert r.reachable.shape == (10,) and r.reachable.dtype == np.bool_
    assert r.failure.dtype == np.uint8 and r.condition.dtype == np.float64
    # any float dtype, any memory layout
    a = stewart.lengths(table1, np.asfortranarray(poses.astype(np.float32)))
    np.testing.assert_allclose(a, r.lengths, rtol=1e-6)
    assert stewart.lengths(table1, poses[::2]).shape == (5, 6)
    assert stewart.lengths(table1, np.empty((0, 6))).shape == (0, 6)
    f = stewart.fk(table1, r.lengths)
    assert f.poses.shape == (10, 6) and f.converged.dtype == np.bool_
    assert f.iterations.dtype == np.uint32 and f.max_length_error.dtype == np.float64


def test_bad_input_raises(table1):
    with pytest.raises(ValueError, match=r"\(6,\) or \(n, 6\)"):
        stewart.ik(table1, np.zeros((3, 5)))
    bad = path_poses(5, 70.0)
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match="row 3.*pitch"):
        stewart.ik(table1, bad)
    with pytest.raises(ValueError, match="strut_diameter"):
        stewart.ik(table1, bad[:2], strut_diameter=-1)
    with pytest.raises(ValueError, match="method"):
        stewart.fk(table1, [67.5] * 6, method="newton")
    with pytest.raises(ValueError, match="formulation"):
        stewart.fk(table1, [67.5] * 6, formulation="f4")
    with pytest.raises(ValueError, match="row 1.*l3"):
        stewart.fk(table1, [[67.5] * 6, [67.5, 67.5, -1, 67.5, 67.5, 67.5]])
    with pytest.raises(ValueError, match="tol"):
        stewart.fk(table1, [67.5] * 6, tol=1.0)
    with pytest.raises(ValueError, match="max_iter"):
        stewart.fk(table1, [67.5] * 6, max_iter=-1)
    with pytest.raises(ValueError, match="guess"):
        stewart.fk(table1, [67.5] * 6, guess=[0, 0, 70])
    with pytest.raises(ValueError, match="reference.*roll"):
        stewart.fk_all(table1, [67.5] * 6, reference=[0, 0, 70, np.nan, 0, 0])


@pytest.mark.parametrize("preset,z0", [("table1", 70.0), ("table2", 60.0)])
def test_fk_replay_recovers_the_path_and_equals_the_cli(preset, z0, cli, tmp_path):
    d = stewart.Design.preset(preset)
    poses = path_poses(500, z0)
    r = stewart.ik(d, poses)
    assert r.reachable.all()
    f = stewart.fk(d, r.lengths)
    assert f.converged.all()
    np.testing.assert_allclose(f.poses, poses, atol=1e-8)
    assert f.max_length_error.max() < 1e-9
    prefix = "l" if preset == "table1" else "s"
    write_csv(tmp_path / "l.csv", {f"{prefix}{i + 1}": r.lengths[:, i] for i in range(6)})
    p = cli("fk", "--preset", preset, "--lengths-file", tmp_path / "l.csv", "--out", tmp_path / "o.csv")
    assert p.returncode == 0, p.stderr
    ref = read_csv(tmp_path / "o.csv")
    np.testing.assert_array_equal(f.poses, np.column_stack([ref[c] for c in COLS]))
    np.testing.assert_array_equal(f.iterations, ref["iterations"])


def test_one_fk_solve_equals_cli_fk(table1, cli_json):
    q = [66, 69, 71, 70.5, 70.7, 69]
    ref = cli_json("fk", "--preset", "table1", "--lengths", ",".join(map(str, q)))
    f = stewart.fk(table1, q)
    assert f.converged is True is ref["converged"]
    assert f.iterations == ref["iterations"]
    assert f.max_length_error == pytest.approx(ref["max_length_error"], abs=1e-12)
    np.testing.assert_allclose(f.poses, [ref["pose"][c] for c in COLS], rtol=0, atol=1e-12)
    g = stewart.fk(table1, q, guess=[3, 1, 72, 4, 2, 1], method="dfp", formulation="f1")
    np.testing.assert_allclose(g.poses, f.poses, atol=1e-6)


def test_fk_all_equals_cli(table1, cli_json):
    q = stewart.lengths(table1, [2, 1, 68, 5, -3, 4])
    ref = cli_json("fk", "--preset", "table1", "--lengths", ",".join(repr(float(v)) for v in q), "--all")
    a = stewart.fk_all(table1, q)
    assert a["real"] == ref["real"] == len(a["poses"])
    assert (a["finite"], a["paths"], a["layout"]) == (ref["finite"], ref["paths"], ref["layout"])
    want = np.array([[s["pose"][c] for c in COLS] for s in ref["solutions"]])
    np.testing.assert_allclose(a["poses"], want, atol=1e-9)
    np.testing.assert_allclose(a["poses"][0], [2, 1, 68, 5, -3, 4], atol=1e-9)
    assert a["poses"].shape == (a["real"], 6) and a["condition"].shape == (a["real"],)
    assert (np.diff(a["distance"]) >= 0).all()
    assert a["complete"] is ref["complete"] is True and a["complete_reason"] is ref["complete_reason"] is None
    assert a["singular"].shape == (a["real"],) and a["singular"].dtype == np.bool_
    assert a["singular"].tolist() == [s["singular"] for s in ref["solutions"]]
    with pytest.raises(ValueError, match=r"\(6,\)"):
        stewart.fk_all(table1, [1, 2, 3])


def test_fk_all_reports_a_double_root(table1):
    # At this singular pose the source pose is a real double root.
    q = stewart.lengths(table1, [0, 0, 70, 0, 0, -90])
    a = stewart.fk_all(table1, q, reference=[0, 0, 70, 0, 0, -90])
    assert a["real"] >= 1 and a["singular"][0]
    np.testing.assert_allclose(a["poses"][0], [0, 0, 70, 0, 0, -90], atol=1e-4)
    assert a["complete"] is True


def test_lengths_into_a_given_array(table1):
    poses = path_poses(1000, 70.0)
    out = np.full((1000, 6), np.nan)
    got = stewart.lengths(table1, poses, out=out)
    assert got is out
    np.testing.assert_array_equal(out, stewart.ik(table1, poses).lengths)
    with pytest.raises(ValueError, match=r"out: shape"):
        stewart.lengths(table1, poses, out=np.empty((999, 6)))
    with pytest.raises(ValueError, match="out"):
        stewart.lengths(table1, poses, out=np.empty((1000, 6), dtype=np.float32))
    with pytest.raises(ValueError, match="C-contiguous"):
        stewart.lengths(table1, poses, out=np.empty((6, 1000)).T)


def test_converged_is_the_clis_definition(table1, cli_json):
    """A solve whose objective is within tol but whose lengths are off by
    3e-2 is not converged, in Python as in `stewart fk --lengths`."""
    lengths = [68.26780494066118, 75.22296569970833, 76.74908092417917,
               74.65433397998447, 68.29098734736895, 72.99993694530342]
    solver = dict(formulation="f2", method="steepest", tol=1e-6)
    r = stewart.fk(table1, np.array([lengths]), **solver)
    ref = cli_json("fk", "--preset", "table1", "--lengths", ",".join(map(repr, lengths)),
                   "--formulation", "f2", "--method", "steepest", "--tol", "1e-6")
    assert ref["converged"] is False
    assert bool(r.converged[0]) is False
    assert r.max_length_error[0] == ref["max_length_error"] > 1e-3


def test_a_huge_max_iter_is_a_value_error_with_the_range(table1):
    """An integer beyond 64 bits is refused with the range, like 0 is, not
    with the conversion's OverflowError."""
    with pytest.raises(ValueError, match=r"invalid value for `max_iter`: 1180591620717411303424 \(allowed: 1 to 1000000\)"):
        stewart.fk(table1, [67.5] * 6, max_iter=2**70)
    with pytest.raises(ValueError, match=r"`max_iter`: -1180591620717411303424"):
        stewart.fk(table1, [67.5] * 6, max_iter=-(2**70))
