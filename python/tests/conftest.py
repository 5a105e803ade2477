"""Where the tests find the data (as tests/test_support.h does) and the keypose CLI binary."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def data_dir() -> pathlib.Path:
    for candidate in (os.environ.get("KEYPOSE_DATA_DIR"), os.environ.get("KEYPOSE_DEFAULT_DATA_DIR"),
                      str(REPO.parent / "shared" / "data")):
        if candidate and pathlib.Path(candidate, "cmu").is_dir():
            return pathlib.Path(candidate)
    return None


@pytest.fixture(scope="session")
def data():
    d = data_dir()
    if d is None:
        pytest.skip("SKIP: no motion data (set KEYPOSE_DATA_DIR or put it in ../shared/data)")
    return d


@pytest.fixture(scope="session")
def cli():
    binary = os.environ.get("KEYPOSE_BIN") or str(REPO / "build" / "release" / "keypose")
    if not os.access(binary, os.X_OK):
        pytest.fail(f"keypose CLI not found at {binary} (KEYPOSE_BIN)")

    def run(*args, check=True):
        p = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"keypose {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
        return p

    run.json = lambda *args: json.loads(run(*args).stdout)
    run.binary = binary
    return run
