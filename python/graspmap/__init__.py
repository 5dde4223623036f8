"""graspmap in Python: global graspability maps, numpy in, numpy out.

A thin layer over the engine's plan facade (docs/python.md): the same
defaults, validation and messages as the `graspmap` command, and the same
bytes in the files `Plan.save` writes as `graspmap plan` does.
"""
from __future__ import annotations

import os
from typing import NamedTuple

import numpy as np

from . import _graspmap

__version__ = _graspmap.version
__all__ = ["plan", "local", "simulate", "Trials", "voxelize", "grippers", "metrics", "Gripper", "Plan", "Local", "MetricMap",
           "Grasps", "Occupancy"]

_HERE = os.path.dirname(os.path.abspath(__file__))


def _package_plugin_dirs():
    # Installed: the plugins travel in the package. Build tree: where the
    # build puts them (build/lib/graspmap/plugins, next to build/python).
    for d in (os.path.join(_HERE, "plugins"), os.path.join(_HERE, "..", "..", "lib", "graspmap", "plugins")):
        if os.path.isdir(d):
            return [os.path.normpath(d)]
    return []


def _plugin_dirs(plugin_dirs):
    return [os.fspath(d) for d in (plugin_dirs or [])] + _package_plugin_dirs()


def _metric_text(metric):
    if isinstance(metric, (list, tuple)):
        return ",".join(str(m) for m in metric)
    return str(metric)


def _settings(values, what):
    if values is None:
        return []
    if isinstance(values, dict):
        return [f"{k}={v!r}" if isinstance(v, float) else f"{k}={v}" for k, v in values.items()]
    if isinstance(values, str):
        raise ValueError(f"{what} must be a dict or a list of NAME=VALUE strings, not a string")
    return [str(v) for v in values]


def _command(name, given):
    shown = [f"{k}={v!r}" for k, v in given.items() if not isinstance(v, np.ndarray) and v is not None]
    return [f"graspmap.{name}"] + shown


class Gripper:
    """A gripper: a preset (`Gripper("robotiq-2f85")`), a JSON file
    (`Gripper(file="my.json")`) or a box gripper in metres
    (`Gripper(name=..., width=W, depth=D, thickness=T, body=[(min, max), ...])`)."""

    def __init__(self, preset=None, *, file=None, name=None, width=None, depth=None, thickness=None, body=()):
        given = [preset is not None, file is not None, width is not None]
        if sum(given) != 1:
            raise ValueError("Gripper takes a preset name, file=PATH, or name/width/depth/thickness/body")
        self._spec = preset if preset is not None else (os.fspath(file) if file is not None else None)
        if self._spec is None:
            import json
            boxes = [{"min": [float(x) for x in lo], "max": [float(x) for x in hi]} for lo, hi in body]
            self._json = json.dumps({"name": name or "python", "region": {
                "width": float(width), "depth": float(depth), "thickness": float(thickness)}, "body": boxes})
        self._region = _graspmap.gripper_at(self._arg(), 0.01)

    def _arg(self):
        return self if self._spec is None else self._spec

    name = property(lambda self: self._region["name"])
    width = property(lambda self: self._region["width"])
    depth = property(lambda self: self._region["depth"])
    thickness = property(lambda self: self._region["thickness"])

    def body(self, leaf):
        """The body boxes at leaf size `leaf` (m), as the plan shapes them: (K, 2, 3), min and max corners."""
        return _graspmap.gripper_at(self._arg(), float(leaf))["body"]

    def __repr__(self):
        return f"Gripper({self.name!r}, W={self.width}, D={self.depth}, T={self.thickness})"


def _gripper_arg(gripper):
    return gripper._arg() if isinstance(gripper, Gripper) else gripper


class Grasps:
    """The best grasps of one metric, best first: parallel arrays of length K."""

    def __init__(self, d):
        self.rank = d["rank"]
        self.score = d["score"]
        self.voxel = d["voxel"]            # (K, 3) int32
        self.pose = d["pose"]              # (K, 4, 4): columns closing, approach, binormal, position
        self.quaternion = d["quaternion"]  # (K, 4) w x y z
        self.roll = d["roll"]              # degrees
        self.roll_index = d["roll_index"]
        self.terms = d["terms"]            # name -> (K,) uint32, only the terms the run computed
        self.com_distance = d["com_distance"]

    def __len__(self):
        return len(self.score)

    def __repr__(self):
        return f"Grasps({len(self)}, best score {self.score[0] if len(self) else None})"


