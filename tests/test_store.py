"""The append-only results store: durable appends, resume, refusal of another study."""

from __future__ import annotations

import json

import pytest

from geometry.errors import InputError
from studies.runner.store import ResultStore, code_digest, task_key

HEADER = {"kind": "test", "seed": 3, "protocol": {"trials": 5}}


def test_new_store_writes_header_and_appends(tmp_path):
    path = tmp_path / "tasks.jsonl"
    store = ResultStore(path, HEADER)
    assert store.append(["t", 1], {"x": 1.5})
    assert not store.append(["t", 1], {"x": 9.0})  # already in: not written again
    lines = path.read_text().splitlines()
    assert json.loads(lines[0]) == HEADER
    assert len(lines) == 2
    again = ResultStore(path, HEADER)
    assert ["t", 1] in again and len(again) == 1
    assert again.get(["t", 1]) == {"x": 1.5}


def test_other_study_is_refused_and_file_kept(tmp_path):
    path = tmp_path / "tasks.jsonl"
    ResultStore(path, HEADER).append(["t", 1], 1)
    before = path.read_bytes()
    with pytest.raises(InputError, match=r"ResultStore: tasks.jsonl: expected results of the same "
                       r"study.*seed = 3 \(this run: 4\)"):
        ResultStore(path, {**HEADER, "seed": 4})
    assert path.read_bytes() == before


def test_cut_short_last_line_is_dropped(tmp_path):
    path = tmp_path / "tasks.jsonl"
    store = ResultStore(path, HEADER)
    store.append(["t", 1], 1)
    with open(path, "ab") as fh:
        fh.write(b'{"key": ["t", 2], "val')  # a kill in mid-write
    again = ResultStore(path, HEADER)
    assert len(again) == 1 and ["t", 2] not in again
    assert path.read_bytes().endswith(b"\n")
    again.append(["t", 2], 2)
    assert len(ResultStore(path, HEADER)) == 2


def test_damaged_middle_line_is_an_error(tmp_path):
    path = tmp_path / "tasks.jsonl"
    path.write_text(json.dumps(HEADER) + "\nnot json\n" + '{"key": 1, "value": 2}\n')
    with pytest.raises(InputError, match="tasks.jsonl line 2"):
        ResultStore(path, HEADER)


def test_not_a_store_is_an_error(tmp_path):
    path = tmp_path / "tasks.jsonl"
    path.write_bytes(b"\x00\x01binary\n")
    with pytest.raises(InputError, match="JSON header line"):
        ResultStore(path, HEADER)


def test_task_key_is_canonical():
    assert task_key({"b": 1, "a": [1, 2]}) == task_key({"a": [1, 2], "b": 1})
    assert task_key(["x", 1]) != task_key(["x", "1"])


def test_code_digest_is_stable_and_names_the_code(tmp_path):
    d = code_digest()
    assert len(d) == 16 and int(d, 16) >= 0
    code_digest.cache_clear()
    assert code_digest() == d
    # A header that differs only in the code digest is refused, naming it.
    ResultStore(tmp_path / "c.jsonl", {**HEADER, "code": d})
    with pytest.raises(InputError, match="code = "):
        ResultStore(tmp_path / "c.jsonl", {**HEADER, "code": "0" * 16})
