"""Compares two results trees file by file, all columns but timings.

A refactoring must leave every shipped table as it was. Run every shipped
study and `stewart reproduce` with the old and the new binary into two
folders, then:

    python3 tests/python/compare_results.py OLD_DIR NEW_DIR

Tables (CSV, and Parquet when pyarrow is installed) must have the same
columns in the same order and the same values in every column except the
timing columns (names ending in `_ns`, `_us`, `_ms`, `_seconds` or
`seconds`, and the wall-clock fields of `run.json`). Journals
(`journal.jsonl`) must hold the same lines in any order (units run in
parallel), timing fields aside; the directory lock is skipped. Other files
(YAML, JSON, VTK, PLY, SVG, PNG) must be byte-identical, except the JSON
timing fields. The report page (`report.html`) is skipped: it is drawn from
the tables compared, timings included. Prints one line per difference and
exits 1 if there is any.
"""
import csv
import json
import pathlib
import sys

TIMING_SUFFIXES = ("_ns", "_us", "_ms", "_seconds", "seconds", "_s_wall")
RUN_JSON_TIMING = {"created", "seconds", "wall_seconds", "elapsed_seconds"}


def timing(name):
    return name.endswith(TIMING_SUFFIXES) or name in RUN_JSON_TIMING


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return (rows[0], rows[1:]) if rows else ([], [])


def compare_columns(rel, cols_a, rows_a, cols_b, rows_b, problems):
    if cols_a != cols_b:
        problems.append(f"{rel}: columns differ: {cols_a} vs {cols_b}")
        return
    if len(rows_a) != len(rows_b):
        problems.append(f"{rel}: {len(rows_a)} rows vs {len(rows_b)}")
        return
    keep = [i for i, c in enumerate(cols_a) if not timing(c)]
    for n, (ra, rb) in enumerate(zip(rows_a, rows_b)):
        for i in keep:
            if ra[i] != rb[i]:
                problems.append(
                    f"{rel}: row {n + 1} column {cols_a[i]}: {ra[i]!r} vs {rb[i]!r}"
                )
                return


def parquet_rows(path):
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    cols = t.column_names
    data = [t.column(c).to_pylist() for c in cols]
    rows = [[repr(data[j][i]) for j in range(len(cols))] for i in range(t.num_rows)]
    meta = {
        k.decode(): v.decode()
        for k, v in (t.schema.metadata or {}).items()
        if not k.startswith(b"ARROW")
    }
    return cols, rows, meta


def strip_timing(v):
    if isinstance(v, dict):
        return {k: strip_timing(x) for k, x in v.items() if not timing(k)}
    if isinstance(v, list):
        return [strip_timing(x) for x in v]
    return v


def journal_lines(path):
    return sorted(
        json.dumps(strip_timing(json.loads(line)), sort_keys=True)
        for line in path.read_text().splitlines()
        if line.strip()
    )


def compare_file(a, b, rel, problems):
    ext = a.suffix.lower()
    if a.name == ".stewart.lock":
        return
    if a.name == "journal.jsonl":
        if journal_lines(a) != journal_lines(b):
            problems.append(f"{rel}: the journals differ")
        return
    if ext == ".csv":
        ca, ra = read_csv(a)
        cb, rb = read_csv(b)
        compare_columns(rel, ca, ra, cb, rb, problems)
    elif ext == ".parquet":
        try:
            ca, ra, ma = parquet_rows(a)
            cb, rb, mb = parquet_rows(b)
        except ImportError:
            return
        compare_columns(rel, ca, ra, cb, rb, problems)
        ma = {k: strip_timing(v) for k, v in ma.items() if not timing(k)}
        mb = {k: strip_timing(v) for k, v in mb.items() if not timing(k)}
        for k in sorted(set(ma) | set(mb)):
            va, vb = ma.get(k), mb.get(k)
            try:
                va, vb = strip_timing(json.loads(va)), strip_timing(json.loads(vb))
            except (TypeError, ValueError):
                pass
            if va != vb:
                problems.append(f"{rel}: metadata {k} differs")
    elif ext == ".json":
        ja = strip_timing(json.loads(a.read_text()))
        jb = strip_timing(json.loads(b.read_text()))
        if ja != jb:
            keys = sorted(k for k in set(ja) | set(jb) if ja.get(k) != jb.get(k))
            problems.append(f"{rel}: differs in {keys}")
    elif a.read_bytes() != b.read_bytes():
        problems.append(f"{rel}: bytes differ")


def main(old, new):
    old, new = pathlib.Path(old), pathlib.Path(new)
    files_a = {p.relative_to(old) for p in old.rglob("*") if p.is_file()}
    files_b = {p.relative_to(new) for p in new.rglob("*") if p.is_file()}
    problems = []
    for rel in sorted(files_a - files_b):
        problems.append(f"{rel}: only in {old}")
    for rel in sorted(files_b - files_a):
        problems.append(f"{rel}: only in {new}")
    same = sorted(p for p in files_a & files_b if p.name != "report.html")
    for rel in same:
        compare_file(old / rel, new / rel, rel, problems)
    for p in problems:
        print(p)
    print(f"{len(same)} files compared, {len(problems)} differences")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1], sys.argv[2]))
