"""Tests of localize.logs: reading and validating the RSS log contract CSV."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from geometry import Patrol, Sensing, map_from_polygons
from geometry.commandline import cli_errors
from geometry.errors import InputError
from geometry.planfile import PlanFile
from localize import LOG_COLUMNS, RssLog, read_log
from studies.sim.simulate import LOG_COLUMNS as SIM_COLUMNS
from studies.sim.simulate import Emitter, SimOptions, simulate_log, write_log

HEADER = "robot,t,x,y,yaw,antenna,offset,rss_dbm"
GOOD = ["r1,0.0,1.0,2.0,0.5,a0,0.5,-20.5",
        "r1,0.0,1.0,2.0,0.5,a1,-0.5,",
        "r1,0.2,1.1,2.0,0.5,a0,0.5,-21.0",
        "r1,0.2,1.1,2.0,0.5,a1,-0.5,-25.25"]


def write(tmp_path: Path, text: str | bytes, name: str = "log.csv") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def lines(*rows: str, header: str = HEADER) -> str:
    return "\n".join([header, *rows]) + "\n"


def plan_file(antenna: str) -> PlanFile:
    world = map_from_polygons([[0, 0], [40, 0], [40, 30], [0, 30]], source="m")
    patrols = (Patrol("tri", (10.0, 10.0), 0.3, 6.0), Patrol("sq", (28.0, 18.0), 0.1, 5.0))
    offsets = ((0.0,), (0.0,)) if antenna == "omni" else \
        ((math.radians(30), -math.radians(30)), (math.radians(45), -math.radians(45)))
    return PlanFile(world, Sensing.default(antenna), ("alpha", "beta"), patrols, offsets,
                    "plan.yaml")


def bad(path: Path) -> InputError:
    with pytest.raises(InputError) as info:
        read_log(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(path))
    return info.value


# --------------------------------------------------------------------------- valid logs


def test_contract_columns_match_the_simulator() -> None:
    assert LOG_COLUMNS == SIM_COLUMNS


@pytest.mark.parametrize("antenna", ["omni", "directional"])
def test_round_trip_of_a_simulated_log(antenna, tmp_path) -> None:
    opts = SimOptions(laps=2, pose_noise_m=0.05, heading_noise_rad=math.radians(1.0),
                      dropout=0.3)
    cols = simulate_log(plan_file(antenna), Emitter(12.0, 11.0), opts, rng=3)
    path = write_log(cols, tmp_path / "sim.csv")
    log = read_log(path)
    assert log.source == str(path)
    assert len(log) == cols["t"].size
    assert np.array_equal(log.robot, cols["robot"])
    assert np.array_equal(log.antenna, cols["antenna"])
    for mine, theirs in (("t", "t"), ("x", "x"), ("y", "y"), ("yaw", "yaw"),
                         ("offset", "offset")):
        assert np.array_equal(getattr(log, mine), cols[theirs])  # exact: repr round trip
    assert np.array_equal(np.isnan(log.rss), np.isnan(cols["rss_dbm"]))
    assert np.isnan(log.rss).any() and (~np.isnan(log.rss)).any()
    have = ~np.isnan(cols["rss_dbm"])
    assert np.array_equal(log.rss[have], cols["rss_dbm"][have])
    assert log.robots() == ("alpha", "beta")
    for rid in ("alpha", "beta"):
        rows = log.rows_of(rid)
        assert np.array_equal(rows, np.flatnonzero(cols["robot"] == rid))
        assert np.all(np.diff(log.t[rows]) >= 0)
    # The same columns in memory give the same log.
    same = RssLog.from_columns(cols)
    for name in ("t", "x", "y", "yaw", "offset"):
        assert np.array_equal(getattr(same, name), getattr(log, name))
    assert np.array_equal(np.isnan(same.rss), np.isnan(log.rss))


def test_arrays_are_read_only(tmp_path) -> None:
    log = read_log(write(tmp_path, lines(*GOOD)))
    with pytest.raises(ValueError):
        log.x[0] = 5.0


def test_header_only_log_is_valid(tmp_path) -> None:
    log = read_log(write(tmp_path, HEADER + "\n"))
    assert len(log) == 0 and log.robots() == ()
    assert log.rows_of("r1").size == 0
    assert read_log(write(tmp_path, HEADER, "no-newline.csv")).robots() == ()


def test_any_column_order_extra_columns_blank_lines_bom(tmp_path) -> None:
    header = "rss_dbm, antenna ,note,offset,yaw,y,x,t,robot"
    rows = ["-20.5,a0,first,0.5,0.5,2.0,1.0,0.0,r2", "", ",a1,,-0.5,0.5,2.0,1.0,0.0,r2",
            "  ", "-30,a0,x,0.5,1.5,3,4,0.0,r1"]
    text = "\ufeff" + header + "\r\n" + "\r\n".join(rows) + "\r\n"
    log = read_log(write(tmp_path, text))
    assert len(log) == 3
    assert log.robots() == ("r2", "r1")
    assert list(log.antenna) == ["a0", "a1", "a0"]
    assert log.x.tolist() == [1.0, 1.0, 4.0] and log.yaw.tolist() == [0.5, 0.5, 1.5]
    assert log.rss[0] == pytest.approx(-20.5, abs=1e-12) and math.isnan(log.rss[1])


def test_time_is_checked_per_robot_and_equal_times_are_allowed(tmp_path) -> None:
    rows = ["r1,5.0,0,0,0,omni,0,", "r2,1.0,0,0,0,omni,0,", "r1,5.0,0,0,0,omni,0,",
            "r2,2.0,0,0,0,omni,0,", "r1,6.0,0,0,0,omni,0,"]
    log = read_log(write(tmp_path, lines(*rows)))
    assert log.robots() == ("r1", "r2")
    assert log.rows_of("r2").tolist() == [1, 3]


def test_yaw_limits_are_inclusive(tmp_path) -> None:
    two_pi = repr(2 * math.pi)
    rows = (f"r,0,0,0,{two_pi},omni,0,", f"r,1,0,0,-{two_pi},omni,0,")
    log = read_log(write(tmp_path, lines(*rows)))
    assert np.abs(log.yaw).tolist() == [2 * math.pi, 2 * math.pi]  # exact: repr round trip


# --------------------------------------------------------------------------- bad logs

# (name, data rows, the row and column the message must name)
BAD_ROWS = [
    ("text in x", [GOOD[0], "r1,0.2,abc,2.0,0.5,a0,0.5,-21.0"], 3, "x"),
    ("empty t", [GOOD[0], GOOD[1], "r1,,1.1,2.0,0.5,a0,0.5,-21.0"], 4, "t"),
    ("text in offset", ["r1,0.0,1.0,2.0,0.5,a0,left,-20.5"], 2, "offset"),
    ("text in rss", [GOOD[0], "r1,0.0,1.0,2.0,0.5,a1,-0.5,weak"], 3, "rss_dbm"),
    ("nan x", ["r1,0.0,nan,2.0,0.5,a0,0.5,-20.5"], 2, "x"),
    ("inf y", [GOOD[0], "r1,0.0,1.0,inf,0.5,a1,-0.5,"], 3, "y"),
    ("-inf t", ["r1,-inf,1.0,2.0,0.5,a0,0.5,-20.5"], 2, "t"),
    ("NaN yaw", [GOOD[0], GOOD[1], "r1,0.2,1.1,2.0,NaN,a0,0.5,-21.0"], 4, "yaw"),
    ("nan offset", ["r1,0.0,1.0,2.0,0.5,a0,nan,-20.5"], 2, "offset"),
    ("overflow x", ["r1,0.0,1e999,2.0,0.5,a0,0.5,-20.5"], 2, "x"),
    ("nan rss text", [GOOD[0], "r1,0.0,1.0,2.0,0.5,a1,-0.5,nan"], 3, "rss_dbm"),
    ("inf rss", ["r1,0.0,1.0,2.0,0.5,a0,0.5,inf"], 2, "rss_dbm"),
    ("time backwards", [*GOOD, "r1,0.1,1.2,2.0,0.5,a0,0.5,-21.0"], 6, "t"),
    ("yaw above 2pi", [GOOD[0], "r1,0.0,1.0,2.0,6.3,a1,-0.5,"], 3, "yaw"),
    ("yaw below -2pi", ["r1,0.0,1.0,2.0,-7,a0,0.5,-20.5"], 2, "yaw"),
    ("empty robot", [GOOD[0], ",0.0,1.0,2.0,0.5,a1,-0.5,"], 3, "robot"),
    ("empty antenna", ["r1,0.0,1.0,2.0,0.5, ,0.5,-20.5"], 2, "antenna"),
    ("short row", [GOOD[0], "r1,0.0,1.0,2.0,0.5,a1,-0.5"], 3, "rss_dbm"),
    ("long row", [GOOD[0], "r1,0.0,1.0,2.0,0.5,a1,-0.5,,7"], 3, "9"),
]


@pytest.mark.parametrize("name,rows,row,column", BAD_ROWS, ids=[c[0] for c in BAD_ROWS])
def test_bad_rows_name_file_row_and_column(name, rows, row, column, tmp_path) -> None:
    path = write(tmp_path, lines(*rows))
    err = bad(path)
    assert err.source == str(path)
    assert err.field == f"row {row}, column {column}"
    assert f"{path}: row {row}, column {column}: expected " in str(err)


def test_time_backwards_names_the_earlier_row(tmp_path) -> None:
    err = bad(write(tmp_path, lines(*GOOD, "r2,0.0,0,0,0,a0,0,", "r1,0.1,1.2,2.0,0.5,a0,0.5,")))
    assert err.field == "row 7, column t"
    assert "robot 'r1'" in err.expected and "row 5" in err.found


def test_earliest_problem_is_reported(tmp_path) -> None:
    rows = [GOOD[0], "r1,0.0,1.0,2.0,9.0,a1,-0.5,", "r1,0.2,x,2.0,0.5,a0,0.5,"]
    assert bad(write(tmp_path, lines(*rows))).field == "row 3, column yaw"
    rows = [GOOD[0], "r1,0.0,nan,2.0,9.0,a1,-0.5,"]  # same row: the leftmost column
    assert bad(write(tmp_path, lines(*rows))).field == "row 3, column x"


def test_row_numbers_count_file_lines(tmp_path) -> None:
    """Blank lines and a quoted field spanning two lines still give the file's line."""
    text = HEADER + "\n\n" + GOOD[0] + "\n" + '"r\n1",0.0,1,2,0.5,a1,-0.5,\n' + \
        "r1,0.2,1,2,oops,a0,0.5,\n"
    assert bad(write(tmp_path, text)).field == "row 6, column yaw"


