//! Statics on fine meshes against the closed forms: the static deflection goes through the
//! strain-form factor (`K = R^T R` from the element strains), not the assembled K, whose
//! rounding cost 4e-3 of the midspan deflection at 5000 elements and 0.14 at 20 000.

use vbikit_core::structure::beam::{BeamSpec, Support, SupportKind};
use vbikit_core::structure::fe::FeBeam;
use vbikit_core::structure::static_response;

const L: f64 = 100.0;
const EI: f64 = 156e9;

/// Midspan deflection under a midspan load `p` [N] (downward): simply supported
/// `p L^3 / (48 EI)`, clamped at both ends `p L^3 / (192 EI)` (Roark).
fn midspan(spec: &BeamSpec, n_el: usize, p: f64) -> f64 {
    let fe = FeBeam::new(spec, "bridge.beam").unwrap();
    let q = static_response(&fe, &[(L / 2.0, -p)]).unwrap();
    fe.nodal_displacements(&q)[n_el / 2]
}

#[test]
fn midspan_deflection_is_exact_to_1e_8_up_to_50000_elements() {
    let p = 1e5;
    for n_el in [1000, 5000, 20_000, 50_000] {
        let ss = BeamSpec::uniform_spans(&[L], n_el, EI, 3000.0);
        let exact = -p * L.powi(3) / (48.0 * EI);
        let w = midspan(&ss, n_el, p);
        assert!(((w - exact) / exact).abs() < 1e-8, "{n_el} elements, simply supported: {w} vs {exact}");
        let mut clamped = ss.clone();
        clamped.supports = vec![Support { node: 0, kind: SupportKind::Fixed }, Support { node: n_el, kind: SupportKind::Fixed }];
        let exact = -p * L.powi(3) / (192.0 * EI);
        let w = midspan(&clamped, n_el, p);
        assert!(((w - exact) / exact).abs() < 1e-8, "{n_el} elements, clamped: {w} vs {exact}");
    }
}
