//! The stiffness-matrix method for a horizontally layered soil (P-SV waves): exact layer and
//! half-space stiffness matrices in the (wavenumber `k`, frequency `omega`) domain, and the
//! vertical surface compliance under a vertical surface load ([`surface_compliance`]).
//!
//! References: E. Kausel and J. M. Roesset, "Stiffness matrices for layered soils", Bull.
//! Seismol. Soc. Am. 71 (1981) 1743-1761 (the method); the half-space compliance
//! `u_z = k_s^2 nu_p / (mu [4 k^2 nu_p nu_s - (2k^2 - k_s^2)^2])` (Lamb) is the independent
//! check of [`half_space_compliance`] in the tests.
//!
//! Conventions: time dependence `exp(i omega t)`, `z` down, fields `exp(i k x)`; for a point
//! load the same matrices hold for the Hankel amplitudes (`u_z ~ J_0(k r)`,
//! `u_r ~ J_1(k r)`), so `u_z(r) = (1/2 pi) int_0^inf u_z(k) J_0(k r) k dk` per unit force.
//! `omega` may be complex (`omega_r - i eta`, the exponential window): the vertical
//! wavenumbers `nu = sqrt(k^2 - k_{p,s}^2)` are taken with `Re nu >= 0` (decaying with depth),
//! which is the causal continuation for `Im omega < 0`.
//!
//! Decisions:
//! - A layer's matrix is built numerically as `K = F D^-1` from its four plane-wave
//!   solutions (down-going P and S normalised at the top, up-going at the bottom), so every
//!   exponential is `exp(-nu h)` with `|.| <= 1`: no overflow at large `k h`. The P and S
//!   solutions become parallel as `k_s / k -> 0`; the loss of digits is about
//!   `(k / |k_s|)^2 eps`, 1e-10 at the wavenumbers and frequencies the provider uses.
//! - Hysteretic damping: `mu* = mu (1 + 2 i xi sgn(Re omega))` (0 at `Re omega = 0`, where
//!   the response of a real signal must be real).
//! - The layers are condensed from the base upwards (2x2 Schur complements), so a profile of
//!   `n` layers costs `n` 4x4 inversions per `(k, omega)`.

use nalgebra::{Complex, Matrix2, Matrix4};

pub type C64 = Complex<f64>;

const I: C64 = C64 { re: 0.0, im: 1.0 };

/// An isotropic linear elastic material with hysteretic damping: shear wave speed c_s [m/s],
/// Poisson's ratio nu [-], density rho [kg/m^3], damping ratio xi [-].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub shear_wave_speed: f64,
    pub poisson_ratio: f64,
    pub density: f64,
    pub damping_ratio: f64,
}

impl Material {
    /// Shear modulus G = rho c_s^2 [Pa] (undamped).
    pub fn shear_modulus(&self) -> f64 {
        self.density * self.shear_wave_speed * self.shear_wave_speed
    }
    /// Compression wave speed c_p [m/s].
    pub fn compression_wave_speed(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.shear_wave_speed * ((2.0 - 2.0 * nu) / (1.0 - 2.0 * nu)).sqrt()
    }
    /// The complex moduli and squared body wavenumbers at `omega`: `(mu*, lambda*, k_s^2, k_p^2)`.
    pub fn at(&self, omega: C64) -> (C64, C64, C64, C64) {
        let sgn = if omega.re > 0.0 {
            1.0
        } else if omega.re < 0.0 {
            -1.0
        } else {
            0.0
        };
        let mu = C64::new(1.0, 2.0 * self.damping_ratio * sgn) * self.shear_modulus();
        let nu = self.poisson_ratio;
        let lambda = mu * (2.0 * nu / (1.0 - 2.0 * nu));
        let rw2 = omega * omega * self.density;
        (mu, lambda, rw2 / mu, rw2 / (lambda + mu * 2.0))
    }
    /// The static limit `(1 - nu)/G*` of `k u_z(k)` at large `k` (the leading term of the
    /// surface compliance of a half-space of this material, Boussinesq's).
    pub fn static_coefficient(&self, omega: C64) -> C64 {
        let (mu, ..) = self.at(omega);
        C64::new(1.0 - self.poisson_ratio, 0.0) / mu
    }
    /// `beta` of the large-`k` expansion `k u_z = (1 - nu)/G* [1 + beta k_s^2 / k^2 + ...]`
    /// of the half-space compliance: `(3 e^4 - 4 e^2 + 3) / (4 (1 - e^2))`, `e = c_s/c_p`
    /// (the series of the Lamb compliance above in `k_s^2 / k^2`).
    pub fn asymptotic_beta(&self) -> f64 {
        let e2 = (1.0 - 2.0 * self.poisson_ratio) / (2.0 - 2.0 * self.poisson_ratio);
        (3.0 * e2 * e2 - 4.0 * e2 + 3.0) / (4.0 * (1.0 - e2))
    }
}

