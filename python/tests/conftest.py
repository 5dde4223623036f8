"""Shared helpers: the command next to the module, and readers of its files
that do not go through the module (numpy and json only)."""
import json
import os
import subprocess

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.environ.get("GRASPMAP_SOURCE_DIR", os.path.normpath(os.path.join(HERE, "..", "..")))

_PLY_TYPES = {"float": "<f4", "double": "<f8", "uchar": "u1", "ushort": "<u2", "int": "<i4", "uint": "<u4"}


def graspmap_bin():
    b = os.environ.get("GRASPMAP_BIN")
    if b:
        return b
    import graspmap
    return os.path.normpath(os.path.join(os.path.dirname(graspmap.__file__), "..", "..", "bin", "graspmap"))


def run_command(*args, check=True):
    """Runs the graspmap command; returns the completed process."""
    p = subprocess.run([graspmap_bin(), *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"graspmap {' '.join(args)} failed: {p.stderr}")
    return p


def read_ply(path):
    """map.ply as a numpy structured array (binary little endian, one vertex element)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    fields, n = [], None
    for line in data[:end].decode().splitlines():
        words = line.split()
        if words[:2] == ["element", "vertex"]:
            n = int(words[2])
        elif words[0] == "property":
            fields.append((words[2], _PLY_TYPES[words[1]]))
    assert "format binary_little_endian 1.0" in data[:end].decode()
    return np.frombuffer(data[end:], dtype=np.dtype(fields), count=n)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def without_run(doc):
    """grasps.json apart from what describes the run (timings, command, threads)."""
    return {k: v for k, v in doc.items() if k not in ("engine", "run", "seconds")}


@pytest.fixture
def tmp(tmp_path):
    return tmp_path