class MetricMap:
    """One metric's map over the mapped voxels."""

    def __init__(self, d):
        self.name = d["name"]
        self.id = d["id"]
        self.params = d["params"]
        self.scores = d["scores"]        # (N, R)
        self.map = d["map"]              # (N,) the best roll's score
        self.best_roll = d["best_roll"]  # (N,) uint8
        self.fragile = d.get("fragile")  # (N,) bool with fragile zones, else None
        self.grasps = Grasps(d["grasps"])

    def __repr__(self):
        return f"MetricMap({self.name!r}, {len(self.map)} voxels)"


class Plan:
    """A finished plan: the mapped voxels and, per metric, the map and the best grasps."""

    def __init__(self, run):
        self._run = run
        v = run.voxel_arrays()
        self.voxels = v["voxels"]    # (N, 3) int32 lattice indices
        self.centres = v["centres"]  # (N, 3) metres
        self.normals = v["normals"]  # (N, 3)
        self.metrics = [MetricMap(run.metric_arrays(i)) for i in range(run.metric_count())]
        self.info = run.info()

    def metric(self, name):
        for m in self.metrics:
            if m.name == name or str(m.id) == str(name):
                return m
        raise KeyError(f"no metric {name!r} in this plan; it has {', '.join(m.name for m in self.metrics)}")

    # The first metric's arrays (the only one unless several were asked for).
    scores = property(lambda self: self.metrics[0].scores)
    map = property(lambda self: self.metrics[0].map)
    best_roll = property(lambda self: self.metrics[0].best_roll)
    grasps = property(lambda self: self.metrics[0].grasps)

    def save(self, folder, formats=None):
        """Writes the files `graspmap plan --out FOLDER --formats ...` writes (all found by default);
        returns their paths. Nothing is written unless every file is."""
        f = formats if isinstance(formats, str) or formats is None else ",".join(formats)
        return [p for _, p in self._run.save(os.fspath(folder), f or "")]

    def __repr__(self):
        return f"Plan({self.info['source']!r}, {len(self.voxels)} voxels, metrics {[m.name for m in self.metrics]})"


class Local(Plan):
    """A one-voxel analysis: every roll of the surface voxel at the point, in roll order."""

    def save(self, folder, formats=None):
        """Writes grasps.json as `graspmap local --out FOLDER` does; returns its paths."""
        return [p for _, p in self._run.save(os.fspath(folder), "")]


class Occupancy(NamedTuple):
    array: np.ndarray    # bool (X, Y, Z)
    leaf: float          # metres
    origin: tuple        # the minimum corner of voxel [0, 0, 0], metres


_D = _graspmap


def plan(target, gripper=_D.default_gripper, metric=_D.default_metric, leaf=None, rolls=_D.default_rolls,
         threads=0, layout=_D.default_layout, backend=_D.default_backend, standoff=0.0, roi=None, params=None,
         top=_D.default_top, nms_radius=None, normal_radius=_D.default_normal_radius, origin=None,
         reader_options=None, fragile=None, mass=None, density=_D.default_density, plugin_dirs=None,
         calibration=None, progress=None):
    """Plans `target` as `graspmap plan` does; returns a Plan. See docs/python.md.
    `progress(done, total)`, when given, hears the candidates scored, about ten times a second."""
    given = dict(target=target, gripper=gripper, metric=metric, leaf=leaf, rolls=rolls, threads=threads,
                 layout=layout, backend=backend, standoff=standoff, roi=roi, params=params, top=top,
                 nms_radius=nms_radius, normal_radius=normal_radius, origin=origin, reader_options=reader_options,
                 fragile=fragile, mass=mass, density=density, calibration=calibration)
    return Plan(_call(given, plugin_dirs, None, "plan", progress))


def local(target, at, gripper=_D.default_gripper, metric=_D.default_metric, leaf=None, rolls=_D.default_rolls,
          threads=0, backend=_D.default_backend, standoff=0.0, params=None, normal_radius=_D.default_normal_radius,
          origin=None, reader_options=None, mass=None, density=_D.default_density, plugin_dirs=None):
    """Every roll of the surface voxel at point `at` (metres), every term counted, as `graspmap local`."""
    given = dict(target=target, gripper=gripper, metric=metric, leaf=leaf, rolls=rolls, threads=threads,
                 layout=_D.default_layout, backend=backend, standoff=standoff, roi=None, params=params,
                 top=_D.default_top, nms_radius=None, normal_radius=normal_radius, origin=origin,
                 reader_options=reader_options, fragile=None, mass=mass, density=density, calibration=None)
    return Local(_call(given, plugin_dirs, [float(x) for x in at], "local", None))


