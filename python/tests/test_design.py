"""Designs: presets, design files, YAML text, explicit joints; show() against
`stewart show --json`; bad designs raise ValueError with the CLI's message."""

import numpy as np
import pytest

import stewart


@pytest.mark.parametrize("name", ["table1", "table2", "table2-beta105", "track"])
def test_show_equals_the_cli(name, cli_json):
    d = stewart.Design.preset(name)
    assert _same(d.show(), cli_json("show", "--preset", name))


def _same(a, b):
    """Nested equality with float tolerance."""
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        return all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        assert len(a) == len(b)
        return all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=1e-15, abs=1e-15)
        return True
    assert a == b
    return True


def test_models_and_names(table1, table2):
    assert (table1.model, table1.name) == ("stewart", "table1")
    assert (table2.model, table2.name) == ("guideway", "table2")
    assert table1.home_pose[2] > 0 and table1.home_pose[3:] == [0.0, 0.0, 0.0]
    assert "table1" in repr(table1)


def test_yaml_text_file_and_path_agree(tmp_path, table1):
    text = "preset: table1\nname: mine\nl_tool: 12\n"
    f = tmp_path / "mine.yaml"
    f.write_text(text)
    a = stewart.Design.from_yaml(text)
    b = stewart.Design.from_yaml(str(f))
    c = stewart.Design.from_yaml(f)
    assert a.show() == b.show() == c.show()
    assert a.name == "mine"
    assert a.show()["platform_joints"] != table1.show()["platform_joints"]


def test_explicit_joints_rebuild_the_preset(table1, table2):
    s = table1.show()
    e = stewart.Design.explicit(
        np.array(s["platform_joints"]),
        base_joints=np.array(s["base_joints"]),
        lmin=s["lmin"],
        lmax=s["lmax"],
        psi_deg=s["psi_deg"],
        joint_axis="home-strut",
    )
    poses = np.array([[0, 0, 70, 0, 0, 0], [3, -2, 68, 5, -4, 7]], dtype=float)
    np.testing.assert_allclose(stewart.lengths(e, poses), stewart.lengths(table1, poses), rtol=1e-14)
    g = table2.show()
    e2 = stewart.Design.explicit(
        g["platform_joints"],
        guideway_start=g["guideway_start"],
        guideway_end=g["guideway_end"],
        l=g["l"],
        psi_deg=g["psi_deg"],
        root=g["root"],
    )
    assert e2.model == "guideway"
    np.testing.assert_allclose(stewart.lengths(e2, poses), stewart.lengths(table2, poses), rtol=1e-14)


def test_bad_designs_raise_value_error_with_the_cli_message(tmp_path, cli):
    with pytest.raises(ValueError, match="table9"):
        stewart.Design.preset("table9")
    bad = tmp_path / "bad.yaml"
    bad.write_text("preset: table1\nr1: -5\n")
    p = cli("show", "--design", bad)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        stewart.Design.from_yaml(bad)
    assert p.stderr.strip() == f"error: {e.value}"
    assert "r1" in str(e.value) and "line 2" in str(e.value)
    with pytest.raises(ValueError, match="r1"):
        stewart.Design.from_text("preset: table1\nr1: -5\n")
    with pytest.raises(ValueError, match="no_such_key"):
        stewart.Design.from_dict({"preset": "table1", "no_such_key": 1})
    with pytest.raises(ValueError, match="platform_joints"):
        stewart.Design.explicit(np.zeros((5, 3)), base_joints=np.zeros((6, 3)), lmin=1, lmax=2)
    with pytest.raises(ValueError, match="missing.yaml"):
        stewart.Design.from_yaml("missing.yaml")
    with pytest.raises(ValueError, match="cannot read design file my_design"):
        stewart.Design.from_yaml("my_design")
    with pytest.raises(ValueError, match=r"`lmin`: NaN \(allowed: a finite number\)"):
        stewart.Design.from_dict({"preset": "table1", "lmin": float("nan")})
    with pytest.raises(ValueError, match=r"base_joints\[2\]\[1\]"):
        stewart.Design.explicit(np.zeros((6, 3)), base_joints=[[0, 0, 0]] * 2 + [[0, np.inf, 0]] * 4, lmin=1, lmax=2)
    with pytest.raises(TypeError):
        stewart.Design.from_yaml(42)

