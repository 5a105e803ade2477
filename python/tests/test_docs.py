"""Every Python example of the docs runs against the built package and the shared data, as the
install test (tests/consumer) runs the program of docs/library.md: each ```python block of the
pages below, a `>>>` session as a doctest (its printed outputs are checked), any other block run
as a script. They run in a scratch folder beside a link `shared` to the data's parent, so that
the docs' `../shared/data/...` paths are the data and the files they write land in the scratch
folder."""

import doctest
import os
import pathlib
import re

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
PAGES = [p for p in sorted((REPO / "docs").glob("*.md")) + [REPO / "README.md"] if "```python" in p.read_text()]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def examples():
    for page in PAGES:
        text = page.read_text()
        for match in BLOCK.finditer(text):
            line = text.count("\n", 0, match.start()) + 2
            yield pytest.param(page, line, match.group(1), id=f"{page.name}:{line}")


def test_the_docs_have_python_examples():
    found = list(examples())
    assert {p.values[0].name for p in found} >= {"python.md", "scale.md"}


@pytest.fixture
def docs_folder(data, tmp_path, monkeypatch):
    (tmp_path / "shared").symlink_to(data.parent, target_is_directory=True)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    return work


@pytest.mark.parametrize("page,line,code", list(examples()))
def test_doc_example_runs(page, line, code, docs_folder):
    where = f"{page.relative_to(REPO)}:{line}"
    if code.lstrip().startswith(">>>"):
        test = doctest.DocTestParser().get_doctest(code, {"__name__": "__docs__"}, where, str(page), line - 1)
        runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
        failures = []
        runner.run(test, out=failures.append)
        assert runner.failures == 0, "".join(failures)
    else:
        exec(compile(code, where, "exec"), {"__name__": "__docs__"})
