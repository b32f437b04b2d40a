"""The toolkit's exception types and the real-number check; a bad map through a command."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from geometry.errors import InputError, MapError, real_number

SCRIPT = """
import sys
from geometry.commandline import cli_errors
from geometry.maps import load_map

@cli_errors("check-map")
def main():
    load_map(sys.argv[1])

sys.exit(main())
"""


@pytest.mark.parametrize(
    "content, field",
    [("", ""), ("boundary: [[0, 0], [1, 0]]\n", "boundary"),
     ("boundary: [[0, 0], [1, 0], [1, 1], [0, 1]]\nobstacle: []\n", "obstacle"),
     ("boundary: [[0, 0], [1, 0], [1, .nan]]\n", "boundary[2][1]")],
)
def test_bad_map_exits_2_with_one_line(tmp_path, content, field):
    path = tmp_path / "bad.yaml"
    path.write_text(content)
    proc = subprocess.run([sys.executable, "-c", SCRIPT, str(path)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr
    assert lines[0].startswith("check-map: error: ")
    assert str(path) in lines[0] and field in lines[0] and "expected" in lines[0]


def test_error_message_names_source_field_expected_found():
    err = MapError("m.yaml", "boundary[3]", "a finite number", "nan")
    assert isinstance(err, InputError) and isinstance(err, ValueError)
    assert str(err) == "m.yaml: boundary[3]: expected a finite number, found nan"


def test_real_number_accepts_real_numbers_within_bounds_only():
    assert real_number("s", "f", np.float32(0.5), low=0.0) == pytest.approx(0.5, abs=1e-7)
    assert type(real_number("s", "f", np.int64(3))) is float
    assert real_number("s", "f", float("inf"), low=0.0, allow_inf=True) == float("inf")
    for bad, kw in [(True, {}), ("1", {}), (float("nan"), {}), (float("inf"), {}),
                    (0.0, {"low": 0.0, "strict": True}), (-1.0, {"low": 0.0}),
                    (1.0, {"high": 1.0}), (float("-inf"), {"low": 0.0, "allow_inf": True})]:
        with pytest.raises(InputError) as info:
            real_number("options", "knob", bad, **kw)
        assert info.value.field == "knob" and "\n" not in str(info.value)
