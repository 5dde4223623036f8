"""Ctrl-C during a long plan raises KeyboardInterrupt promptly and leaves no
output, not even a temporary file."""
import os
import signal
import subprocess
import sys
import time

CHILD = r"""
import sys, graspmap
said = []
def progress(done, total):  # the first report: the sweep is under way
    if not said:
        said.append(print("sweeping", flush=True))
try:
    res = graspmap.plan("builtin:satellite", leaf=float(sys.argv[2]), metric=[1, 2, 3, 4, 5, 6, 7], rolls=32,
                        progress=progress)
    print("planned", flush=True)
    res.save(sys.argv[1])
    print("saved", flush=True)
except KeyboardInterrupt:
    print("KeyboardInterrupt", flush=True)
    sys.exit(3)
"""


def test_sigint_raises_keyboard_interrupt(tmp_path):
    out = tmp_path / "out"
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(out), "0.01"], stdout=subprocess.PIPE, text=True,
                             env=dict(os.environ, TMPDIR=str(tmp_path)))
    # Signalled inside the sweep: the phases before it (the span templates'
    # plan, the result arrays) are checked between them, not within.
    assert child.stdout.readline().strip() == "sweeping"
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    line = child.stdout.readline().strip()
    took = time.monotonic() - sent  # to the KeyboardInterrupt, before the interpreter's own exit
    rest, _ = child.communicate(timeout=30)
    assert line != "planned", "the plan ended before the signal; make it longer"
    assert line == "KeyboardInterrupt" and rest == ""
    assert child.returncode == 3
    print(f"SIGINT to KeyboardInterrupt: {took:.3f} s")
    assert took < 1.0
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []  # no output folder, no scratch folder left
