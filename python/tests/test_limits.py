"""Limits of a certification from Python: the minimum gap, the box budget,
Ctrl-C during workspace() and during run_study()."""

import os
import signal
import threading
import time

import pytest

import stewart


def test_a_gap_below_the_floor_is_a_value_error(table1):
    with pytest.raises(ValueError, match=r"certify_gap.*1e-9.*\[0\.0001, 1\]"):
        stewart.workspace(table1, certify=True, certify_gap=1e-9)


def test_the_budget_returns_the_bounds_so_far(table1):
    w = stewart.workspace(
        table1, grid_step=2.0, theta_max_deg=5, certify=True,
        certify_gap=0.001, certify_max_boxes=30000,
    )
    assert w["certify_budget_reached"] and not w["gap_reached"]
    assert "certify_max_boxes" in w["certify_stopped"]
    assert w["certify_boxes_classified"] >= 30000
    assert (w["volume_inner"] > 0).all() and (w["volume_inner"] < w["volume_outer"]).all()


def _interrupt_after(seconds):
    timer = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    return timer


def test_ctrl_c_stops_a_certification(table1):
    t0 = time.perf_counter()
    _interrupt_after(1.0)
    with pytest.raises(KeyboardInterrupt):
        stewart.workspace(table1, certify=True, certify_gap=0.0001)
    assert time.perf_counter() - t0 < 10


STUDY = """schema: 1
name: stop-in-certify
kind: workspace
design: {preset: table1}
workspace: {grid_step: 1, theta_max_deg: 20, certify: true, certify_gap: 0.0001}
output: {formats: [csv], pictures: false}
"""


def test_ctrl_c_stops_a_study_inside_a_certification(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text(STUDY)
    out = tmp_path / "o"
    t0 = time.perf_counter()
    _interrupt_after(1.5)
    with pytest.raises(KeyboardInterrupt):
        stewart.run_study(f, out=out, threads=2, progress=False)
    assert time.perf_counter() - t0 < 10
    # The one design was stopped: nothing journaled after the header.
    assert len((out / "journal.jsonl").read_text().splitlines()) == 1
