"""Fixtures: the `stewart` command-line tool the package is checked against.

The binary is `$STEWART_BIN`, else `target/release/stewart` of this checkout,
built with `cargo build --release --bin stewart` when it is missing."""

import json
import os
import pathlib
import signal
import subprocess

import numpy as np
import pytest

import stewart

REPO = pathlib.Path(__file__).resolve().parents[2]

# The Ctrl-C tests send SIGINT to this process. A shell that starts a job in
# the background without job control makes it ignore SIGINT, and Python then
# keeps it ignored: restore Python's own handler so they test the package,
# not how pytest was started.
signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope="session")
def cli_bin() -> pathlib.Path:
    env = os.environ.get("STEWART_BIN")
    if env:
        return pathlib.Path(env)
    exe = REPO / "target" / "release" / "stewart"
    if not exe.is_file():
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "stewart"], cwd=REPO, check=True
        )
    return exe


@pytest.fixture(scope="session")
def cli(cli_bin):
    """Runs the CLI; returns the completed process (check=False)."""

    def run(*args, cwd=None):
        return subprocess.run(
            [str(cli_bin), *map(str, args)], capture_output=True, text=True, cwd=cwd
        )

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    def run(*args):
        p = cli(*args, "--json")
        assert p.returncode == 0, p.stderr
        return json.loads(p.stdout)

    return run


@pytest.fixture(scope="session")
def table1():
    return stewart.Design.preset("table1")


@pytest.fixture(scope="session")
def table2():
    return stewart.Design.preset("table2")


def path_poses(n: int, z0: float) -> np.ndarray:
    """A smooth tool path of n poses around (0, 0, z0)."""
    t = np.arange(n) / max(n, 1)
    return np.stack(
        [
            5 * np.sin(7 * t),
            5 * np.cos(5 * t),
            z0 + 3 * np.sin(3 * t),
            10 * np.sin(2 * t),
            8 * np.cos(4 * t),
            6 * t,
        ],
        axis=1,
    )


def write_csv(path, columns: dict) -> None:
    """A CSV of float columns (as the CLI reads them)."""
    names = list(columns)
    data = np.column_stack([np.asarray(columns[c], dtype=float) for c in names])
    np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")


def read_csv(path) -> dict:
    """A CSV the CLI wrote, column by column: floats (empty: NaN), bools
    (true/false) or strings."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for c in rows[0].keys() if rows else []:
        vals = [r[c] for r in rows]
        if all(v in ("true", "false") for v in vals):
            out[c] = np.array([v == "true" for v in vals])
            continue
        try:
            out[c] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:
            out[c] = np.array(vals)
    return out
