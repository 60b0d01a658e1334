"""Fault-injection points for the crash tests of long-run batches (not a public API).

``pause_point(name)`` does nothing unless the environment variable ``VBIKIT_FAULT_PAUSE``
names ``name`` (a comma-separated list of names is allowed). Then it creates the file named
by ``VBIKIT_FAULT_READY`` (the test waits for it, then sends SIGKILL) and sleeps, so a test
can kill a batch exactly inside a critical section (halfway through a checkpoint write, a
summary-table append, a result rename). ``VBIKIT_FAULT_SKIP=k`` lets the first ``k`` passes
through the point go by before pausing.
"""

from __future__ import annotations

import os
import time

__all__ = ["pause_point"]

_passes: dict = {}


def pause_point(name: str) -> None:
    wanted = os.environ.get("VBIKIT_FAULT_PAUSE")
    if not wanted or name not in wanted.split(","):
        return
    n = _passes.get(name, 0)
    _passes[name] = n + 1
    if n < int(os.environ.get("VBIKIT_FAULT_SKIP", "0")):
        return
    ready = os.environ.get("VBIKIT_FAULT_READY")
    if ready:
        with open(ready, "w", encoding="utf-8") as f:
            f.write(f"{name} {os.getpid()}\n")
    while True:  # wait for the test's SIGKILL
        time.sleep(0.05)
