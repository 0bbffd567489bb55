"""The README's Python example runs as written (in a copy of `studies/`)."""

import contextlib
import io
import os
import re
import shutil

from conftest import REPO


def test_the_readme_example_runs(tmp_path):
    import pytest

    pytest.importorskip("polars", reason="the example reads the study table with polars")
    text = (REPO / "README.md").read_text()
    m = re.search(r"<!-- README example:[^>]*-->\n```python\n(.*?)```", text, re.S)
    assert m, "the README's Python example"
    shutil.copytree(REPO / "studies", tmp_path / "studies")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed):
            exec(compile(m.group(1), "README.md", "exec"), {})
    finally:
        os.chdir(cwd)
    lines = printed.getvalue().splitlines()
    assert lines[0].startswith("(100000, 6) 1.0 none")
    assert lines[1].startswith("True ") and float(lines[1].split()[1]) < 1e-9
    assert (tmp_path / "results" / "py_sweep" / "designs.parquet").is_file()
