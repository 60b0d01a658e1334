"""The command line against the real compiled core (skipped until it is built)."""

import numpy as np
import pytest

pytest.importorskip("vbikit._core")

from vbikit.cli import main  # noqa: E402
from vbikit.results import Result  # noqa: E402


def test_default_run_seed000(tmp_path, capsys):
    assert main(["--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "peak midspan deflection" in out and "peak contact force per axle" in out and "DAF" in out
    r = Result.from_npz(tmp_path / "half_car_100m_bridge.npz")
    assert (tmp_path / "half_car_100m_bridge.png").stat().st_size > 0
    # the static wheel loads carry the 10 t vehicle: (9000 + 2 x 500) kg x g
    assert np.sum(r.static_wheel_load) == pytest.approx(10000.0 * 9.81, rel=1e-9)
    # seed 000: the max contact force is about 50 kN per axle on a very smooth road
    assert np.all(np.abs(r.peak_contact_force - 49.05e3) < 2e3)
