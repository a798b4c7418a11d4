"""What a user reads: a scenario that is no file or no text is named, the end-of-run
table stays readable at any magnitude. References: the files each test makes, the
numbers it puts in the table."""

from __future__ import annotations

import subprocess
import sys

import pytest

from jettison.report_text import print_summary
from jettison.scenario import ScenarioError, load_scenario


def test_a_binary_file_as_scenario_is_named_not_a_unicode_error(tmp_path):
    path = tmp_path / "core.bin"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00garbage")
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert str(path) in str(err.value) and "is not a text file" in str(err.value)


def test_a_directory_as_scenario_is_named_without_a_traceback(tmp_path):
    with pytest.raises(ScenarioError, match="is a directory"):
        load_scenario(tmp_path)
    proc = subprocess.run([sys.executable, "-m", "jettison", "run", str(tmp_path), "--out",
                           str(tmp_path / "run")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and f"{tmp_path}" in proc.stderr and "is a directory" in proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout


def test_the_table_columns_stay_apart_from_1e5_up(capsys, tmp_path):
    values = [153_000.25, -2.5e6, 1.0, 99_999.75, -1.0e5]
    summary = {"scenario": "big", "status": "completed", "error": "", "t_end": 1.1, "steps": 1100,
               "wall_time_s": 3.0, "events": [], "min_clearance": {},
               "bodies": {"booster_right": {"position": values[:3], "velocity": [*values[3:], 0.0],
                                            "angular_velocity": [0.0, 0.0, -0.125], "yaw_deg": -1234567.0}}}
    print_summary(summary, tmp_path)
    row = next(line for line in capsys.readouterr().out.splitlines() if "booster_right" in line)
    cells = row.split()
    assert cells[0] == "booster_right" and len(cells) == 8, row
    printed = [float(c) for c in cells[1:]]
    # 12-wide cells keep 5 significant digits in scientific form, the 10-wide yaw 3.
    assert printed[:-1] == pytest.approx([*values, -0.125], rel=1e-4)
    assert printed[-1] == pytest.approx(-1234567.0, rel=5e-3)