def _args(g, plugin_dirs, at):
    """The keyword arguments as the extension reads them (python/src/request_args.hpp)."""
    return dict(
        target=g["target"], gripper=_gripper_arg(g["gripper"]), metric=_metric_text(g["metric"]),
        leaf=float("nan") if g["leaf"] is None else float(g["leaf"]), rolls=int(g["rolls"]),
        threads=int(g["threads"]), layout=str(g["layout"]), backend=str(g["backend"]),
        standoff=float(g["standoff"]), roi=None if g["roi"] is None else [float(x) for x in g["roi"]],
        params=_settings(g["params"], "params"), top=int(g["top"]),
        nms_radius=float("nan") if g["nms_radius"] is None else float(g["nms_radius"]),
        normal_radius=int(g["normal_radius"]), origin=g["origin"],
        reader_options=_settings(g["reader_options"], "reader_options"), fragile=list(g["fragile"] or []),
        mass=None if g["mass"] is None else float(g["mass"]), density=float(g["density"]),
        plugin_dirs=_plugin_dirs(plugin_dirs), at=at)


def _call(g, plugin_dirs, at, name, progress):
    shown = {k: v for k, v in g.items() if k != "target" or isinstance(v, (str, os.PathLike))}
    return _graspmap.plan(_args(g, plugin_dirs, at), os.fspath(g["calibration"] or ""), _command(name, shown),
                          progress)


class Trials:
    """Capture trials (../shared/spec/simulate.md), one per chosen candidate, in trial order."""

    def __init__(self, run):
        self._run = run
        d = run.trial_arrays()
        self.voxel = d["voxel"]            # (T, 3) int32
        self.roll_index = d["roll_index"]  # (T,)
        self.pose = d["pose"]              # (T, 4, 4), as Grasps.pose
        self.metrics = d["metrics"]        # the metric names of the columns of scores
        self.scores = d["scores"]          # (T, M) every metric's score of the candidate
        self.success = d["success"]        # (T,) bool
        self.failure = d["failure"]        # list of T: None, 'collision', 'no contact' or 'slipped'
        self.held = d["held"]              # (T,) mean of reached / limit over the disturbance tests
        self.seconds = d["seconds"]
        self.threads = d["threads"]

    def __len__(self):
        return len(self.success)

    def save(self, folder):
        """Writes trials.json, trials.csv, summary.json and calibration.png as `graspmap simulate --out FOLDER`."""
        return self._run.save(os.fspath(folder))


def simulate(target, candidates="best", seed=1, trial_params=None, gripper=_D.default_gripper,
             metric=_D.default_metric, leaf=None, rolls=_D.default_rolls, threads=0, standoff=0.0, params=None,
             top=_D.default_top, normal_radius=_D.default_normal_radius, origin=None, reader_options=None,
             mass=None, density=_D.default_density, plugin_dirs=None):
    """`graspmap simulate`: plans the target, chooses the candidates (best, sample:N or a file) and runs
    a capture trial in MuJoCo for each; returns Trials. Only where graspmap was built with MuJoCo."""
    if not _graspmap.has_simulate:
        raise RuntimeError("simulate: this graspmap was built without MuJoCo (install libmujoco-dev, then rebuild)")
    given = dict(target=target, gripper=gripper, metric=metric, leaf=leaf, rolls=rolls, threads=threads,
                 layout=_D.default_layout, backend=_D.default_backend, standoff=standoff, roi=None, params=params,
                 top=top, nms_radius=None, normal_radius=normal_radius, origin=origin,
                 reader_options=reader_options, fragile=None, mass=mass, density=density)
    shown = {k: v for k, v in given.items() if k != "target" or isinstance(v, (str, os.PathLike))}
    shown.update(candidates=candidates, seed=seed, trial_params=trial_params)
    return Trials(_graspmap.simulate(_args(given, plugin_dirs, None), _settings(trial_params, "trial_params"),
                                     os.fspath(candidates), int(seed), _command("simulate", shown)))


def voxelize(target, leaf=None, reader_options=None, gripper=_D.default_gripper, plugin_dirs=None):
    """The occupied voxels of a target as its reader gives them (the default leaf rule of `gripper`
    for meshes and clouds without a leaf): an Occupancy (array, leaf, origin)."""
    a, h, o = _graspmap.occupancy(target, float("nan") if leaf is None else float(leaf),
                                  _settings(reader_options, "reader_options"), _gripper_arg(gripper),
                                  _plugin_dirs(plugin_dirs))
    return Occupancy(a, h, o)


def grippers():
    """The gripper presets: name, width, depth, thickness (m) and a summary of the body."""
    return _graspmap.presets()


def metrics(plugin_dirs=None):
    """The metric plugins found, with their parameters (name, default, range, help)."""
    return _graspmap.metrics(_plugin_dirs(plugin_dirs))
