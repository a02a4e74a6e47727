"""Property tests: broken files raise DataError naming the file, never anything else.

Each text format gets small valid tables (checked to load, as a control), then one
mutation: garbage bytes, a wrong number of fields, a text token in a number, an agent
that is all NaN, an empty or header-only file, bad units, time going backwards.
"""

from __future__ import annotations

import json
import os
import re
import string
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from lure.errors import DataError
from lure.io import load
from lure.io._common import is_number

EXAMPLES = int(os.environ.get("LURE_HYPOTHESIS_EXAMPLES", "50"))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture])
TEXT_FORMATS = ("idtracker", "cats", "collignon", "csv")
NUMERIC_CHARS = set("0123456789.+-eEnaNiIfty")


@pytest.fixture(scope="module")
def workdir() -> Iterator[Path]:
    with tempfile.TemporaryDirectory() as d:
        yield Path(d)


def table(fmt: str, values: np.ndarray) -> tuple[list[str], list[list[str]], str]:
    """(header lines, data rows as fields, delimiter) of a valid file; values (T, N, 2)."""
    t_n, n = values.shape[:2]
    if fmt == "idtracker":
        head = ["\t".join(f"{k}{j + 1}" for j in range(n) for k in ("X", "Y", "ProbId")) + "\t"]
        rows = [[f"{v:.2f}" for j in range(n) for v in (*values[t, j], 0.5)] for t in range(t_n)]
        return head, rows, "\t"
    if fmt == "cats":
        head = ["time\t" + "\t".join(f"{k}{j}" for j in range(n) for k in ("x", "y", "angle"))]
        rows = [[f"{t / 10:g}"] + [f"{v:.4f}" for j in range(n) for v in (*values[t, j], 0.0)]
                for t in range(t_n)]
        return head, rows, "\t"
    if fmt == "collignon":
        head = ["# Time(s) " + " ".join(f"fish{j}{k}" for j in range(n) for k in "XY")]
        rows = [[f"{t:.3f}"] + [f"{v:.3f}" for v in values[t].ravel()] for t in range(t_n)]
        return head, rows, " "
    head = ["time,id,x,y"]
    rows = [[f"{t / 10:g}", f"fish{j}", f"{values[t, j, 0]:.4f}", f"{values[t, j, 1]:.4f}"]
            for t in range(t_n) for j in range(n)]
    return head, rows, ","


def numeric_columns(fmt: str, rows: list[list[str]]) -> list[int]:
    return [0, 2, 3] if fmt == "csv" else list(range(len(rows[0])))


def write(path: Path, head: list[str], rows: list[list[str]], delim: str) -> Path:
    path.write_text("\n".join(head + [delim.join(r) for r in rows]) + "\n")
    return path


def load_plain(path: Path, fmt: str, **kw: object) -> object:
    return load(path, format=fmt, arena=None, max_gap=0, **kw)


def expect_error(path: Path, fmt: str, match: str = "", **kw: object) -> DataError:
    with pytest.raises(DataError) as info:
        load_plain(path, fmt, **kw)
    assert path.name in str(info.value)
    assert match.lower() in str(info.value).lower(), str(info.value)
    return info.value


values_st = st.integers(1, 3).flatmap(lambda n: st.integers(2, 6).flatmap(
    lambda t: st.lists(st.floats(1, 900, allow_nan=False), min_size=t * n * 2,
                       max_size=t * n * 2).map(lambda v: np.reshape(v, (t, n, 2)))))
fmt_st = st.sampled_from(TEXT_FORMATS)
token_st = st.text(string.ascii_letters + "!$%&*/<=>?@^_|~", min_size=1, max_size=8).filter(
    lambda s: not is_number(s))


@SETTINGS
@given(fmt=fmt_st, values=values_st)
def test_valid_tables_load(workdir: Path, fmt: str, values: np.ndarray) -> None:
    """Control: the unmutated tables load, so the tests below fail for the right reason."""
    head, rows, delim = table(fmt, values)
    t = load_plain(write(workdir / f"ok.{fmt}.txt", head, rows, delim), fmt)
    assert t.positions.shape == values.shape
    if fmt != "idtracker":
        np.testing.assert_allclose(t.positions, values, atol=1e-3)


@SETTINGS
@given(data=st.one_of(st.binary(max_size=300), st.text(max_size=200).map(str.encode),
                     st.lists(st.sampled_from(["1", "nan", "x", "\t", " ", ",", "\n", "#",
                                               "X1", "time", "-", "1e9", "\r", "Y1"]),
                              max_size=40).map(lambda p: "".join(p).encode())),
       fmt=st.sampled_from((*TEXT_FORMATS, "auto")))
def test_garbage_bytes(workdir: Path, data: bytes, fmt: str) -> None:
    text = data.decode("utf-8", errors="ignore")
    assume(any(not c.isspace() and c not in NUMERIC_CHARS for c in text) or not text.strip()
           or b"\x00" in data or text != data.decode("utf-8", errors="replace"))
    path = workdir / "garbage.txt"
    path.write_bytes(data)
    expect_error(path, fmt)


@SETTINGS
@given(fmt=fmt_st, values=values_st, where=st.floats(0, 1, exclude_max=True),
       extra=st.booleans())
def test_wrong_column_count(workdir: Path, fmt: str, values: np.ndarray, where: float,
                            extra: bool) -> None:
    head, rows, delim = table(fmt, values)
    k = int(where * len(rows))
    rows[k] = [*rows[k], "1.0"] if extra else rows[k][:-1]
    expect_error(write(workdir / "columns.txt", head, rows, delim), fmt, f"line {k + 2} has")


@SETTINGS
@given(fmt=fmt_st, values=values_st, where=st.floats(0, 1, exclude_max=True),
       col=st.integers(0, 100), token=token_st)