/// A layer of the profile: its material and thickness h [m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    pub material: Material,
    pub thickness: f64,
}

/// What lies below the last layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Base {
    /// A homogeneous elastic half-space.
    HalfSpace(Material),
    /// A rigid base (zero displacement at the last layer's bottom).
    Rigid,
}

/// Displacements `(U, W)` and tractions `(tau_xz, sigma_zz)` of the four plane-wave
/// solutions at depth offset: `P/S` down-going `exp(-nu z)`, up-going `exp(+nu z)`, each times
/// its exponential factor `e`.
struct Waves {
    mu: C64,
    two_k2_ks2: C64,
    k: f64,
    nu_p: C64,
    nu_s: C64,
}

impl Waves {
    fn new(m: &Material, k: f64, omega: C64) -> Self {
        let (mu, _lambda, ks2, kp2) = m.at(omega);
        let k2 = C64::new(k * k, 0.0);
        Waves { mu, two_k2_ks2: k2 * 2.0 - ks2, k, nu_p: (k2 - kp2).sqrt(), nu_s: (k2 - ks2).sqrt() }
    }
    /// `[U, W, tau, sigma]` of the P (`s_wave = false`) or S wave, `dir = -1` down-going,
    /// `+1` up-going, times `e`.
    fn column(&self, s_wave: bool, dir: f64, e: C64) -> [C64; 4] {
        let (mu, k) = (self.mu, self.k);
        let ik = I * k;
        if !s_wave {
            let nu = self.nu_p * dir;
            [ik * e, nu * e, ik * nu * mu * 2.0 * e, mu * self.two_k2_ks2 * e]
        } else {
            let nu = self.nu_s * dir;
            [-nu * e, ik * e, -mu * self.two_k2_ks2 * e, ik * nu * mu * 2.0 * e]
        }
    }
}

/// Below this `(k / |k_s|)^2` the plane-wave basis `{P, S}` is used as it is; above it the
/// nearly parallel S column is replaced by `X = (i k S -+ nu_s P) / (nu_p - nu_s)`, evaluated
/// without cancellation (the basis change cancels in `K = F D^-1`): the P and S solutions
/// become parallel as `k_s / k -> 0` and `{P, S}` loses about `(k/|k_s|)^4 eps`.
const DEGENERATE: f64 = 10.0;

/// `(exp(x) - 1) / x`, accurate near 0.
fn expm1_over(x: C64) -> C64 {
    if x.norm() < 0.1 {
        // Taylor series to x^8 (the next term below 3e-16 for |x| < 0.1).
        let mut term = C64::new(1.0, 0.0);
        let mut sum = term;
        for n in 2..=9 {
            term = term * x / n as f64;
            sum += term;
        }
        sum
    } else {
        (x.exp() - 1.0) / x
    }
}

