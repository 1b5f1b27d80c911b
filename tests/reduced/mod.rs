//! What the tests of the two reductions of the finite elements (fe-modal, fe-components) share:
//! the stitched line at their element length, and their statics held against the FE's.
#![allow(dead_code)]

use contactline::catenary::{fe_modal, CatenaryModel, CatenarySpec, FeModel, PointForce, WireId};
use std::sync::Arc;

/// The stitched line of data/ at the reductions' element length.
pub fn stitched() -> CatenarySpec {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/highspeed-stitched-c350-like.json");
    let mut s = CatenarySpec::from_json_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    s.discretization.fe_element_length_m = fe_modal::ELEMENT_LENGTH_M;
    s
}

/// The settled uplift of `model` under a force at a support and at `offsets_m` past it (the
/// support `support` of the line's interior ones), 150 N and 400 N with tension-only droppers
/// and 400 N with linear ones, within 10⁻⁶ of the FE's static response to the same force.
pub fn assert_statics_are_the_fe_statics(model: Arc<dyn CatenaryModel>, spec: &CatenarySpec, support: usize, offsets_m: &[f64]) {
    let fe = FeModel::new(spec).unwrap();
    let s = model.layout().interior_supports().nth(support).unwrap().x_m;
    for x in std::iter::once(s).chain(offsets_m.iter().map(|o| s + o)) {
        for (force, tension_only) in [(150.0, true), (400.0, true), (400.0, false)] {
            let f = [PointForce { x_m: x, force_n: force }];
            let mut st = model.clone().start();
            st.set_tension_only(tension_only);
            st.settle(&f, 0.0);
            let a = st.height_m(x) - model.static_height_m(x);
            let b = fe.mesh.eval(&fe.static_response(&f, tension_only).q, WireId::Contact, x);
            assert!((a - b).abs() <= 1e-6 * b.abs(), "{:?}, x = {x} m, {force} N, tension only {tension_only}: uplift {a} m, FE {b} m", model.formulation());
        }
    }
}
