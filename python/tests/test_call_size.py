"""A call's size changes how it runs, never what it returns: a small batch
runs on the calling thread, a large one on every core and in spans with a
look for Ctrl-C between two (lengths: 2^20 poses a span, ik: 2^16, fk: 4096
rows). The same poses give the same bits whatever the call's size, a long
fk replay equals the command line's, and Ctrl-C stops a long ik or fk."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import stewart
from conftest import path_poses, read_csv, write_csv

COLS = ["x", "y", "z", "roll", "pitch", "yaw"]


def _poses(n, z0):
    p = path_poses(n, z0)
    p[::7, 2] += 40  # some unreachable
    p[3::11, 3] += 60  # some past the joint cones
    return p


def _in_calls(f, poses, size):
    """`f` over `poses` in calls of `size` rows, the results stacked."""
    parts = [f(poses[s : s + size]) for s in range(0, len(poses), size)]
    return [np.concatenate(c) for c in zip(*parts)]


@pytest.mark.parametrize("preset,z0", [("table1", 70.0), ("table2", 60.0)])
@pytest.mark.parametrize("condition", [False, True])
def test_ik_does_not_depend_on_the_size_of_the_call(preset, z0, condition):
    d = stewart.Design.preset(preset)
    poses = _poses(70_000, z0)  # more than one span of 2^16
    whole = stewart.ik(d, poses, condition=condition)
    assert 0 < whole.reachable.sum() < len(poses)
    for size in (1, 10, 4096, 4097, 65536):
        rows = poses if size > 1 else poses[:3000]
        parts = _in_calls(lambda p: stewart.ik(d, p, condition=condition), rows, size)
        for got, want in zip(parts, whole):
            np.testing.assert_array_equal(got, want[: len(rows)], err_msg=f"calls of {size}")
    one = stewart.ik(d, poses[5], condition=condition)
    np.testing.assert_array_equal(one.lengths, whole.lengths[5])
    assert one.failure == whole.failure[5]


@pytest.mark.parametrize("preset,z0", [("table1", 70.0), ("table2", 60.0)])
def test_lengths_do_not_depend_on_the_size_of_the_call(preset, z0):
    d = stewart.Design.preset(preset)
    n = (1 << 20) + 4099  # more than one span of 2^20
    poses = _poses(n, z0)
    whole = stewart.lengths(d, poses)
    np.testing.assert_array_equal(whole, stewart.ik(d, poses).lengths)
    out = np.full((n, 6), -1.0)
    assert stewart.lengths(d, poses, out=out) is out
    np.testing.assert_array_equal(out, whole)
    for size in (1, 3, 4096, 4097, 100_000):
        rows = poses if size > 1000 else poses[:2000]
        (got,) = _in_calls(lambda p: (stewart.lengths(d, p),), rows, size)
        np.testing.assert_array_equal(got, whole[: len(rows)], err_msg=f"calls of {size}")
    np.testing.assert_array_equal(stewart.lengths(d, poses[17]), whole[17])
    np.testing.assert_array_equal(stewart.lengths(d, list(poses[17])), whole[17])


def test_a_bad_pose_in_a_later_span_names_its_row(table1):
    poses = path_poses((1 << 20) + 10, 70.0)
    poses[(1 << 20) + 3, 4] = np.nan
    with pytest.raises(ValueError, match=rf"^poses row {(1 << 20) + 3}: invalid value for `pitch`"):
        stewart.lengths(table1, poses)
    with pytest.raises(ValueError, match=rf"^poses row {(1 << 20) + 3}: invalid value for `pitch`"):
        stewart.ik(table1, poses)


def test_a_long_fk_replay_equals_the_cli(table1, cli, tmp_path):
    poses = path_poses(10_000, 70.0)  # three spans of 4096 rows
    q = stewart.lengths(table1, poses)
    f = stewart.fk(table1, q)
    assert f.converged.all()
    write_csv(tmp_path / "l.csv", {f"l{i + 1}": q[:, i] for i in range(6)})
    p = cli("fk", "--preset", "table1", "--lengths-file", tmp_path / "l.csv", "--out", tmp_path / "o.csv")
    assert p.returncode == 0, p.stderr
    ref = read_csv(tmp_path / "o.csv")
    np.testing.assert_array_equal(f.poses, np.column_stack([ref[c] for c in COLS]))
    np.testing.assert_array_equal(f.iterations, ref["iterations"])
    # One row from the solution of the row before it is that row of the
    # replay.
    k = 4096
    one = stewart.fk(table1, q[k], guess=f.poses[k - 1])
    np.testing.assert_allclose(one.poses, f.poses[k], rtol=0, atol=1e-12)


def _interrupted(call, after_s):
    """Runs `call` with a SIGINT sent `after_s` in: (seconds taken, whether
    the call returned)."""
    timer = threading.Timer(after_s, lambda: os.kill(os.getpid(), signal.SIGINT))
    returned = False
    t0 = time.perf_counter()
    timer.start()
    try:
        call()
        returned = True
    except KeyboardInterrupt:
        pass
    finally:
        timer.cancel()
    return time.perf_counter() - t0, returned


def test_ctrl_c_stops_a_long_fk(table1):
    # Hooke-Jeeves: a pattern search, far slower per row than Newton's
    # method (tens of seconds for these rows).
    q = stewart.lengths(table1, path_poses(400_000, 70.0))
    seconds, returned = _interrupted(lambda: stewart.fk(table1, q, method="hooke-jeeves"), 0.5)
    assert not returned
    assert seconds < 5


def test_ctrl_c_stops_a_long_ik(table1):
    # Strut distances and condition numbers: about 3 µs a pose on one core.
    poses = np.tile(path_poses(1000, 70.0), (2000, 1))  # about 6 s of work
    seconds, returned = _interrupted(
        lambda: stewart.ik(table1, poses, strut_diameter=2.0, condition=True), 0.3
    )
    assert not returned
    assert seconds < 2


def test_an_unaligned_contiguous_array_is_taken_as_an_aligned_copy():
    d = stewart.Design.preset("table1")
    poses = np.array([[0, 0, 70, 0, 0, 0], [3, -2, 72, 5, -4, 10]], dtype=np.float64)
    raw = np.frombuffer(b"\0" + poses.tobytes(), dtype="<f8", offset=1).reshape(-1, 6)
    assert raw.flags.c_contiguous and not raw.flags.aligned
    np.testing.assert_array_equal(stewart.lengths(d, raw), stewart.lengths(d, poses))
    one = np.frombuffer(b"\0" + poses[1].tobytes(), dtype="<f8", offset=1)
    assert not one.flags.aligned
    np.testing.assert_array_equal(stewart.ik(d, one).lengths, stewart.ik(d, poses[1]).lengths)
