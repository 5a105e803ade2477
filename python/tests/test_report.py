"""keypose.write_report writes the page of `keypose report` for the same request (one library
function, extraction_report, builds both): the same file, the timings of the embedded JSON aside."""

import re

import pytest

import keypose

# The extraction's stage times (timing_ms of the embedded `keypose extract --json` object): the
# one part of the page that differs between two runs.
TIMING = re.compile(r'"timing_ms":\{[^{}]*\}')


def without_timing(html: str) -> str:
    assert len(TIMING.findall(html)) == 1, "the page embeds the extraction's timing_ms once"
    return TIMING.sub('"timing_ms":{}', html)


def test_cli_and_python_reports_are_the_same_file(data, cli, tmp_path):
    path = str(data / "cmu" / "02_01.bvh")  # the same name on both sides: the page shows it
    cli("report", path, "-o", tmp_path / "cli.html", "--keys", "10", "--interp", "slerp", "--view", "side",
        "--up", "y", "--decimals", "3", "--compare", "uniform", "--compare-keys", "6,12")
    ex = keypose.extract(keypose.read(path), keys=10, interp="slerp")
    warnings = keypose.write_report(ex, tmp_path / "py.html", view="side", up="y", decimals=3,
                                    compare=["uniform"], compare_keys=[6, 12])
    assert warnings == []
    cli_html = (tmp_path / "cli.html").read_text()
    py_html = (tmp_path / "py.html").read_text()
    # What the page holds beyond the player: the comparison lane, the paper-E plot, the up row.
    for part in ('class="compare-marker"', "Paper error term per frame", "<th>up axis</th>",
                 "keypose report: 02_01.bvh", 'data-interpolation="slerp"'):
        assert part in py_html, part
    assert without_timing(py_html) == without_timing(cli_html)


@pytest.mark.parametrize("kwargs, match", [({"decimals": 7}, "decimals must be 0..6"),
                                           ({"compare": ["nosuch"]}, 'unknown method "nosuch"'),
                                           ({"compare": ["uniform"], "compare_keys": [1]}, "compare_keys: 1")])
def test_report_request_errors_are_the_librarys(data, tmp_path, kwargs, match):
    ex = keypose.extract(keypose.read(str(data / "cmu" / "02_01.bvh")), keys=10)
    with pytest.raises(keypose.Error, match=match):
        keypose.write_report(ex, tmp_path / "bad.html", **kwargs)
    assert not (tmp_path / "bad.html").exists()


def test_fbx_input_gives_the_clis_json_and_report(data, cli, tmp_path):
    # The unit a scene file declares is a hint of the file (keypose::unit_hints), kept by
    # keypose.read as the CLI keeps it: this FBX declares 100 cm per unit, which the unit rule
    # weighs and refuses, and says so in the report's unit row. Python lost the hint before.
    path = data.parent / "fbx" / "02_01_mixamo_names.fbx"
    if not path.is_file():
        pytest.skip(f"SKIP: no {path}")
    ex = keypose.extract(keypose.read(str(path)), keys=8)
    want = cli.json("extract", path, "--keys", "8", "--json")
    got = ex.to_dict()
    got.pop("timing_ms"), want.pop("timing_ms")
    assert got == want
    cli("report", path, "--keys", "8", "-o", tmp_path / "cli.html")
    keypose.write_report(ex, tmp_path / "py.html")
    py_html = (tmp_path / "py.html").read_text()
    assert "the file declares 1 unit = 100 cm" in py_html
    assert without_timing(py_html) == without_timing((tmp_path / "cli.html").read_text())
