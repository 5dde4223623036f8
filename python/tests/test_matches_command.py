"""The module's arrays equal what `graspmap plan` writes into map.ply and
grasps.json for the same options: every metric, both layouts, and a
non-default gripper, roll count, standoff and suppression radius."""
import os

import numpy as np
import pytest

import graspmap
from conftest import read_json, read_ply, run_command, without_run

ALL = [1, 2, 3, 4, 5, 6, 7]
CASES = {
    # name: (command flags, module keywords)
    "satellite-dense": (["--target", "builtin:satellite", "--leaf", "0.02", "--metric", "1,2,3,4,5,6,7",
                         "--layout", "dense", "--rolls", "3"],
                        dict(target="builtin:satellite", leaf=0.02, metric=ALL, layout="dense", rolls=3)),
    "satellite-sparse": (["--target", "builtin:satellite", "--leaf", "0.02", "--metric", "1,2,3,4,5,6,7",
                          "--layout", "sparse", "--rolls", "3"],
                         dict(target="builtin:satellite", leaf=0.02, metric=ALL, layout="sparse", rolls=3)),
    "box-simple": (["--target", "builtin:box:0.3x0.2x0.1", "--metric", "2,7", "--gripper", "simple",
                    "--standoff", "0.004", "--nms-radius", "0.01", "--rolls", "5", "--top", "25"],
                   dict(target="builtin:box:0.3x0.2x0.1", metric="2,7", gripper="simple", standoff=0.004,
                        nms_radius=0.01, rolls=5, top=25)),
}


def compare_metric(folder, res, m):
    ply = read_ply(os.path.join(folder, "map.ply"))
    doc = read_json(os.path.join(folder, "grasps.json"))
    assert len(ply) == len(res.voxels)
    assert np.array_equal(ply["x"], res.centres[:, 0].astype(np.float32))
    assert np.array_equal(ply["y"], res.centres[:, 1].astype(np.float32))
    assert np.array_equal(ply["z"], res.centres[:, 2].astype(np.float32))
    for a, name in enumerate(("nx", "ny", "nz")):
        assert np.array_equal(ply[name], res.normals[:, a])
    assert np.array_equal(ply["score"], m.map)
    assert np.array_equal(ply["best_roll"], m.best_roll)
    rolls = m.scores.shape[1]
    for r in range(rolls):
        assert np.array_equal(ply[f"score_r{r}"], m.scores[:, r])
    # The voxel indices, from the centres the file holds (h/2 off the lattice).
    h = doc["target"]["resolution"] if "resolution" in doc["target"] else res.info["leaf"]
    assert np.array_equal(np.floor(res.centres / h).astype(np.int32), res.voxels)

    g = doc["grasps"]
    assert doc["metric"]["name"] == m.name and doc["metric"]["id"] == m.id
    assert doc["metric"]["params"] == m.params
    assert len(g) == len(m.grasps) > 0
    for k, rec in enumerate(g):
        assert rec["rank"] == m.grasps.rank[k]
        assert rec["score"] == m.grasps.score[k]
        assert rec["voxel"] == list(m.grasps.voxel[k])
        pose = m.grasps.pose[k]
        assert rec["closing"] == list(pose[:3, 0])
        assert rec["approach"] == list(pose[:3, 1])
        assert rec["binormal"] == list(pose[:3, 2])
        assert rec["position"] == list(pose[:3, 3])
        assert list(pose[3]) == [0, 0, 0, 1]
        assert rec["quaternion_wxyz"] == list(m.grasps.quaternion[k])
        assert rec["roll_index"] == m.grasps.roll_index[k]
        assert rec["roll_deg"] == m.grasps.roll[k]
        assert rec["com_distance"] == m.grasps.com_distance[k]
        # The same terms, and only those the run computed.
        assert sorted(rec["terms"]) == sorted(m.grasps.terms)
        for name, column in m.grasps.terms.items():
            assert rec["terms"][name] == column[k]
        # The grasp's map row holds its score at its roll.
        row = np.flatnonzero((res.voxels == m.grasps.voxel[k]).all(axis=1))
        assert m.scores[row[0], m.grasps.roll_index[k]] == m.grasps.score[k]


@pytest.mark.parametrize("case", sorted(CASES))
def test_arrays_equal_the_command_files(tmp, case):
    flags, kwargs = CASES[case]
    out = tmp / "cmd"
    run_command("plan", *flags, "--out", str(out), "--formats", "ply,json", "--quiet")
    res = graspmap.plan(**kwargs)
    expected = kwargs["metric"].split(",") if isinstance(kwargs["metric"], str) else kwargs["metric"]
    assert len(res.metrics) == len(expected)
    for m in res.metrics:
        folder = out / m.name if len(res.metrics) > 1 else out
        compare_metric(str(folder), res, m)


def test_save_writes_the_command_files(tmp):
    flags, kwargs = CASES["satellite-sparse"]
    run_command("plan", *flags, "--out", str(tmp / "cmd"), "--quiet")
    res = graspmap.plan(**kwargs, threads=1)
    written = res.save(tmp / "py")
    cmd_files = sorted(str(p.relative_to(tmp / "cmd")) for p in (tmp / "cmd").rglob("*") if p.is_file())
    py_files = sorted(str(p.relative_to(tmp / "py")) for p in (tmp / "py").rglob("*") if p.is_file())
    assert py_files == cmd_files and len(written) == len(cmd_files)
    for f in cmd_files:
        a, b = (tmp / "cmd" / f).read_bytes(), (tmp / "py" / f).read_bytes()
        if f.endswith("grasps.json"):
            assert without_run(read_json(tmp / "cmd" / f)) == without_run(read_json(tmp / "py" / f))
        elif f.endswith((".ply", ".ot", ".csv")):
            assert a == b, f


def test_thread_counts_give_the_same_bits():
    one = graspmap.plan("builtin:satellite", leaf=0.02, metric=[2, 7], threads=1)
    every = graspmap.plan("builtin:satellite", leaf=0.02, metric=[2, 7])
    assert every.info["threads"] >= 1 and one.info["threads"] == 1
    for a, b in zip(one.metrics, every.metrics):
        assert np.array_equal(a.scores, b.scores) and np.array_equal(a.grasps.pose, b.grasps.pose)


def test_local_matches_the_command(tmp):
    at = ["0.145", "-0.005", "-0.005"]
    run_command("local", "--target", "builtin:box", "--metric", "1,7", "--at", *at, "--out", str(tmp / "cmd"), "--quiet")
    res = graspmap.local("builtin:box", at=[float(x) for x in at], metric=[1, 7])
    res.save(tmp / "py")
    for m in res.metrics:
        cmd = read_json(tmp / "cmd" / m.name / "grasps.json")
        py = read_json(tmp / "py" / m.name / "grasps.json")
        assert without_run(cmd) == without_run(py)
        assert [g["roll_index"] for g in cmd["grasps"]] == list(m.grasps.roll_index)
        assert [g["score"] for g in cmd["grasps"]] == list(m.grasps.score)
        assert len(m.grasps) == res.info["rolls"]