@pytest.mark.parametrize("text", ["", "\n\n", "   \n"], ids=["empty", "newlines", "blanks"])
def test_empty_file(text, tmp_path) -> None:
    err = bad(write(tmp_path, text))
    assert err.field == "header" and "empty file" in err.found


@pytest.mark.parametrize("missing", LOG_COLUMNS)
def test_missing_column(missing, tmp_path) -> None:
    header = ",".join(c for c in LOG_COLUMNS if c != missing)
    err = bad(write(tmp_path, header + "\n"))
    assert err.field == "header"
    assert repr(missing) in str(err) and "row 1" in str(err)


def test_duplicate_column(tmp_path) -> None:
    err = bad(write(tmp_path, HEADER + ",x\n"))
    assert err.field == "header" and "'x'" in str(err)


def test_binary_file(tmp_path) -> None:
    data = (lines(*GOOD).encode() + b"\x00\x01\x02garbage\x00")
    err = bad(write(tmp_path, data, "bin.csv"))
    assert err.field == "" and err.expected == "a UTF-8 CSV text file"
    assert "row 6" in err.found


def test_utf16_file_is_binary(tmp_path) -> None:
    err = bad(write(tmp_path, lines(*GOOD).encode("utf-16"), "utf16.csv"))
    assert err.field == "" and err.expected == "a UTF-8 CSV text file"


