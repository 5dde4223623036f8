"""Bad arguments raise the exception of their kind with the command's line."""
import os

import numpy as np
import pytest

import graspmap
from conftest import run_command


def command_error(*flags, tmp):
    p = run_command("plan", *flags, "--out", str(tmp / "x"), "--quiet", check=False)
    assert p.returncode != 0
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("graspmap: error: ")
    return line[len("graspmap: error: "):]


@pytest.mark.parametrize("flags,kwargs,kind", [
    (["--rolls", "0"], dict(rolls=0), ValueError),
    (["--rolls", "300"], dict(rolls=300), ValueError),
    (["--top", "0"], dict(top=0), ValueError),
    (["--leaf", "-1"], dict(leaf=-1), ValueError),
    (["--normal-radius", "9"], dict(normal_radius=9), ValueError),
    (["--layout", "tiled"], dict(layout="tiled"), ValueError),
    (["--backend", "gpu"], dict(backend="gpu"), ValueError),
    (["--roi", "1", "0", "0", "0", "1", "1"], dict(roi=[1, 0, 0, 0, 1, 1]), ValueError),
    (["--metric", "7,7"], dict(metric="7,7"), ValueError),
    (["--param", "nope"], dict(params=["nope"]), ValueError),
    (["--metric", "1", "--param", "penalty=x"], dict(metric=1, params=["penalty=x"]), ValueError),
    (["--metric", "1", "--param", "penalty=-1"], dict(metric=1, params={"penalty": -1}), ValueError),
    (["--param", "no_such_param=1"], dict(params={"no_such_param": 1}), ValueError),
    (["--metric", "99"], dict(metric=99), ValueError),
    (["--target", "/nonexistent/target.bt"], dict(target="/nonexistent/target.bt"), FileNotFoundError),
    (["--gripper", "/nonexistent/gripper.json"], dict(gripper="/nonexistent/gripper.json"), FileNotFoundError),
    (["--target", "builtin:nothing"], dict(target="builtin:nothing"), RuntimeError),
])
def test_same_message_as_the_command(tmp, flags, kwargs, kind):
    target = [] if "--target" in flags else ["--target", "builtin:box"]
    expected = command_error(*target, *flags, tmp=tmp)
    kwargs.setdefault("target", "builtin:box")
    with pytest.raises(kind) as e:
        graspmap.plan(**kwargs)
    text = e.value.strerror if isinstance(e.value, FileNotFoundError) else str(e.value)
    assert text == expected
    assert "\n" not in text


def test_local_point_off_the_surface(tmp):
    p = run_command("local", "--target", "builtin:box", "--at", "0", "0", "0", "--out", str(tmp / "x"), check=False)
    expected = p.stderr.strip().splitlines()[-1][len("graspmap: error: "):]
    with pytest.raises(ValueError, match=None) as e:
        graspmap.local("builtin:box", at=(0, 0, 0))
    assert str(e.value) == expected


def test_bad_arrays():
    with pytest.raises(ValueError, match="needs leaf"):
        graspmap.plan(np.ones((3, 3, 3), dtype=bool))
    with pytest.raises(ValueError, match="not a whole number of leaves"):
        graspmap.plan(np.ones((3, 3, 3), dtype=bool), leaf=0.01, origin=(0.005, 0, 0))
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        graspmap.plan(np.zeros((5, 2)), leaf=0.01)
    with pytest.raises(ValueError, match="needs leaf"):
        graspmap.plan(np.zeros((5, 3)))


def test_unknown_format_leaves_nothing(tmp):
    res = graspmap.plan("builtin:box", metric=7)
    with pytest.raises(ValueError, match="unknown output format 'gif'"):
        res.save(tmp / "out", formats="ply,gif")
    assert not any(p.is_file() for p in (tmp / "out").rglob("*")) if (tmp / "out").exists() else True


def test_gripper_keywords_equal_its_file(tmp):
    body = [((-0.06, -0.03, -0.02), (0.06, 0.0, 0.02))]
    g = graspmap.Gripper(name="box-jaw", width=0.08, depth=0.04, thickness=0.02, body=body)
    path = tmp / "box-jaw.json"
    path.write_text(g._json)
    a = graspmap.plan("builtin:box", gripper=g, metric=[1, 7])
    b = graspmap.plan("builtin:box", gripper=str(path), metric=[1, 7])
    assert a.metrics[1].grasps.score.tolist() == b.metrics[1].grasps.score.tolist()
    assert np.array_equal(a.metrics[0].scores, b.metrics[0].scores)
    assert g.width == 0.08 and g.body(0.01).shape == (1, 2, 3)
    with pytest.raises(ValueError):
        graspmap.Gripper(name="bad", width=-1, depth=0.04, thickness=0.02)


def test_listings():
    names = [g["name"] for g in graspmap.grippers()]
    assert "robotiq-2f85" in names and "simple" in names
    ms = graspmap.metrics()
    assert sorted(m["id"] for m in ms)[:7] == [1, 2, 3, 4, 5, 6, 7]
    listing = run_command("plugins").stdout
    for m in ms:
        assert m["name"] in listing
        for p in m["params"]:
            assert f" {p['name']}=" in listing
