//! Tests of `linalg/lanes.rs` (split from it for its length): the kernels against their
//! written-out four-lane definitions, and the register forms against each other.

use super::*;

/// The four-lane sum of the module doc, written out: lane `k % 4`, `(s0 + s2) + (s1 + s3)`.
fn lane_dot(r: &[f64], x: &[f64]) -> f64 {
    let mut l = [0.0f64; 4];
    for k in 0..x.len() {
        l[k % 4] += r[k] * x[k];
    }
    (l[0] + l[2]) + (l[1] + l[3])
}

fn v(n: usize, s: f64) -> Vec<f64> {
    // Decades apart, so a change of order shows in the bits.
    (0..n).map(|k| ((k as f64 + 1.0) * s).sin() * 10f64.powi(-((k % 7) as i32))).collect()
}

/// The kernels against the plain four-lane sums they stand for, bit for bit, every `n mod 4`.
#[test]
fn kernels_equal_their_scalar_definitions() {
    for n in 0..13usize {
        let (x, y, z) = (v(n, 0.7), v(n, 1.3), v(n, 2.1));
        let rows = [v(n, 0.3), v(n, 0.5), v(n, 1.1), v(n, 1.7)];
        let r = [&rows[0][..], &rows[1][..], &rows[2][..], &rows[3][..]];
        let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&dots4(r, &x)), bits(&r.map(|r| lane_dot(r, &x))));
        assert_eq!(dot(&rows[0], &x).to_bits(), lane_dot(&rows[0], &x).to_bits());
        let xa: Vec<f64> = x.iter().map(|v| v.abs()).collect();
        assert_eq!(abs_weighted_sum(&rows[2], &x).to_bits(), lane_dot(&rows[2], &xa).to_bits());
        assert_eq!(bits(&dot3(&rows[1], &x, &y, &z)), bits(&[lane_dot(&rows[1], &x), lane_dot(&rows[1], &y), lane_dot(&rows[1], &z)]));
        let mut out = z.clone();
        add_combination4(&mut out, [0.2, -1.5, 3.0, 0.7], r);
        let want: Vec<f64> = (0..n).map(|k| z[k] + (0.2 * r[0][k] + -1.5 * r[1][k] + 3.0 * r[2][k] + 0.7 * r[3][k])).collect();
        assert_eq!(out, want);
        let (mut qp, mut vp, mut x0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        newmark_predict((&x, &y, &z), (1e-3, 2.5e-7, 5e-4), (&rows[0], &rows[1]), (&mut qp, &mut vp, &mut x0));
        for k in 0..n {
            // `Newmark::predict` at gamma = 1/2, beta = 1/4, dt = 1e-3.
            let (p, w) = (x[k] + 1e-3 * y[k] + 2.5e-7 * z[k], y[k] + 5e-4 * z[k]);
            assert_eq!((qp[k], vp[k], x0[k]), (p, w, rows[0][k] * p + rows[1][k] * w));
        }
        // The fused pass against the separate kernels it stands for.
        let k = StepCoefficients { kb: 2.5e-7, kg: 5e-4, dt: 1e-3, cq: 2.5e-7, cv: 5e-4 };
        let (c0, c1) = ([0.2, -1.5, 3.0, 0.7], [1.1, 0.0, -0.4, 2.2]);
        let r2 = [&rows[3][..], &rows[1][..], &rows[0][..], &rows[2][..]];
        let (d, al, be) = (v(n, 0.9), v(n, 1.9), v(n, 0.4));
        let mut fb = vec![0.0; n];
        add_combination4(&mut fb, c0, r);
        add_combination4(&mut fb, c1, r2);
        let a: Vec<f64> = (0..n).map(|i| x[i] - d[i] * fb[i]).collect();
        let q: Vec<f64> = (0..n).map(|i| y[i] + k.kb * a[i]).collect();
        let qd: Vec<f64> = (0..n).map(|i| z[i] + k.kg * a[i]).collect();
        let (mut qp2, mut vp2, mut x02) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        newmark_predict((&q, &qd, &a), (k.dt, k.cq, k.cv), (&al, &be), (&mut qp2, &mut vp2, &mut x02));
        let want = ([dots4(r, &x02), dots4(r2, &x02)], dot(&a, &a));
        let (mut sq, mut sqd, mut sqdd) = (vec![9.0; n], vec![9.0; n], vec![9.0; n]);
        let (mut pq, mut pv, mut px) = (y.clone(), z.clone(), x.clone());
        let got = correct_predict([r, r2], [c0, c1], k, (&d, &al, &be), (&mut sq, &mut sqd, &mut sqdd), (&mut pq, &mut pv, &mut px));
        assert_eq!(got, want);
        assert_eq!((sq, sqd, sqdd), (q, qd, a));
        assert_eq!((pq, pv, px), (qp2, vp2, x02));
    }
}

