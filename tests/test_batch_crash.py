"""kill -9 a batch at many moments (random times from a fixed seed and inside every critical
section: "checkpoint-write", "chunk-write", "summary-write", "finalize"), resume each time:
the output ends byte for byte equal to an uninterrupted batch's, and nothing half-written is
ever named as complete (see tests/batch_crash.py)."""

import pytest

from batch_crash import FAULT_POINTS, crash_test


def test_kill_9_at_many_moments_then_resume_equals_an_uninterrupted_batch(tmp_path):
    pytest.importorskip("pyarrow")
    stats = crash_test(str(tmp_path), n_random=8, seed=20261216, workers=2)
    assert stats["kills"] >= 10, stats
    assert set(stats["points"]) == set(FAULT_POINTS), stats  # every critical section was hit