impl Waves {
    /// `nu_p nu_s - k^2` without cancellation.
    fn c1(&self, ks2: C64, kp2: C64) -> C64 {
        let k2 = self.k * self.k;
        (ks2 * kp2 - (ks2 + kp2) * k2) / (self.nu_p * self.nu_s + k2)
    }
    /// `[U, W, tau, sigma]` of `X` (see [`DEGENERATE`]) at distance `zeta` from the surface the
    /// waves decay away from (`dir = -1`: down-going from the top; `+1`: up-going from the
    /// bottom, mirrored: `U` and `sigma` change sign).
    fn x_column(&self, ks2: C64, kp2: C64, dir: f64, zeta: f64) -> [C64; 4] {
        let (mu, k) = (self.mu, self.k);
        let ik = I * k;
        let delta = (ks2 - kp2) / (self.nu_p + self.nu_s); // nu_p - nu_s
        let ep = (-self.nu_p * zeta).exp();
        // (exp(-nu_s zeta) - exp(-nu_p zeta)) / delta
        let d1 = if (delta * zeta).norm() < 0.1 { ep * zeta * expm1_over(delta * zeta) } else { ((-self.nu_s * zeta).exp() - ep) / delta };
        let c1d = self.c1(ks2, kp2) / delta;
        let c2d = (-self.c1(ks2, kp2) * 2.0 - ks2) / delta;
        let sgn = -dir; // +1 down-going, -1 up-going
        [
            ik * self.nu_s * d1 * sgn,
            -d1 * (k * k) + c1d * ep,
            -ik * mu * (self.two_k2_ks2 * d1 + c2d * ep),
            mu * self.nu_s * (d1 * (2.0 * k * k) + ks2 / delta * ep) * sgn,
        ]
    }
}

/// The 4x4 stiffness of a layer of thickness `h` (DOFs `U_top, W_top, U_bot, W_bot`; nodal
/// forces = K displacements), or `None` if singular.
pub fn layer_stiffness(m: &Material, h: f64, k: f64, omega: C64) -> Option<Matrix4<C64>> {
    let w = Waves::new(m, k, omega);
    let (_mu, _l, ks2, kp2) = m.at(omega);
    let (ep, es) = ((-w.nu_p * h).exp(), (-w.nu_s * h).exp());
    let one = C64::new(1.0, 0.0);
    let stable = k * k > DEGENERATE * ks2.norm();
    // Columns: P down, S (or X) down, P up, S (or X) up; at z = 0 and z = h.
    let cols = [
        (w.column(false, -1.0, one), w.column(false, -1.0, ep)),
        if stable { (w.x_column(ks2, kp2, -1.0, 0.0), w.x_column(ks2, kp2, -1.0, h)) } else { (w.column(true, -1.0, one), w.column(true, -1.0, es)) },
        (w.column(false, 1.0, ep), w.column(false, 1.0, one)),
        if stable { (w.x_column(ks2, kp2, 1.0, h), w.x_column(ks2, kp2, 1.0, 0.0)) } else { (w.column(true, 1.0, es), w.column(true, 1.0, one)) },
    ];
    let mut d = Matrix4::<C64>::zeros();
    let mut f = Matrix4::<C64>::zeros();
    for (j, (top, bot)) in cols.iter().enumerate() {
        d[(0, j)] = top[0];
        d[(1, j)] = top[1];
        d[(2, j)] = bot[0];
        d[(3, j)] = bot[1];
        // Nodal forces: minus the traction at the top (outward normal -z), plus at the bottom.
        f[(0, j)] = -top[2];
        f[(1, j)] = -top[3];
        f[(2, j)] = bot[2];
        f[(3, j)] = bot[3];
    }
    d.try_inverse().map(|di| f * di)
}

/// The 2x2 stiffness of a half-space's surface (DOFs `U, W`), or `None` if singular.
pub fn half_space_stiffness(m: &Material, k: f64, omega: C64) -> Option<Matrix2<C64>> {
    let w = Waves::new(m, k, omega);
    let (_mu, _l, ks2, kp2) = m.at(omega);
    let one = C64::new(1.0, 0.0);
    let p = w.column(false, -1.0, one);
    let s = if k * k > DEGENERATE * ks2.norm() { w.x_column(ks2, kp2, -1.0, 0.0) } else { w.column(true, -1.0, one) };
    let d = Matrix2::new(p[0], s[0], p[1], s[1]);
    let f = Matrix2::new(-p[2], -s[2], -p[3], -s[3]);
    d.try_inverse().map(|di| f * di)
}

