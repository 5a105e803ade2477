"""keypose.dask.batch on a LocalCluster of 2 worker processes against `keypose batch`."""

import json

import pytest

import keypose
import keypose.dask

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_dask_batch_equals_keypose_batch(client, data, cli, tmp_path):
    folder = str(data / "cmu")
    rows = keypose.dask.batch([folder], client=client)
    cli("batch", folder, "-o", tmp_path, "--jobs", "2")
    expected = json.loads((tmp_path / "summary.json").read_text())["results"]
    assert len(rows) == len(expected) == 25
    # Every task ran in a worker process, not here.
    assert len(client.scheduler_info()["workers"]) == 2
    for got, want in zip(rows, expected):
        assert set(got) == set(want)
        assert got["time_ms"] > 0
        got.pop("time_ms"), want.pop("time_ms")
        assert got == want  # same file, result name, status, frames, keys, ratio, E, cm
    walk = next(r for r in rows if r["result"] == "cmu/02_01.bvh.json")
    assert (walk["frames"], walk["keys"], round(walk["paper_E"], 2)) == (343, 20, 375.25)


def test_dask_batch_options_and_errors(client, data, cli, tmp_path):
    bad = tmp_path / "in" / "broken.bvh"
    bad.parent.mkdir()
    bad.write_text("HIERARCHY\nROOT Hips\n{\n")
    rows = keypose.dask.batch([str(data / "cmu" / "02_01.bvh"), str(bad)], client=client, keys=12, interp="slerp")
    cli("batch", data / "cmu" / "02_01.bvh", bad, "-o", tmp_path / "out", "--keys", "12", "--interp", "slerp",
        check=False)
    expected = json.loads((tmp_path / "out" / "summary.json").read_text())["results"]
    for got, want in zip(rows, expected):
        got.pop("time_ms"), want.pop("time_ms")
    assert rows == expected
    assert rows[0]["keys"] == 12 and rows[1]["status"] == "error" and "broken.bvh:" in rows[1]["error"]
    with pytest.raises(TypeError, match="alhpa"):
        keypose.dask.batch([str(bad)], client=client, alhpa=0.9)


def test_dask_batch_checks_options_before_sending_any_task(client, data, monkeypatch):
    sent = []
    monkeypatch.setattr(client, "map", lambda *a, **k: sent.append(a) or [])
    walk = str(data / "cmu" / "02_01.bvh")
    # extract's own argument checks and the library's (check_extract_options), here, not on the workers.
    for options, error, pattern in [({"keys": 1}, ValueError, "^batch: keys"),
                                    ({"alpha": 1.5}, ValueError, "^batch: alpha"),
                                    ({"keys": "3"}, TypeError, "^batch: keys"),
                                    ({"keys": 3, "ratio": 5}, ValueError, "^batch: keys and ratio"),
                                    ({"method": "optimal", "max_error_cm": 1.0, "max_angle_deg": -1},
                                     ValueError, "^batch: max_angle_deg")]:
        with pytest.raises(error, match=pattern):
            keypose.dask.batch([walk], client=client, **options)
    assert sent == []
    keypose._check_extract_options({"keys": 12, "interp": "slerp"})  # a good set passes


def test_dask_batch_task_groups_cover_every_file_once_strided():
    # 2 threads x TASKS_PER_THREAD (4) = 8 tasks for 10 files: file i in task i % 8, each file once.
    groups = keypose.dask._task_groups(10, 2)
    assert groups == [[0, 8], [1, 9], [2], [3], [4], [5], [6], [7]]
    assert keypose.dask._task_groups(3, 2) == [[0], [1], [2]]  # never more tasks than files
    assert keypose.dask._task_groups(1, 0) == [[0]]


@pytest.mark.parametrize("setup", ["threads", "forked worker processes"])
def test_dask_batch_in_the_one_machine_setups_of_the_docs(setup, data, cli, tmp_path):
    # docs/scale.md, "On one machine": one in-process worker of 2 threads (read and extract release
    # the GIL), or worker processes forked instead of spawned; each gives keypose batch's rows.
    import dask

    files = [str(data / "cmu" / f) for f in ("02_01.bvh", "05_02.bvh", "09_12.bvh")]
    method = "fork" if setup.startswith("forked") else dask.config.get("distributed.worker.multiprocessing-method")
    with dask.config.set({"distributed.worker.multiprocessing-method": method}):
        cluster = (distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None)
                   if setup == "threads" else
                   distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None))
        with cluster, distributed.Client(cluster) as client:
            rows = keypose.dask.batch(files, client=client)
            assert sum(client.nthreads().values()) == 2
    cli("batch", *files, "-o", tmp_path, "--jobs", "1")
    expected = json.loads((tmp_path / "summary.json").read_text())["results"]
    for got, want in zip(rows, expected):
        got.pop("time_ms"), want.pop("time_ms")
    assert len(rows) == 3 and rows == expected
    assert rows[0]["result"] == "02_01.bvh.json" and rows[0]["keys"] == 20