def test_not_utf8(tmp_path) -> None:
    data = lines(*GOOD).encode() + "r1,0.3,1,2,0.5,a0,0.5,-20\xe9\n".encode("latin-1")
    err = bad(write(tmp_path, data, "latin1.csv"))
    assert err.field == "" and err.expected == "a UTF-8 CSV text file"
    assert "0xe9" in err.found and "row 6" in err.found


def test_missing_file_and_directory(tmp_path) -> None:
    assert "no such file" in bad(tmp_path / "nope.csv").found
    assert "directory" in bad(tmp_path).found


def test_bad_log_is_one_line_and_exit_2(tmp_path, capsys) -> None:
    """What a command does with it (geometry.commandline.cli_errors): one stderr line, status 2."""
    path = write(tmp_path, lines(GOOD[0], "r1,0.0,1.0,2.0,0.5,a1,-0.5,inf"))

    @cli_errors("localize-emitter")
    def main() -> int:
        read_log(path)
        return 0

    assert main() == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert str(path) in err and "row 3, column rss_dbm" in err


def test_from_columns_validates_like_read_log() -> None:
    cols = {"robot": ["r", "r"], "t": [0.0, 1.0], "x": [0.0, math.nan], "y": [0.0, 0.0],
            "yaw": [0.0, 0.0], "antenna": ["omni", "omni"], "offset": [0.0, 0.0],
            "rss_dbm": [math.nan, -20.0]}
    with pytest.raises(InputError) as info:
        RssLog.from_columns(cols, source="mem")
    assert info.value.field == "row 3, column x"
    cols["x"] = [0.0, 1.0]
    cols["t"] = [1.0, 0.5]
    with pytest.raises(InputError) as info:
        RssLog.from_columns(cols, source="mem")
    assert info.value.field == "row 3, column t"
    cols["t"] = [0.0, 1.0]
    assert len(RssLog.from_columns(cols)) == 2
    del cols["yaw"]
    with pytest.raises(InputError) as info:
        RssLog.from_columns(cols)
    assert info.value.field == "header"


