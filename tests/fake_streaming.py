"""A Python stand-in for the core's streamed runs (``Model.run_streamed``), for the batch tests
while the compiled core has none: it keeps the contract of ``PreparedModel.run_streamed``
(rows in chunks, the first call at step 0, ``wants_checkpoint`` after each chunk, resume from
a checkpoint's bytes giving the same rows and final table) by running the whole run in
memory and handing it over in pieces. It lets the batch runner drive the real
:func:`vbikit.stream.run_to_store` (checkpoints, resume, the "checkpoint-write" point) now.

``install()`` patches ``vbikit.solve.Model.run_streamed`` and makes
``vbikit.batch_runner.streaming_available()`` true. As a script, ``python fake_streaming.py
ARGS...`` installs it and runs ``vbikit ARGS...``.
"""

import struct
import sys

import numpy as np

HISTORY_DIMS = ("time", "receiver_time", "nodal_time")
_MAGIC = b"FAKESTREAM1"


def _rows_upto(n_rows: int, step: int, n_steps: int) -> int:
    """History rows handed over up to ``step`` (proportional; all of them at the end)."""
    return n_rows if step >= n_steps else min(n_rows, (n_rows * (step + 1)) // (n_steps + 1))


def run_streamed(self, sink, sample=None, chunk_steps=4096, resume=None):
    from vbikit.errors import ConfigError
    raw = self._prepared.run(sample, None)
    n_steps = int(self.n_steps)
    dims = raw["_dims"]
    hist = [k for k in raw if not k.startswith("_") and dims.get(k) and dims[k][0] in HISTORY_DIMS]
    start = 0
    if resume is not None:
        b = bytes(resume)
        if not b.startswith(_MAGIC) or len(b) != len(_MAGIC) + 16:
            raise ConfigError("resume", "<bytes>", "not a checkpoint of this model (bad header)")
        start, s = struct.unpack("<qq", b[len(_MAGIC):])
        if s != (-1 if sample is None else sample):
            raise ConfigError("resume", "<bytes>", "a checkpoint of another sample")
    steps = [0] + list(range(chunk_steps, n_steps, chunk_steps)) + [n_steps]
    steps = sorted(set(steps))
    prev = {k: (_rows_upto(len(raw[k]), start, n_steps) if resume is not None else 0) for k in hist}
    for step in steps:
        if resume is not None and step <= start:
            continue
        rows = {"_units": raw["_units"], "_dims": {k: dims[k] for k in hist}}
        for k in hist:
            upto = _rows_upto(len(raw[k]), step, n_steps)
            rows[k] = np.asarray(raw[k])[prev[k]:upto]
            prev[k] = upto
        if sink.rows(step, rows) is False:
            raise KeyboardInterrupt
        if step < n_steps and sink.wants_checkpoint(step):
            sink.checkpoint(step, _MAGIC + struct.pack("<qq", step, -1 if sample is None else sample))
    final = {k: v for k, v in raw.items() if k not in hist}
    return final


def model_run_streamed(self, sink, sample=None, chunk_steps=4096, resume=None):
    return run_streamed(self, sink, sample, chunk_steps, resume)


def install():
    import vbikit.batch_runner as br
    import vbikit.solve as solve
    solve.Model.run_streamed = model_run_streamed
    br.streaming_available = lambda: True


if __name__ == "__main__":
    install()
    from vbikit.cli import main
    sys.exit(main(sys.argv[1:]))