/// The register forms against each other, bit for bit: the scalar lanes and SSE2 always,
/// AVX where the CPU has it (so a result does not depend on the CPU).
#[test]
fn every_form_gives_the_same_bits() {
    type Run = fn(&[Vec<f64>]) -> Vec<u64>;
    fn run<V: Quad>(s: &[Vec<f64>]) -> Vec<u64> {
        let n = s[0].len();
        let (r, x, y, c) = (&s[0][..], &s[1][..], &s[2][..], &s[3][..]);
        // SAFETY: every slice holds `n` entries; `V` is a form the CPU has (the callers').
        let mut out: Vec<f64> = unsafe { sums_with::<V, 3>([(r, x), (r, y), (c, x)], n) }.to_vec();
        out.push(unsafe { abs_sum_with::<V>(c, y, n) });
        let k = StepCoefficients { kb: 2.5e-7, kg: 5e-4, dt: 1e-3, cq: 2.5e-7, cv: 5e-4 };
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut qp, mut vp, mut x0) = (x.to_vec(), y.to_vec(), c.to_vec());
        let rows = [[r, x, y, c], [c, r, y, x]];
        let got = unsafe {
            correct_predict_with::<V, 2>(
                &rows,
                &[[0.3, -1.0, 2.0, 0.5], [1.5, 0.25, -0.75, 4.0]],
                k,
                (&s[4], &s[5], &s[6]),
                (&mut q, &mut qd, &mut qdd),
                (&mut qp, &mut vp, &mut x0),
            )
        };
        // The same pass on one buffer of the six vectors (the spectral carrier's form, out of
        // line for AVX): the same bits.
        let mut buf: Vec<f64> = [vec![0.0; 3 * n], x.to_vec(), y.to_vec(), c.to_vec()].concat();
        let rp = rows.map(|r| r.map(|s| s.as_ptr()));
        let coef = [s[4].as_ptr(), s[5].as_ptr(), s[6].as_ptr()];
        let c2 = [[0.3, -1.0, 2.0, 0.5], [1.5, 0.25, -0.75, 4.0]];
        // SAFETY: `buf` holds six `n`-entry vectors, the rows and coefficients `n` each.
        let got2 = unsafe { correct_predict_buffer::<V, 2>(&rp, &c2, &k, &coef, buf.as_mut_ptr(), n) };
        assert_eq!(got2, got);
        assert_eq!(buf, [&q[..], &qd, &qdd, &qp, &vp, &x0].concat());
        out.extend(got.0.iter().flatten());
        out.push(got.1);
        out.extend(q.iter().chain(&qd).chain(&qdd).chain(&qp).chain(&vp).chain(&x0));
        out.iter().map(|x| x.to_bits()).collect()
    }
    let forms: Vec<(&str, Run)> = {
        let mut f: Vec<(&str, Run)> = vec![("scalar", run::<Scalar>)];
        #[cfg(target_arch = "x86_64")]
        {
            f.push(("sse2", run::<Sse2>));
            if std::arch::is_x86_feature_detected!("avx") {
                #[target_feature(enable = "avx")]
                fn run_avx(s: &[Vec<f64>]) -> Vec<u64> {
                    run::<Avx>(s)
                }
                // SAFETY: AVX is present (checked).
                f.push(("avx", |s| unsafe { run_avx(s) }));
            }
        }
        f
    };
    for n in 0..45usize {
        let s: Vec<Vec<f64>> = [0.3, 0.7, 1.3, 2.1, 0.9, -1.9, 0.4].iter().map(|&a| v(n, a)).collect();
        let want = run::<Scalar>(&s);
        for (name, f) in &forms {
            assert_eq!(f(&s), want, "{name}, n = {n}");
        }
    }
}

/// `Quad::transpose` in every form: lane `r` of result `k` is lane `k` of input `r`, exactly.
#[test]
fn transpose_moves_lanes_exactly() {
    fn run<V: Quad>() -> Vec<u64> {
        let m: Vec<f64> = (0..16).map(|k| (k as f64 + 0.5).sin() * 10f64.powi(k % 5)).collect();
        // SAFETY: each load reads four of the 16 entries; `V` a form the CPU has (the callers').
        let t = unsafe { V::transpose([0, 4, 8, 12].map(|r| V::load_at(m[r..].as_ptr()))) };
        for (k, row) in t.iter().enumerate() {
            let l = unsafe { row.lanes() };
            for r in 0..4 {
                assert_eq!(l[r].to_bits(), m[4 * r + k].to_bits());
            }
        }
        t.iter().flat_map(|v| unsafe { v.lanes() }).map(f64::to_bits).collect()
    }
    let want = run::<Scalar>();
    #[cfg(target_arch = "x86_64")]
    {
        assert_eq!(run::<Sse2>(), want);
        if std::arch::is_x86_feature_detected!("avx") {
            #[target_feature(enable = "avx")]
            fn run_avx() -> Vec<u64> {
                run::<Avx>()
            }
            // SAFETY: AVX is present (checked).
            assert_eq!(unsafe { run_avx() }, want);
        }
    }
}
