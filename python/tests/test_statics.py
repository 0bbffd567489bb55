"""`stewart.statics`: the datasheet figures of many poses from NumPy, the
same numbers and names as `stewart statics --json` and
`stewart ik --poses --statics` (the one request layer behind both)."""

import math
import pathlib

import numpy as np
import pytest

import stewart

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAYLOAD = ROOT / "examples" / "payload.yaml"

POSES = np.array(
    [
        [0, 0, 70, 0, 0, 0],
        [4, -3, 76, 5, 2, -10],
        [-6, 2, 80, -3, 4, 20],
        [0, 0, 500, 0, 0, 0],  # out of reach: figures all the same (model 1), reachable False
    ],
    dtype=float,
)


def test_columns_and_values_match_the_cli(cli_json):
    d = stewart.Design.from_file(PAYLOAD)
    out = stewart.statics(d, POSES, speed_mm_s=20, rate_deg_s=5)
    for c in ["force_1_n", "force_worst_6_n", "force_worst_max_n", "stiffness_min_n_per_um",
              "deflection_um", "pose_error_um", "strut_speed_max_mm_s", "payload_max_kg", "reachable"]:
        assert c in out, c
        assert out[c].shape == (len(POSES),)
    assert out["reachable"].dtype == np.bool_
    assert list(out["reachable"]) == [True, True, True, False]
    for i, p in enumerate(POSES[:3]):
        pose = ",".join(f"{v:g}" for v in p)
        j = cli_json("statics", "--design", str(PAYLOAD), "--pose", pose,
                     "--speed-mm-s", "20", "--rate-deg-s", "5")
        for name, v in j["figures"].items():
            assert math.isclose(out[name][i], v, rel_tol=1e-12, abs_tol=1e-12), (name, out[name][i], v)
        for k in range(6):
            assert math.isclose(out[f"force_{k + 1}_n"][i], j["actuator_force_n"][k], rel_tol=1e-12)


def test_one_pose_gives_numbers():
    d = stewart.Design.from_file(PAYLOAD)
    one = stewart.statics(d, [0, 0, 70, 0, 0, 0])
    assert isinstance(one["force_max_n"], float) and one["force_max_n"] > 0
    assert one["force_1_n"] < 0  # the payload compresses the struts
    assert one["reachable"] is True
    assert "strut_speed_max_mm_s" not in one  # no twist given


def test_bad_requests_raise_value_error(table1):
    with pytest.raises(ValueError, match="nothing to compute"):
        stewart.statics(table1, POSES)
    d = stewart.Design.from_file(PAYLOAD)
    with pytest.raises(ValueError) as e:
        stewart.statics(d, POSES, speed_mm_s=-1)
    assert str(e.value) == "invalid value for `speed_mm_s`: -1 (allowed: a speed in mm/s, 0 to 1e9)"
    with pytest.raises(ValueError, match="poses row 0"):
        stewart.statics(d, [[0, 0, 1e12, 0, 0, 0]])


def test_workspace_statics_per_level(table1):
    d = stewart.Design.from_file(PAYLOAD)
    plain = stewart.workspace(d, grid_step=4, theta_max_deg=10)
    w = stewart.workspace(d, grid_step=4, theta_max_deg=10, statics=True)
    # The same volumes, and per level the worst of each figure.
    assert list(w["volume"]) == list(plain["volume"])
    assert w["force_worst_max_n"].shape == w["theta_deg"].shape
    assert (w["force_worst_max_n"] >= w["force_max_n"]).all()
    assert (w["stiffness_min_n_per_um"] > 0).all()
    with pytest.raises(ValueError, match="statics"):
        stewart.workspace(table1, grid_step=4, statics=True)


def test_workspace_statics_twist_matches_the_cli(cli_json):
    d = stewart.Design.from_file(PAYLOAD)
    twist = {"speed_mm_s": 10, "rate_deg_s": 5}
    w = stewart.workspace(d, grid_step=4, theta_max_deg=10, statics=True, statics_twist=twist)
    j = cli_json("workspace", "--design", str(PAYLOAD), "--grid-step", "4", "--theta-max", "10",
                 "--statics", "--twist", "10,5")
    want = [lv["strut_speed_max_mm_s"] for lv in j["levels"]]
    assert len(want) == 3 and all(v > 0 for v in want)
    assert list(w["strut_speed_max_mm_s"]) == want
    assert "strut_speed_max_mm_s" not in stewart.workspace(d, grid_step=4, theta_max_deg=10, statics=True)
    with pytest.raises(ValueError, match="statics_twist"):
        stewart.workspace(d, grid_step=4, statics_twist=twist)
    with pytest.raises(ValueError, match="color_by"):
        stewart.workspace(d, grid_step=4, statics=True, color_by="force_worst_max")