def test_text_in_numbers(workdir: Path, fmt: str, values: np.ndarray, where: float, col: int,
                         token: str) -> None:
    head, rows, delim = table(fmt, values)
    k = int(where * len(rows))
    cols = numeric_columns(fmt, rows)
    c = cols[col % len(cols)]
    rows[k][c] = token
    err = expect_error(write(workdir / "tokens.txt", head, rows, delim), fmt, f"line {k + 2}")
    assert token in str(err) and "not a number" in str(err)


@SETTINGS
@given(fmt=fmt_st, values=values_st, agent=st.integers(0, 2))
def test_all_nan_agent(workdir: Path, fmt: str, values: np.ndarray, agent: int) -> None:
    values = values.copy()
    values[:, agent % values.shape[1]] = np.nan
    head, rows, delim = table(fmt, values)
    expect_error(write(workdir / "nan.txt", head, rows, delim), fmt, "all NaN")


@SETTINGS
@given(fmt=fmt_st, blank=st.sampled_from(["", "\n", "  \n\n", "\t\r\n"]), header=st.booleans(),
       values=values_st)
def test_empty_and_header_only(workdir: Path, fmt: str, blank: str, header: bool,
                               values: np.ndarray) -> None:
    path = workdir / "empty.txt"
    if header:
        path.write_text(table(fmt, values)[0][0] + "\n" + blank)
        expect_error(path, fmt, "header only")
    else:
        path.write_text(blank)
        expect_error(path, fmt, "empty")


@SETTINGS
@given(fmt=st.sampled_from(("cats", "csv", "collignon")), values=values_st,
       units=st.text(string.ascii_letters, min_size=1, max_size=5))
def test_bad_units(workdir: Path, fmt: str, values: np.ndarray, units: str) -> None:
    assume(units.lower() not in ("m", "cm", "mm", "px", "pixel", "pixels"))
    head, rows, delim = table(fmt, values)
    expect_error(write(workdir / "units.txt", head, rows, delim), fmt, "unknown units",
                 units=units)


@SETTINGS
@given(fmt=st.sampled_from(("cats", "csv", "collignon")), values=values_st,
       where=st.floats(0, 1, exclude_max=True), back=st.floats(0, 5))
def test_time_not_increasing(workdir: Path, fmt: str, values: np.ndarray, where: float,
                             back: float) -> None:
    head, rows, delim = table(fmt, values)
    step = values.shape[1] if fmt == "csv" else 1  # csv: one row per agent per frame
    k = step * (1 + int(where * (len(rows) // step - 1)))
    prev = float(rows[k - 1][0])
    for r in rows[k:k + step]:
        r[0] = f"{prev - back:g}"
    err = expect_error(write(workdir / "time.txt", head, rows, delim), fmt)
    assert any(w in str(err) for w in ("time", "twice", "back")), str(err)


json_st = st.recursive(st.none() | st.booleans() | st.integers(-3, 10**6) | st.floats()
                       | st.text(max_size=5),
                       lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=5),
                                                                          c, max_size=3),
                       max_leaves=6)
meta_st = st.dictionaries(st.sampled_from(["fps", "n_frames", "ids", "roles", "identities",
                                           "units", "arena", "provenance"]), json_st, max_size=4)


@SETTINGS
@given(meta=meta_st, values=values_st)
def test_csv_metadata(workdir: Path, meta: dict, values: np.ndarray) -> None:
    """Arbitrary JSON in the '# lure:' line either loads or raises DataError."""
    head, rows, delim = table("csv", values)
    path = write(workdir / "meta.csv", ["# lure: " + json.dumps(meta), *head], rows, delim)
    try:
        t = load_plain(path, "csv")
    except DataError as e:
        assert path.name in str(e)
    else:
        assert t.positions.shape[1:] == values.shape[1:] and np.isfinite(t.fps)


@SETTINGS
@given(content=st.text(max_size=12))
def test_robot_index_contents(workdir: Path, content: str) -> None:
    trial = workdir / "4_grp"
    trial.mkdir(exist_ok=True)
    (trial / "trajectories_nogaps.txt").write_text("X1\tY1\tProbId1\tX2\tY2\tProbId2\t\n"
                                                   "1\t2\t1\t3\t4\t1\n5\t6\t1\t7\t8\t1\n")
    (trial / "robot_index.txt").write_text(content)
    tokens = content.replace(",", " ").split()
    if tokens and all(re.fullmatch(r"[01]", s) for s in tokens):
        t = load(trial, arena=None)
        assert t.robot_indices == sorted({int(s) for s in tokens})
    else:
        with pytest.raises(DataError, match="robot_index.txt"):
            load(trial, arena=None)


npy_value_st = st.one_of(
    st.none(), st.integers(-2, 50), st.text(max_size=3),
    st.lists(st.floats(allow_nan=True), max_size=12).map(np.array),
    st.tuples(st.integers(0, 4), st.integers(0, 3), st.integers(1, 3)).map(
        lambda s: np.random.default_rng(0).uniform(0, 100, s)))


@SETTINGS
@given(content=st.dictionaries(st.sampled_from(["trajectories", "frames_per_second",
                                                "id_probabilities", "body_length"]),
                               npy_value_st, max_size=4),
       as_dict=st.booleans())
def test_idtrackerai_contents(workdir: Path, content: dict, as_dict: bool) -> None:
    path = workdir / "trajectories.npy"
    obj = content if as_dict else content.get("trajectories", np.zeros(3))
    np.save(path, obj, allow_pickle=True)
    try:
        t = load_plain(path, "idtrackerai", allow_pickle=True, px_per_m=100)
    except DataError as e:
        assert path.name in str(e)
    else:
        assert np.isfinite(t.fps) and np.isfinite(t.positions).any()
