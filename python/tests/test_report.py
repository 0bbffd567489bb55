"""report(): the page of a results directory, the same as `stewart report`
writes; a directory that is not one is a ValueError naming it."""

import pathlib

import pytest

import stewart

REPO = pathlib.Path(__file__).resolve().parents[2]


def test_the_page_is_the_cli_page(cli, tmp_path):
    d = REPO / "results" / "optimize_pareto"
    ours = stewart.report(d, out=tmp_path / "py.html")
    assert ours == tmp_path / "py.html"
    r = cli("report", d, "--out", tmp_path / "cli.html")
    assert r.returncode == 0, r.stderr
    assert ours.read_bytes() == (tmp_path / "cli.html").read_bytes()
    text = ours.read_text(encoding="utf-8")
    assert 'id="report-data"' in text and "Pareto front of" in text


def test_not_a_results_directory_is_a_value_error(tmp_path):
    with pytest.raises(ValueError, match="not a results directory") as e:
        stewart.report(tmp_path)
    assert str(tmp_path) in str(e.value)