# --------------------------------------------------------------------------- speed


def _big_log(n: int) -> str:
    k = np.arange(n)
    t = (k // 2) * 0.2
    ant = np.where(k % 2 == 0, "a0", "a1")
    off = np.where(k % 2 == 0, "0.5235987755982988", "-0.5235987755982988")
    x = np.round(np.cos(k * 1e-3) * 10.0, 6)
    y = np.round(np.sin(k * 1e-3) * 10.0, 6)
    rss = np.where(k % 7 == 0, "", np.round(-20.0 - (k % 13) * 0.5, 3).astype(str))
    body = "\n".join(f"r{int(i // 50000)},{ti!r},{xi!r},{yi!r},1.25,{a},{o},{r}"
                     for i, ti, xi, yi, a, o, r in zip(k, t.tolist(), x.tolist(), y.tolist(),
                                                       ant, off, rss))
    return HEADER + "\n" + body + "\n"


def test_100k_rows_read_whole_and_a_bad_last_row_located(tmp_path) -> None:
    """The reader's speed on 100k rows is measured in benchmarks/bench_read_log.py."""
    text = _big_log(100_000)
    log = read_log(write(tmp_path, text))
    assert len(log) == 100_000 and log.robots() == ("r0", "r1")
    broken = write(tmp_path, text.rstrip("\n").rsplit("\n", 1)[0] + "\nr1,1e9,0,0,0,a0,0,x\n",
                   "broken.csv")
    assert bad(broken).field == "row 100001, column rss_dbm"