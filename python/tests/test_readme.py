"""The Python examples of the docs run as written (in a copy of `studies/`):
the Python guide's (`python/README.md`) and the project README's tour."""

import contextlib
import io
import os
import re
import shutil

from conftest import REPO


def run_example(page, tmp_path):
    """Runs the block after `<!-- README example: ... -->` of `page` (relative
    to the repository) in `tmp_path`; returns the lines it printed."""
    text = (REPO / page).read_text()
    m = re.search(r"<!-- README example:[^>]*-->\n```python\n(.*?)```", text, re.S)
    assert m, f"the Python example of {page}"
    shutil.copytree(REPO / "studies", tmp_path / "studies")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    printed = io.StringIO()
    try:
        with contextlib.redirect_stdout(printed):
            exec(compile(m.group(1), page, "exec"), {})
    finally:
        os.chdir(cwd)
    return printed.getvalue().splitlines()


def test_the_readme_example_runs(tmp_path):
    import pytest

    pytest.importorskip("polars", reason="the example reads the study table with polars")
    lines = run_example("python/README.md", tmp_path)
    assert lines[0].startswith("(100000, 6) 1.0 none")
    assert lines[1].startswith("True ") and float(lines[1].split()[1]) < 1e-9
    assert (tmp_path / "results" / "py_sweep" / "designs.parquet").is_file()


def test_the_project_readme_tour_runs(tmp_path):
    assert run_example("README.md", tmp_path) == ["True True True"]
