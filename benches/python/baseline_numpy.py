"""Plain numpy baseline: the coupled vehicle-bridge Newmark of the VBI lecture, the MATLAB way.

The 10 t half car of the main job (4 DOFs: body bounce at the CG, pitch nose up, front and rear unsprung
masses) crosses a simply supported Euler-Bernoulli beam of two-node Hermitian elements
(consistent mass, no bridge damping) on a smooth road. Every time step the FULL coupled
matrices (vehicle + bridge DOFs, with the contact terms from the Hermitian shape vectors at
the wheel positions) are assembled and the full coupled effective matrix is solved densely
with ``np.linalg.solve``: the lecture's MATLAB approach (which even calls ``inv``). This is the
baseline vbikit's Schur-complement step is measured against; it is written to be plain and
honest, not deliberately slow (constant blocks are built once, only the contact terms change).

Conventions (those of vbikit):
- displacements UP positive; vehicle DOFs measured from their static equilibrium on a rigid
  flat road; the bridge starts undeformed and at rest;
- tyre j at x_j(t) sees u_j = N_j(x_j) . y + r_j (N_j = 0 off the deck);
- contact force P_j = W_j + k_u (u_j - z_uj) (compression positive, tyre damping 0);
- the bridge carries -sum_j N_j P_j, the unsprung DOF of wheel j carries +(P_j - W_j).

Moving the y-dependent part of P_j to the left-hand side gives the time-dependent coupled
stiffness

    K(t) = [[K_v + diag(k_u on z_u),        -k_u e_uj N_j^T        ],
            [-k_u N_j e_uj^T,        K_b + sum_j k_u N_j N_j^T      ]]

and the load f(t) = [0 ; -sum_j N_j W_j] (+ k_u r_j on z_uj for a rough road; here r = 0).
Newmark acceleration form, exactly as in the lecture's ``newmark_beta``:

    [M + gamma dt C + beta dt^2 K(t+dt)] a(t+dt) = f(t+dt) - C (v + (1-gamma) dt a)
                                                   - K(t+dt) (x + dt v + (1/2-beta) dt^2 a)

Run ``python benches/python/baseline_numpy.py`` for its own physics checks (static limit).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

# Single-threaded BLAS by default (override by setting the variables): on a shared 2-core
# machine OpenBLAS's threads thrash on these small matrices (50 elements: 113 ms/step with
# threads vs 0.36 ms/step without, measured), which would make the baseline look dishonestly slow.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import numpy as np  # noqa: E402

GRAVITY = 9.81  # m/s^2, as vbikit_core::GRAVITY


@dataclass
class HalfCar:
    """The 10 t half car. Wheels: front (at +d1 from the CG), rear (at -d2)."""
    ms: float = 9000.0
    d1: float = 1.75
    d2: float = 1.75
    mu: tuple = (500.0, 500.0)
    cs: tuple = (2000.0, 2000.0)
    ks: tuple = (4500.0, 4500.0)
    ku: tuple = (60000.0, 60000.0)
    pitch_inertia: float | None = None  # default ms d1 d2

    @property
    def inertia(self) -> float:
        return self.ms * self.d1 * self.d2 if self.pitch_inertia is None else self.pitch_inertia

    def matrices(self):
        """M, C, K (suspension only, tyres excluded) for DOFs [z_b, theta, z_u1, z_u2]."""
        M = np.diag([self.ms, self.inertia, self.mu[0], self.mu[1]])
        # Suspension strokes: front  z_b + d1 theta - z_u1, rear  z_b - d2 theta - z_u2.
        a1 = np.array([1.0, self.d1, -1.0, 0.0])
        a2 = np.array([1.0, -self.d2, 0.0, -1.0])
        K = self.ks[0] * np.outer(a1, a1) + self.ks[1] * np.outer(a2, a2)
        C = self.cs[0] * np.outer(a1, a1) + self.cs[1] * np.outer(a2, a2)
        return M, C, K

    def static_wheel_loads(self) -> np.ndarray:
        """W_j [N]: the body weight split by the lever rule plus the unsprung weight."""
        L = self.d1 + self.d2
        return np.array([self.ms * self.d2 / L + self.mu[0], self.ms * self.d1 / L + self.mu[1]]) * GRAVITY

    @property
    def wheel_offsets(self) -> np.ndarray:
        return np.array([self.d1, -self.d2])


@dataclass
class Beam:
    """Simply supported uniform Euler-Bernoulli beam, n_el Hermitian elements."""
    n_el: int = 20
    length: float = 100.0
    EI: float = 156e9
    rhoA: float = 3000.0
    free: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        n_full = 2 * (self.n_el + 1)
        restrained = {0, 2 * self.n_el}  # w at both ends (pinned)
        self.free = np.array([i for i in range(n_full) if i not in restrained])

    @property
    def le(self) -> float:
        return self.length / self.n_el

    @property
    def n_dof(self) -> int:
        return self.free.size

    def matrices(self):
        """Consistent mass and stiffness on the free DOFs (node-major (w, theta))."""
        l, n = self.le, self.n_el
        ke = self.EI / l**3 * np.array([[12, 6 * l, -12, 6 * l],
                                        [6 * l, 4 * l**2, -6 * l, 2 * l**2],
                                        [-12, -6 * l, 12, -6 * l],
                                        [6 * l, 2 * l**2, -6 * l, 4 * l**2]])
        me = self.rhoA * l / 420.0 * np.array([[156, 22 * l, 54, -13 * l],
                                              [22 * l, 4 * l**2, 13 * l, -3 * l**2],
                                              [54, 13 * l, 156, -22 * l],
                                              [-13 * l, -3 * l**2, -22 * l, 4 * l**2]])
        nf = 2 * (n + 1)
        K = np.zeros((nf, nf))
        M = np.zeros((nf, nf))
        for e in range(n):
            s = slice(2 * e, 2 * e + 4)
            K[s, s] += ke
            M[s, s] += me
        ix = np.ix_(self.free, self.free)
        return M[ix], K[ix]

    def shape(self, x: float) -> np.ndarray:
        """Hermitian shape vector N(x) on the free DOFs: w(x) = N(x) . y; zero off the deck."""
        out = np.zeros(2 * (self.n_el + 1))
        if 0.0 <= x <= self.length:
            l = self.le
            e = min(int(x / l), self.n_el - 1)
            xi = (x - e * l) / l
            out[2 * e:2 * e + 4] = [1 - 3 * xi**2 + 2 * xi**3, l * (xi - 2 * xi**2 + xi**3),
                                    3 * xi**2 - 2 * xi**3, l * (-xi**2 + xi**3)]
        return out[self.free]


def simulate_dense(car: HalfCar | None = None, beam: Beam | None = None, speed: float = 10.0,
                   dt: float = 1e-3, t_end: float | None = None, gamma: float = 0.5,
                   beta: float = 0.25, record_every: int = 1):
    """Run the coupled Newmark with a full dense solve per step.

    The front axle starts at x = 0; default t_end: the rear axle leaves the deck,
    (L + d1 + d2) / v. Returns a dict: time, midspan (displacement at L/2 [m]), contact_force
    (n_t x 2 [N]), z (n_t x 4 vehicle DOFs), static_wheel_load.
    """
    car = car or HalfCar()
    beam = beam or Beam()
    Mv, Cv, Kv = car.matrices()
    Mb, Kb = beam.matrices()
    nv, nb = 4, beam.n_dof
    n = nv + nb
    W = car.static_wheel_loads()
    ku = np.asarray(car.ku, dtype=float)
    offs = car.wheel_offsets
    unsprung = (2, 3)
    if t_end is None:
        t_end = (beam.length + offs[0] - offs[1]) / speed
    n_steps = int(round(t_end / dt)) if abs(t_end / dt - round(t_end / dt)) < 1e-9 * t_end / dt else int(np.ceil(t_end / dt))

    # Constant blocks of the coupled system (the tyre springs on the unsprung DOFs are always
    # there; only their coupling to the deck moves).
    M = np.zeros((n, n))
    M[:nv, :nv] = Mv
    M[nv:, nv:] = Mb
    C = np.zeros((n, n))
    C[:nv, :nv] = Cv  # no bridge damping, no tyre damping
    K0 = np.zeros((n, n))
    K0[:nv, :nv] = Kv
    for j, d in enumerate(unsprung):
        K0[d, d] += ku[j]
    K0[nv:, nv:] = Kb
    midspan_shape = beam.shape(0.5 * beam.length)

    x = np.zeros(n)
    v = np.zeros(n)
    a = np.zeros(n)  # static equilibrium at rest; the front axle on the support: a(0) = 0
    n_rec = n_steps // record_every + 1
    times = np.zeros(n_rec)
    mid = np.zeros(n_rec)
    P = np.zeros((n_rec, 2))
    Z = np.zeros((n_rec, nv))
    P[0] = W  # smooth road, vehicle in equilibrium, bridge undeformed
    c_c, c_k = gamma * dt, beta * dt * dt
    rec = 1
    for step in range(1, n_steps + 1):
        t = step * dt
        # Assemble the full coupled K(t) and f(t) at t_{n+1}.
        K = K0.copy()
        f = np.zeros(n)
        shapes = []
        for j, d in enumerate(unsprung):
            N = beam.shape(speed * t + offs[j] - offs[0])  # front axle at x = v t
            shapes.append(N)
            K[nv:, nv:] += ku[j] * np.outer(N, N)
            K[d, nv:] -= ku[j] * N
            K[nv:, d] -= ku[j] * N
            f[nv:] -= N * W[j]
        A = M + c_c * C + c_k * K
        b = f - C @ (v + (1 - gamma) * dt * a) - K @ (x + dt * v + (0.5 - beta) * dt * dt * a)
        a_new = np.linalg.solve(A, b)
        x = x + dt * v + dt * dt * (0.5 - beta) * a + dt * dt * beta * a_new
        v = v + dt * (1 - gamma) * a + dt * gamma * a_new
        a = a_new
        if step % record_every == 0:
            y = x[nv:]
            times[rec] = t
            mid[rec] = midspan_shape @ y
            for j, d in enumerate(unsprung):
                P[rec, j] = W[j] + ku[j] * (shapes[j] @ y - x[d])
            Z[rec] = x[:nv]
            rec += 1
    return {"time": times[:rec], "midspan": mid[:rec], "contact_force": P[:rec], "z": Z[:rec],
            "static_wheel_load": W, "n_steps": n_steps}


def static_midspan(beam: Beam, loads) -> float:
    """Static FE midspan deflection under downward point loads [(x, P), ...]."""
    _, Kb = beam.matrices()
    f = -sum(P * beam.shape(xp) for xp, P in loads)
    y = np.linalg.solve(Kb, f)
    return float(beam.shape(0.5 * beam.length) @ y)


def closed_form_midspan(beam: Beam, loads) -> float:
    """Euler-Bernoulli closed form: SS beam, point load P at a <= L/2, w(L/2) = -P a (3L^2 - 4a^2) / (48 EI)."""
    L = beam.length
    w = 0.0
    for xp, P in loads:
        a = min(xp, L - xp)
        w -= P * a * (3 * L * L - 4 * a * a) / (48 * beam.EI)
    return w


def _self_check():
    car, beam = HalfCar(), Beam()
    W = car.static_wheel_loads()
    wb = car.d1 + car.d2
    loads = [(0.5 * beam.length - car.d2, W[1]), (0.5 * beam.length + car.d1, W[0])]
    w_fe = static_midspan(beam, loads)
    w_cf = closed_form_midspan(beam, loads)
    print(f"static wheel loads W = {W} N")
    print(f"static midspan deflection, axles at 48.25/51.75 m: FE {w_fe:.9e} m, closed form {w_cf:.9e} m, "
          f"rel diff {abs(w_fe - w_cf) / abs(w_cf):.2e}")

    # Quasi-static crossing: v = 0.1 m/s, run until the vehicle is centred (CG at L/2).
    v_slow, dt_slow = 0.1, 1e-2
    t_c = (0.5 * beam.length + car.d1) / v_slow
    t0 = time.perf_counter()
    r = simulate_dense(car, beam, speed=v_slow, dt=dt_slow, t_end=t_c, record_every=10)
    el = time.perf_counter() - t0
    w_dyn = r["midspan"][-1]
    print(f"v = {v_slow} m/s, dt = {dt_slow} s, {r['n_steps']} steps ({el:.1f} s): midspan at t = {r['time'][-1]:.2f} s "
          f"(centred) {w_dyn:.9e} m; vs static FE: rel diff {abs(w_dyn - w_fe) / abs(w_fe):.2e}")
    on = r["time"] * v_slow - wb > 1.0  # both axles on the deck, past the entry transient
    dP = np.abs(r["contact_force"][on] - W).max(axis=0)
    print(f"  contact forces (both axles on the deck): max |P - W| = {dP} N  (W = {W[0]:.1f} N)")

    # The main job itself.
    t0 = time.perf_counter()
    r = simulate_dense(car, beam)
    el = time.perf_counter() - t0
    i = np.argmin(r["midspan"])
    print(f"main job (v = 10 m/s, dt = 1e-3): {r['n_steps']} steps in {el:.2f} s ({el / r['n_steps'] * 1e6:.1f} us/step); "
          f"min midspan {r['midspan'][i]:.6e} m at t = {r['time'][i]:.3f} s; "
          f"contact force range front {r['contact_force'][:, 0].min():.1f}..{r['contact_force'][:, 0].max():.1f} N, "
          f"rear {r['contact_force'][:, 1].min():.1f}..{r['contact_force'][:, 1].max():.1f} N")


if __name__ == "__main__":
    _self_check()
