"""Seed 000 sample 1: the 1-DOF quarter car (m = 10000 kg, c = 2000 kg/s, k = 10000 N/m,
v = 10 m/s, dt = 1 ms) on a road profile, against the seed's own `newmark_beta` listing and
against the exact solution of a smooth input."""

import numpy as np
import pytest

import vbikit as vb

M, C, K, V, DT = 10000.0, 2000.0, 10000.0, 10.0, 1e-3


def listing_newmark_beta(m, c, k, f, dt, X, G, B):
    """Seed 000's MATLAB `newmark_beta`, transcribed line by line (scalar system)."""
    x = np.zeros_like(f)
    dx = np.zeros_like(f)
    ddx = np.zeros_like(f)
    x[0], dx[0], ddx[0] = X
    A = m + dt * G * c + dt**2 * B * k
    Minv = 1.0 / A
    for tt in range(1, len(f)):
        b1 = -c * (dx[tt - 1] + (1 - G) * dt * ddx[tt - 1])
        b2 = -k * (x[tt - 1] + dt * dx[tt - 1] + (1 / 2 - B) * dt**2 * ddx[tt - 1])
        b = f[tt] + b1 + b2
        ddx[tt] = Minv * b
        dx[tt] = dx[tt - 1] + dt * (1 - G) * ddx[tt - 1] + dt * G * ddx[tt]
        x[tt] = x[tt - 1] + dt * dx[tt - 1] + dt**2 * (1 / 2 - B) * ddx[tt - 1] + dt**2 * B * ddx[tt]
    return x, dx, ddx


def sample_profile():
    """A deterministic rough profile sampled every 0.20 m (seed 000's profile-1.txt format):
    a sum of sines of wavelengths 3-40 m, a few mm high, starting flat at x = 0."""
    x = np.arange(0, 400.0 + 1e-9, 0.2)
    r = 2e-3 * np.sin(2 * np.pi * x / 40) + 1e-3 * np.sin(2 * np.pi * x / 11 + 0.3) + 4e-4 * np.sin(2 * np.pi * x / 3.1 + 1.1)
    return r - r[0]


def test_vbikit_newmark_equals_seed_listing():
    f = np.cumsum(np.random.default_rng(7).normal(size=6001)) * 10.0  # any force history
    x_ref, dx_ref, ddx_ref = listing_newmark_beta(M, C, K, f, DT, (0.0, 0.0, 0.0), 0.5, 0.25)
    t, x, dx, ddx = vb.newmark_beta(M, C, K, f, DT)
    x, ddx = np.reshape(x, (len(f), -1)), np.reshape(ddx, (len(f), -1))  # scalar systems come back 1-D
    scale = np.max(np.abs(x_ref))
    assert np.max(np.abs(x[:, 0] - x_ref)) <= 1e-12 * scale
    assert np.max(np.abs(ddx[:, 0] - ddx_ref)) <= 1e-12 * np.max(np.abs(ddx_ref))


def test_quarter_car_run_equals_listing_on_sampled_profile():
    # simulate() on a rigid road must be the listing fed with f = c r' + k r, where r and
    # r' = dr/dx v are the spline profile under the wheel (the same force history).
    R = sample_profile()
    prof = vb.Sampled(R, spacing=0.2)
    T = 30.0
    res = vb.simulate(vb.Simulation(None, [vb.VehicleRun(vb.QuarterCar1Dof(M, K, C), speed=V)], time_step=DT, duration=T, profiles=[prof]))
    x = res.wheel_position[:, 0]
    r, r1, _ = vb.evaluate_profile(prof, x)
    rt = r1 * V
    rt[0] = 0.0  # the vehicle stands still at t = 0 (it starts moving at its entry time)
    f = C * rt + K * r
    z_ref, _, _ = listing_newmark_beta(M, C, K, f, DT, (r[0], 0.0, 0.0), 0.5, 0.25)
    z = res.vehicles[0].displacement[:, 0]
    assert np.max(np.abs(z - z_ref)) <= 1e-12 * np.max(np.abs(z_ref))


def exact_bump_response(t, h, wavelength):
    """m z'' + c z' + k z = c r' + k r, r = h/2 (1 - cos(W t)), W = 2 pi v / wavelength, from rest
    at z = 0: constant + steady harmonic + homogeneous part fitted to z(0) = z'(0) = 0."""
    W = 2 * np.pi * V / wavelength
    # Harmonic forcing Re[F e^{iWt}] with F = -(k h/2) - i (c h W / 2)... as a + ib with
    # Re[(a+ib) e^{iWt}] = a cos - b sin: a = -k h/2, b = -c h W/2.
    F = -K * h / 2 - 1j * C * h * W / 2
    Z = F / (K - M * W**2 + 1j * C * W)
    lam = np.roots([M, C, K])  # complex pair
    # z_h = A1 e^{l1 t} + A2 e^{l2 t}: z(0) = -(h/2 + Re Z), z'(0) = -Re(i W Z)
    rhs = np.array([-(h / 2 + Z.real), -(1j * W * Z).real])
    A = np.linalg.solve(np.array([[1, 1], lam]), rhs)
    z = h / 2 + (Z * np.exp(1j * W * t)).real + (A[0] * np.exp(lam[0] * t) + A[1] * np.exp(lam[1] * t)).real
    return z


def test_second_order_convergence_on_smooth_input():
    h, wl = 0.05, 200.0
    errs = []
    for dt in (0.02, 0.01, 0.005):
        sim = vb.Simulation(None, [vb.VehicleRun(vb.QuarterCar1Dof(M, K, C), speed=V)], time_step=dt, duration=15.0,
                            profiles=[vb.Bump(start=0.0, length=wl, height=h)])
        res = vb.simulate(sim)
        z = res.vehicles[0].displacement[:, 0]
        errs.append(np.max(np.abs(z - exact_bump_response(res.time, h, wl))))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.1), (errs, orders)
