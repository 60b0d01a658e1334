"""Memory stays flat in run length when a run streams into its store: the peak resident set
of a fresh process running one 1e6-step run streamed is within a few MiB of a 1e4-step
run's, where in memory it grows by about the history's size (benches/python/batch_memory.py
prints the table)."""

import importlib.util
import os

import pytest

from vbikit.batch_runner import streaming_available

BENCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "benches", "python", "batch_memory.py")


def _bench():
    spec = importlib.util.spec_from_file_location("batch_memory", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.skipif(not streaming_available(), reason="this build of the core cannot stream runs")
def test_peak_memory_of_a_streamed_run_is_flat_in_run_length():
    bench = _bench()
    small, large = bench.measure(10_000, True), bench.measure(1_000_000, True)
    in_memory = bench.measure(1_000_000, False)
    # The in-memory run keeps ~12 histories of 1e6 float64 rows (~100 MiB): the probe sees it.
    assert in_memory["peak_kib"] - small["peak_kib"] > 60 * 1024, (small, in_memory)
    # Streamed: one chunk (4096 rows) of each history, plus the longer road profile (1.6 MB).
    assert large["peak_kib"] - small["peak_kib"] < 16 * 1024, (small, large)
