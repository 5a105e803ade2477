"""keypose.dask.extract_row is `keypose batch`'s summary row, column for column: both come from the
library's per-file job, run_batch_file, and batch_row_json (keypose/batch.h). No cluster needed."""

import csv
import json
import pathlib

import pytest

import keypose
import keypose.dask


def test_extract_row_is_the_summary_row_of_keypose_batch(data, cli, tmp_path):
    walk = data / "cmu" / "02_01.bvh"  # feet found: the slide columns are set
    bad = tmp_path / "in" / "broken.bvh"
    bad.parent.mkdir()
    bad.write_text("HIERARCHY\nROOT Hips\n{\n")
    inputs = keypose.discover([str(walk), str(bad)])
    rows = [keypose.dask.extract_row(path, name, {"keys": 12, "interp": "slerp"}) for path, name in inputs]
    out = tmp_path / "out"
    cli("batch", walk, bad, "-o", out, "--keys", "12", "--interp", "slerp", check=False)
    listed = json.loads((out / "summary.json").read_text())["results"]
    with open(out / "summary.csv", newline="") as f:
        reader = csv.DictReader(f)
        table = list(reader)
        header = reader.fieldnames
    assert len(rows) == len(listed) == len(table) == 2
    for row, want, line in zip(rows, listed, table):
        assert list(row) == list(want) == header  # the same columns in the same order
        assert row["time_ms"] > 0 and want["time_ms"] > 0  # measured by each, not compared
        for column in header:
            if column == "time_ms":
                continue
            assert row[column] == want[column], column
            # The CSV: empty where the JSON has null, else the same value.
            value = row[column]
            if value is None:
                assert line[column] == "", column
            elif isinstance(value, str):
                assert line[column] == value, column
            else:
                assert float(line[column]) == value, column
    ok, failed = rows
    assert (ok["status"], ok["keys"], ok["frames"]) == ("ok", 12, 343)
    assert ok["slide_cm_per_s"] > 0 and ok["max_contact_error_cm"] > 0
    assert failed["status"] == "error" and "broken.bvh:" in failed["error"] and failed["frames"] is None


def test_extract_row_checks_options_first_and_writes_nothing(tmp_path):
    missing = tmp_path / "missing.bvh"
    with pytest.raises(TypeError, match="alhpa"):
        keypose.dask.extract_row(str(missing), "missing.bvh", {"alhpa": 0.9})
    row = keypose.dask.extract_row(str(missing), "missing.bvh", {"keys": 5})
    assert (row["status"], row["result"], row["keys"]) == ("error", "missing.bvh.json", None)
    assert str(missing) in row["error"]
    assert list(tmp_path.iterdir()) == []  # the row only: no result, no error record


def test_an_error_row_names_the_joint_rule_as_each_front_end_does(cli, tmp_path):
    # The error's field (keypose::Error::field, budget.joints[0]) is named by the front-end: the
    # keyword argument here, the flag in `keypose batch`'s row, the rest of the text the same.
    canonical = pathlib.Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "bvh" / "canonical.bvh"
    joints = ' matches no joint (glob on joint names, case counts; the joints: Hips, Chest, Head (3 joints))'
    row = keypose.dask.extract_row(str(canonical), "canonical.bvh",
                                   {"method": "greedy", "joint_angle": {"Hips": 5}, "joint_error": {"Nosuch*": 1}})
    assert row["error"] == f'{canonical}: joint_error: the pattern "Nosuch*"{joints}'
    cli("batch", canonical, "-o", tmp_path / "out", "--method", "greedy", "--joint-angle", "Hips=5",
        "--joint-error", "Nosuch*=1", check=False)
    listed = json.loads((tmp_path / "out" / "summary.json").read_text())["results"]
    assert listed[0]["error"] == f'{canonical}: --joint-error: the pattern "Nosuch*"{joints}'
