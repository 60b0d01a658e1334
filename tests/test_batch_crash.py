"""kill -9 a batch at many moments (random times from a fixed seed and inside every critical
section), resume each time: the output ends byte for byte equal to an uninterrupted batch's,
and nothing half-written is ever named as complete (see tests/batch_crash.py)."""

import pytest

from vbikit.batch_runner import streaming_available
from batch_crash import FAULT_POINTS, VBIKIT, VBIKIT_PYTHON_STREAMED, crash_test


@pytest.mark.parametrize("mode", ["default", "python-streamed"])
def test_kill_9_at_many_moments_then_resume_equals_an_uninterrupted_batch(tmp_path, mode):
    pytest.importorskip("pyarrow")
    if mode == "python-streamed" and streaming_available():
        pytest.skip("the core streams runs: the default mode covers vbikit.stream")
    # Without the core's streamed runs the default batch uses its in-memory stand-in store,
    # which has no checkpoint to kill it in; "python-streamed" drives vbikit.stream over a
    # Python stand-in for the core's streamed runs (tests/fake_streaming.py), checkpoints too.
    streams = mode == "python-streamed" or streaming_available()
    points = FAULT_POINTS if streams else tuple(p for p in FAULT_POINTS if p != "checkpoint-write")
    stats = crash_test(str(tmp_path), n_random=8, seed=20261216, workers=2, points=points,
                       vbikit=VBIKIT_PYTHON_STREAMED if mode == "python-streamed" else VBIKIT)
    assert stats["kills"] >= 10, stats
    assert set(stats["points"]) == set(points), stats  # every critical section was hit at least once
