"""Issue 3 through the public Python API: ISO 8608 profile PSD (numpy Welch, independent of
the core), class fit, reproducibility, and bad input naming the field."""

import math

import numpy as np
import pytest

import vbikit
from vbikit.roads import fit_iso8608_class, welch_psd


def octave_db(r, dx, target, lo, hi, seg=1 << 15):
    n, g = welch_psd(r, dx, seg)
    out = []
    while lo * 2 <= hi * 1.0001:
        m = (n >= lo) & (n < 2 * lo)
        out.append(10 * math.log10(g[m].sum() / target(n[m]).sum()))
        lo *= 2
    return np.array(out)


@pytest.mark.parametrize("cls", list("ABCDEFGH"))
def test_iso_class_psd_variance_and_fit(cls):
    p = vbikit.Iso8608(class_=cls, length=26000.0, spacing=0.1, method="fft", seed=ord(cls))
    x, r = p.samples()
    db = octave_db(r, 0.1, p.target_psd, 0.011, 2.83)
    assert np.max(np.abs(db)) < 1.5, db
    # Target variance: int_{0.011}^{2.83} Gd(n0) (n/n0)^-2 dn = Gd n0^2 (1/n_min - 1/n_max).
    var_t = p.level * 0.1 ** 2 * (1 / 0.011 - 1 / 2.83)
    assert abs(r.var() / var_t - 1) < 0.03
    fitted, gd = fit_iso8608_class(r, 0.1)
    assert fitted == cls, (gd, p.level)


def test_same_seed_same_bytes_and_samples_differ():
    a = vbikit.Iso8608(class_="C", length=500.0, spacing=0.05, seed=3).samples()[1]
    b = vbikit.Iso8608(class_="C", length=500.0, spacing=0.05, seed=3).samples()[1]
    c = vbikit.Iso8608(class_="C", length=500.0, spacing=0.05, seed=3, sample=1).samples()[1]
    assert a.tobytes() == b.tobytes()
    assert not np.allclose(a, c)


@pytest.mark.parametrize("kw,field", [
    (dict(class_="C", gd_n0=-1e-6), "gd_n0"),
    (dict(gd_n0=float("nan")), "gd_n0"),
    (dict(class_="Z"), "class"),
    (dict(class_="C", n_min=2.0, n_max=1.0), "n_min"),
    (dict(class_="C", spacing=0.5), "spacing"),
])
def test_bad_input_names_field(kw, field):
    kw.setdefault("spacing", 0.1)
    with pytest.raises(vbikit.ConfigError) as e:
        vbikit.Iso8608(length=100.0, **kw)
    assert e.value.field == field


def test_wheel_radius_and_core_revalidation():
    with pytest.raises(vbikit.ConfigError) as e:
        vbikit.WheelIrregularity(radius=0.0)
    assert e.value.field == "radius"
    with pytest.raises(vbikit.ConfigError) as e:
        vbikit.RailIrregularity(length=100.0, spectrum="fra", class_=9)
    assert e.value.field == "class"


def test_fra4_psd():
    p = vbikit.RailIrregularity(spectrum="fra", class_=4, length=65000.0, spacing=0.25, method="fft", seed=2)
    x, r = p.samples()
    db = octave_db(r, 0.25, p.target_psd, 1 / 304.8, 1 / 1.524)
    assert np.max(np.abs(db)) < 1.5, db
