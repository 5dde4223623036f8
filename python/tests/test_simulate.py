"""graspmap.simulate returns the trials `graspmap simulate` writes."""
import numpy as np
import pytest

import graspmap
from conftest import read_json, run_command, without_run

pytestmark = pytest.mark.skipif(not graspmap._graspmap.has_simulate, reason="built without MuJoCo")


def test_trials_equal_the_command(tmp):
    flags = ["--target", "builtin:box:0.3x0.2x0.1", "--metric", "1,7", "--top", "3", "--trial-param", "grip_force=40"]
    run_command("simulate", *flags, "--out", str(tmp / "cmd"), "--quiet")
    trials = graspmap.simulate("builtin:box:0.3x0.2x0.1", metric=[1, 7], top=3, trial_params={"grip_force": 40})
    doc = read_json(tmp / "cmd" / "trials.json")
    assert len(trials) == len(doc["trials"]) > 0
    assert trials.metrics == [m["name"] for m in doc["metrics"]]
    for k, t in enumerate(doc["trials"]):
        assert t["voxel"] == list(trials.voxel[k]) and t["roll_index"] == trials.roll_index[k]
        assert t["position"] == list(trials.pose[k][:3, 3])
        assert [t["scores"][m] for m in trials.metrics] == list(trials.scores[k])
        assert t["success"] == bool(trials.success[k]) and t["failure"] == trials.failure[k]
        assert t["held"] == trials.held[k]
    trials.save(tmp / "py")
    a, b = read_json(tmp / "cmd" / "trials.json"), read_json(tmp / "py" / "trials.json")
    assert without_run(a) == without_run(b)
    assert (tmp / "cmd" / "trials.csv").read_bytes() == (tmp / "py" / "trials.csv").read_bytes()
    assert np.all(np.isin(trials.success, [True, False]))