/// Vertical surface displacement [m^3/N in the (k) domain] under a unit downward surface
/// force amplitude, downward positive: the stiffness matrices condensed from the base up.
/// `None` if a matrix is singular (an eigenvalue of an undamped profile hit exactly).
pub fn surface_compliance(layers: &[Layer], base: &Base, k: f64, omega: C64) -> Option<C64> {
    // Condensed stiffness of everything below the current interface.
    let mut below: Option<Matrix2<C64>> = match base {
        Base::HalfSpace(m) => Some(half_space_stiffness(m, k, omega)?),
        Base::Rigid => None,
    };
    for layer in layers.iter().rev() {
        let kl = layer_stiffness(&layer.material, layer.thickness, k, omega)?;
        let ktt = kl.fixed_view::<2, 2>(0, 0).into_owned();
        below = Some(match below {
            // Rigid base under this layer: its bottom is fixed.
            None => ktt,
            Some(s) => {
                let ktb = kl.fixed_view::<2, 2>(0, 2).into_owned();
                let kbt = kl.fixed_view::<2, 2>(2, 0).into_owned();
                let kbb = kl.fixed_view::<2, 2>(2, 2).into_owned() + s;
                ktt - ktb * kbb.try_inverse()? * kbt
            }
        });
    }
    let s = below?;
    // Unit vertical force: the W entry of S^-1 e_W.
    Some(s.try_inverse()?[(1, 1)])
}

/// Lamb's closed form of the half-space surface compliance (the independent reference of the
/// tests): `k_s^2 nu_p / (mu* [4 k^2 nu_p nu_s - (2 k^2 - k_s^2)^2])`, the Rayleigh function
/// in the form without cancellation at `k >> |k_s|`:
/// `4 k^2 (nu_p nu_s - k^2) + k_s^2 (4 k^2 - k_s^2)` with
/// `nu_p nu_s - k^2 = (k_s^2 k_p^2 - k^2 (k_s^2 + k_p^2)) / (nu_p nu_s + k^2)`.
pub fn half_space_compliance(m: &Material, k: f64, omega: C64) -> C64 {
    let (mu, _l, ks2, kp2) = m.at(omega);
    let k2 = k * k;
    let (nu_p, nu_s) = ((C64::new(k2, 0.0) - kp2).sqrt(), (C64::new(k2, 0.0) - ks2).sqrt());
    let c1 = (ks2 * kp2 - (ks2 + kp2) * k2) / (nu_p * nu_s + k2);
    ks2 * nu_p / (mu * (c1 * (4.0 * k2) + ks2 * (C64::new(4.0 * k2, 0.0) - ks2)))
}

/// The regularised large-`k` asymptote of the top material's compliance that the provider
/// subtracts before the wavenumber integral, `A [1/sqrt(k^2 + a^2) + B/(k^2 + a^2)^(3/2)]`
/// with `A = (1 - nu)/G*`, `B = beta k_s^2 + a^2/2` (matches the first two terms of the
/// expansion in `1/k`), and its exact Hankel transform
/// `(1/2 pi) int_0^inf (.) J_0(k r) k dk = A/(2 pi) [exp(-a r)/r + B exp(-a r)/a]`.
#[derive(Debug, Clone, Copy)]
pub struct Asymptote {
    a: f64,
    amp: C64,
    b: C64,
}

impl Asymptote {
    /// For the top material `m` at `omega`, regularised at wavenumber `a` [1/m] > 0.
    pub fn new(m: &Material, omega: C64, a: f64) -> Self {
        let (_mu, _l, ks2, _kp2) = m.at(omega);
        Asymptote { a, amp: m.static_coefficient(omega), b: ks2 * m.asymptotic_beta() + 0.5 * a * a }
    }
    /// The asymptote at wavenumber `k`.
    pub fn at_k(&self, k: f64) -> C64 {
        let q = k * k + self.a * self.a;
        self.amp * (C64::new(1.0 / q.sqrt(), 0.0) + self.b / (q * q.sqrt()))
    }
    /// Its Hankel transform at distance `r` > 0 [m/N].
    pub fn at_r(&self, r: f64) -> C64 {
        let e = (-self.a * r).exp();
        self.amp * (C64::new(e / r, 0.0) + self.b * (e / self.a)) / (2.0 * std::f64::consts::PI)
    }
}
