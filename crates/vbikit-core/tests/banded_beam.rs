//! The banded LDL^T factor against faer's sparse Cholesky on real beam matrices (pinned,
//! fixed and spring supports), and the factor failure of a beam as a ConfigError.

use vbikit_core::linalg::banded::{half_bandwidth, BandedLdlt, SymBand};
use vbikit_core::structure::assembly::sparse_mul;
use vbikit_core::structure::beam::{BeamSpec, Support, SupportKind};
use vbikit_core::structure::fe::FeBeam;
use vbikit_core::structure::Structure;

fn beams() -> Vec<BeamSpec> {
    let ss = BeamSpec::uniform_spans(&[100.0], 20, 156e9, 3000.0);
    let two_span = BeamSpec::uniform_spans(&[30.0, 40.0], 14, 2.1e10, 1800.0);
    let mut sprung = BeamSpec::uniform_spans(&[25.0], 10, 5e9, 900.0);
    sprung.supports = vec![
        Support { node: 0, kind: SupportKind::Fixed },
        Support { node: 5, kind: SupportKind::VerticalSpring { stiffness: 3e7 } },
        Support { node: 10, kind: SupportKind::RotationalSpring { stiffness: 4e8 } },
        Support { node: 10, kind: SupportKind::VerticalSpring { stiffness: 2e8 } },
    ];
    vec![ss, two_span, sprung]
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    let den: f64 = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    num / den
}

/// Reference: faer's sparse Cholesky (`FeBeam::factor_mk`) on the same matrices, and the
/// sparse CSC product; beams with pinned, fixed and spring supports.
#[test]
fn agrees_with_the_sparse_cholesky_and_product() {
    for spec in beams() {
        let fe = FeBeam::new(&spec, "bridge.beam").unwrap();
        let b = half_bandwidth(fe.stiffness());
        assert!(b <= 3, "node-major beam half-bandwidth is {b}");
        let (m, k) = (SymBand::from_sparse(fe.mass(), b), SymBand::from_sparse(fe.stiffness(), b));
        let n = fe.n_free();
        for (alpha, beta) in [(0.0, 1.0), (1.0, 2.5e-7), (1.0, 0.0)] {
            let band = BandedLdlt::new(&SymBand::lin_comb(alpha, &m, beta, &k)).unwrap();
            let mut sparse = fe.factor_mk(alpha, beta).unwrap();
            let rhs: Vec<f64> = (0..3 * n).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect();
            let (mut x1, mut x2) = (rhs.clone(), rhs.clone());
            band.solve(&mut x1, 3);
            sparse.solve(&mut x2, 3);
            for c in 0..3 {
                let (x, b) = (&x1[c * n..(c + 1) * n], &rhs[c * n..(c + 1) * n]);
                let e = rel_err(x, &x2[c * n..(c + 1) * n]);
                // Backward error |A x - b| / |b| of the banded solve.
                let (mut mx, mut kx) = (vec![0.0; n], vec![0.0; n]);
                sparse_mul(fe.mass(), x, &mut mx);
                sparse_mul(fe.stiffness(), x, &mut kx);
                let ax: Vec<f64> = (0..n).map(|i| alpha * mx[i] + beta * kx[i]).collect();
                let res = rel_err(&ax, b);
                assert!(res < 1e-12, "alpha {alpha} beta {beta} column {c}: residual {res:e}");
                // K alone is ill-conditioned (~1e8 at 20 elements): two backward-stable
                // solvers with different orderings differ by up to cond * eps there.
                let tol = if alpha == 0.0 { 1e-11 } else { 1e-12 };
                assert!(e < tol, "alpha {alpha} beta {beta} column {c}: rel diff {e:e}");
            }
        }
        // Right-hand sides with leading zeros (the forward pass skips them), as in the step.
        let band = BandedLdlt::new(&SymBand::lin_comb(1.0, &m, 2.5e-7, &k)).unwrap();
        let mut sparse = fe.factor_mk(1.0, 2.5e-7).unwrap();
        for first in [1, n / 2, n - 2] {
            let mut rhs = vec![0.0; n];
            rhs[first] = 1.0;
            rhs[first + 1] = -0.3;
            let mut x2 = rhs.clone();
            band.solve(&mut rhs, 1);
            sparse.solve(&mut x2, 1);
            assert!(rel_err(&rhs, &x2) < 1e-12, "first non-zero {first}");
        }
        // Groups of 4 plus a remainder of 1..3 columns equal column-by-column solves
        // (a different code path: single columns use the register kernel for b = 3, and
        // the leading-zero kernel otherwise).
        for ncols in [2, 4, 5, 6, 7, 9] {
            let rhs: Vec<f64> = (0..ncols * n).map(|i| ((i * 4021) % 97) as f64 - 48.0).collect();
            let mut grouped = rhs.clone();
            band.solve(&mut grouped, ncols);
            for c in 0..ncols {
                let mut single = rhs[c * n..(c + 1) * n].to_vec();
                band.solve(&mut single, 1);
                assert!(rel_err(&grouped[c * n..(c + 1) * n], &single) < 1e-14, "{ncols} columns, column {c}");
            }
        }
        let q: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let (mut y1, mut y2) = (vec![0.0; n], vec![0.0; n]);
        k.mul(&q, &mut y1);
        sparse_mul(fe.stiffness(), &q, &mut y2);
        assert!(rel_err(&y1, &y2) < 1e-14, "K q: {:e}", rel_err(&y1, &y2));
        let v: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        SymBand::mul2(&m, &v, &k, &q, &mut y1);
        let mut t = vec![0.0; n];
        sparse_mul(fe.mass(), &v, &mut t);
        y2.iter_mut().zip(&t).for_each(|(a, b)| *a += b);
        assert!(rel_err(&y1, &y2) < 1e-14);
    }
}

/// A matrix that is not positive definite (here `-M`) through `Structure::factor` gives
/// the same ConfigError as the sparse path: field `<prefix>.supports`.
#[test]
fn factor_failure_is_the_same_config_error() {
    let fe = FeBeam::new(&beams()[0], "bridge.beam").unwrap();
    match fe.factor(-1.0, 0.0, 0.0) {
        Err(vbikit_core::CoreError::Config { field, .. }) => assert_eq!(field, "bridge.beam.supports"),
        Err(e) => panic!("unexpected error {e:?}"),
        Ok(_) => panic!("-M must not factor"),
    }
}
