"""Memory stays flat in run length when a run streams into its store: what a 1e6-step run
adds to its prepared model's peak resident set, streamed, is within a few MiB of a 1e4-step
run's, where in memory it grows by about the history's size (benches/python/batch_memory.py
prints the table). The preparation itself grows with the road's length (its profile
samples): that is input, not history."""

import importlib.util
import os

BENCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, "benches", "python", "batch_memory.py")


def _bench():
    spec = importlib.util.spec_from_file_location("batch_memory", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_peak_memory_of_a_streamed_run_is_flat_in_run_length():
    bench = _bench()
    run = lambda d: d["peak_kib"] - d["prepared_kib"]  # noqa: E731  (what the run adds)
    small, large = bench.measure(10_000, True), bench.measure(1_000_000, True)
    in_memory = bench.measure(1_000_000, False)
    # In memory the run keeps ~12 histories of 1e6 float64 rows (~90 MiB): the probe sees it.
    assert run(in_memory) > 60 * 1024, in_memory
    # Streamed: one chunk (4096 rows) of each history at a time.
    assert run(large) - run(small) < 8 * 1024, (small, large)
