"""Plans the built-in satellite with graspmap's Python module and plots the
score histogram and the best grasps (docs/python.md).

    python3 docs/examples/plan_satellite.py [OUTPUT_FOLDER]

Writes satellite_scores.png (and the files `graspmap plan` writes) into
OUTPUT_FOLDER (default: graspmap-example). Runs headless: matplotlib's Agg
backend draws without a display.
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import graspmap  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "graspmap-example"
os.makedirs(out, exist_ok=True)

res = graspmap.plan("builtin:satellite", leaf=0.02, metric=7, rolls=4, top=10)
print(f"{len(res.voxels)} surface voxels, {res.info['threads']} threads, "
      f"{res.info['seconds'][2]:.2f} s to score")
g = res.grasps
print(f"best grasp: score {g.score[0]:.4f} at {np.round(g.pose[0][:3, 3], 4)} m, roll {g.roll[0]:.0f} deg")
res.save(out)

fig = plt.figure(figsize=(11, 4.5))
ax = fig.add_subplot(1, 2, 1)
positive = res.scores[res.scores > 0]
ax.hist(positive, bins=40, color="#3b528b")
ax.set_xlabel("score (all rolls, > 0)")
ax.set_ylabel("candidates")
ax.set_title(f"{res.metrics[0].name}: {len(positive)} of {res.scores.size} above 0", fontsize=10)

ax = fig.add_subplot(1, 2, 2, projection="3d")
c = res.centres
ax.scatter(c[:, 0], c[:, 1], c[:, 2], c=res.map, cmap="viridis", s=1, alpha=0.08)
for pose in g.pose:  # an arrow along the approach (column 1) ending at the grasp's origin (column 3)
    o, approach = pose[:3, 3], pose[:3, 1]
    ax.quiver(*(o - 0.5 * approach), *(0.5 * approach), color="crimson", linewidth=2)
ax.scatter(g.pose[:, 0, 3], g.pose[:, 1, 3], g.pose[:, 2, 3], color="crimson", s=30, depthshade=False)
ax.set_title(f"the {len(g)} best grasps (approach arrows) over the map", fontsize=10)
ax.set_xlabel("x (m)")
ax.set_ylabel("y (m)")
ax.set_zlabel("z (m)")
fig.tight_layout()
path = os.path.join(out, "satellite_scores.png")
fig.savefig(path, dpi=100)
print(f"wrote {path}")
