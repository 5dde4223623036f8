"""Numpy targets: an occupancy array (with leaf and origin) and a point cloud
(through the cloud reader) give the same map as the same voxels written to
an OctoMap .bt by `graspmap voxelize`."""
import re

import numpy as np
import pytest

import graspmap
from conftest import run_command

LEAF = 0.02


@pytest.fixture(scope="module")
def satellite_bt(tmp_path_factory):
    path = tmp_path_factory.mktemp("bt") / "satellite.bt"
    p = run_command("voxelize", "builtin:satellite", "--leaf", str(LEAF), "-o", str(path))
    occupied = int(re.search(r"voxels\s+(\d+) occupied", p.stdout).group(1))
    return path, occupied


def assert_same_map(a, b, shift=(0, 0, 0)):
    assert np.array_equal(a.voxels, b.voxels + np.array(shift, dtype=np.int32))
    assert np.array_equal(a.normals, b.normals)
    for ma, mb in zip(a.metrics, b.metrics):
        assert np.array_equal(ma.scores, mb.scores)
        assert np.array_equal(ma.map, mb.map) and np.array_equal(ma.best_roll, mb.best_roll)
        assert np.array_equal(ma.grasps.voxel, mb.grasps.voxel + np.array(shift, dtype=np.int32))


def test_voxelize_reads_every_voxel(satellite_bt):
    path, occupied = satellite_bt
    occ = graspmap.voxelize(path)
    assert occ.array.dtype == bool and occ.array.ndim == 3
    assert int(occ.array.sum()) == occupied
    assert occ.leaf == LEAF


def test_occupancy_array_equals_the_bt(satellite_bt):
    path, _ = satellite_bt
    occ = graspmap.voxelize(path)
    from_file = graspmap.plan(path, metric=[1, 7], rolls=3)
    from_array = graspmap.plan(occ.array, leaf=occ.leaf, origin=occ.origin, metric=[1, 7], rolls=3)
    assert from_array.info["occupied"] == from_file.info["occupied"]
    assert_same_map(from_array, from_file)


def test_occupancy_origin_shifts_the_lattice(satellite_bt):
    path, _ = satellite_bt
    occ = graspmap.voxelize(path)
    shift = (3, -2, 5)
    origin = tuple(o + s * occ.leaf for o, s in zip(occ.origin, shift))
    moved = graspmap.plan(occ.array, leaf=occ.leaf, origin=origin, metric=7)
    assert_same_map(moved, graspmap.plan(path, metric=7), shift)


def test_points_equal_the_bt(satellite_bt):
    path, _ = satellite_bt
    occ = graspmap.voxelize(path)
    idx = np.argwhere(occ.array)
    points = np.asarray(occ.origin) + (idx + 0.5) * occ.leaf
    # sor_k=0: every point kept (the outlier filter would thin a lattice's edges).
    from_points = graspmap.plan(points, leaf=occ.leaf, reader_options={"sor_k": 0}, metric=[2, 7])
    assert from_points.info["reader"] == "cloud"
    assert_same_map(from_points, graspmap.plan(path, metric=[2, 7]))


def test_points_pass_the_cloud_filters():
    # A cube of points and one far outlier: the reader's outlier removal drops it.
    g = np.stack(np.meshgrid(*[np.arange(10) * 0.01] * 3, indexing="ij"), -1).reshape(-1, 3) + 0.005
    with_outlier = np.vstack([g, [[0.5, 0.5, 0.5]]])
    a = graspmap.voxelize(with_outlier, leaf=0.01, reader_options={"sor_k": 0})
    b = graspmap.voxelize(with_outlier, leaf=0.01)
    assert a.array.sum() == len(g) + 1
    assert b.array.sum() == len(g)


def test_asymmetric_array_by_hand():
    # An L of voxels: the map must follow the array's axes (x, y, z), not a transpose.
    occ = np.zeros((12, 6, 4), dtype=bool)
    occ[:, :2, :] = True
    occ[:3, :, :] = True
    res = graspmap.plan(occ, leaf=0.01, origin=(0.0, 0.0, 0.0), metric=7, gripper="simple")
    assert res.voxels[:, 0].max() == 11 and res.voxels[:, 1].max() == 5 and res.voxels[:, 2].max() == 3
    inside = occ[res.voxels[:, 0], res.voxels[:, 1], res.voxels[:, 2]]
    assert inside.all()
