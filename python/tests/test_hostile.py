"""Hostile Python values: containers that hold themselves, nesting too deep
to be a design, and outputs NumPy cannot allocate are ordinary exceptions
(ValueError, MemoryError), not a crash of the interpreter."""

import subprocess
import sys
import textwrap

import pytest

import stewart


def test_a_list_that_holds_itself_is_a_value_error_naming_the_key():
    a = []
    a.append(a)
    with pytest.raises(ValueError, match=r"`base_joints\[0\]`: a list or dict that contains itself"):
        stewart.Design.from_dict({"preset": "table1", "base_joints": a})


def test_a_dict_that_holds_itself_is_a_value_error_naming_the_key():
    d = {}
    d["mass_kg"] = d
    with pytest.raises(ValueError, match=r"`load\.mass_kg`: a list or dict that contains itself"):
        stewart.Design.from_dict({"preset": "table1", "load": d})
    with pytest.raises(ValueError, match=r"contains itself"):
        stewart.workspace(stewart.Design.preset("table1"), grid_step=d)


def test_the_same_list_twice_is_no_cycle():
    # Shared but not self-containing: converted twice, then judged by the
    # design's own checks (six joints of three coordinates each).
    joint = [50.0, 0.0, 0.0]
    with pytest.raises(ValueError) as e:
        stewart.Design.from_dict({"preset": "table1", "base_joints": [joint] * 6})
    assert "contains itself" not in str(e.value)


def test_nesting_deeper_than_a_design_file_may_is_refused():
    deep = [1.0]
    for _ in range(100_000):
        deep = [deep]
    with pytest.raises(ValueError, match=r"nested more than 64 deep"):
        stewart.Design.from_dict({"preset": "table1", "base_joints": deep})
    with pytest.raises(ValueError, match=r"nested more than 64 deep"):
        stewart.Design.from_text("preset: table1\nbase_joints: " + "[" * 100_000 + "\n")


# Run in a child process: the address-space limit would otherwise stay on
# for the rest of the tests. The poses are a sparse file mapped read-only
# (no memory), the limit leaves 2 GiB for the outputs, which need 64 GiB.
OUT_OF_MEMORY = textwrap.dedent(
    """
    import os, resource, tempfile
    import numpy as np
    import stewart

    d = stewart.Design.preset("table1")
    path = os.path.join(tempfile.mkdtemp(), "poses.bin")
    n = (64 << 30) // 48
    with open(path, "wb") as f:
        f.truncate(n * 48)
    poses = np.memmap(path, dtype=np.float64, mode="r", shape=(n, 6))
    with open("/proc/self/status") as f:
        vm = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmSize"))
    hard = resource.getrlimit(resource.RLIMIT_AS)[1]
    resource.setrlimit(resource.RLIMIT_AS, (vm + (2 << 30), hard))
    calls = {
        "lengths": lambda: stewart.lengths(d, poses),
        "ik": lambda: stewart.ik(d, poses),
        "fk": lambda: stewart.fk(d, poses),
        "statics": lambda: stewart.statics(d, poses, speed_mm_s=1.0),
    }
    for name, call in calls.items():
        try:
            call()
            print(name, "no error")
        except MemoryError:
            print(name, "MemoryError")
        except BaseException as e:
            print(name, type(e).__name__)
    os.remove(path)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs RLIMIT_AS and /proc")
def test_outputs_numpy_cannot_allocate_raise_memory_error():
    r = subprocess.run(
        [sys.executable, "-c", OUT_OF_MEMORY], capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.split("\n")[:4] == [
        "lengths MemoryError",
        "ik MemoryError",
        "fk MemoryError",
        "statics MemoryError",
    ], r.stdout + r.stderr[-2000:]
