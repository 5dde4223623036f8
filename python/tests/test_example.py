"""docs/examples/plan_satellite.py runs headless and draws its figure."""
import os
import subprocess
import sys

from conftest import SOURCE_DIR


def test_example_runs(tmp_path):
    script = os.path.join(SOURCE_DIR, "docs", "examples", "plan_satellite.py")
    p = subprocess.run([sys.executable, script, str(tmp_path)], capture_output=True, text=True,
                       env=dict(os.environ, MPLBACKEND="Agg"), timeout=600)
    assert p.returncode == 0, p.stderr
    png = tmp_path / "satellite_scores.png"
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "best grasp" in p.stdout
