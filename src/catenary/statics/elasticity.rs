//! Static elasticity: the uplift of the contact wire under an upward point force, droppers in
//! tension only — the quantity a catenary designer reads off first.
use crate::catenary::line::layout::Layout;
use crate::catenary::statics::network::Network;
use crate::catenary::statics::StaticState;

/// Uplift of the contact wire under `force_n` (up) at each x, m.
pub fn elasticity_m(layout: &Layout, statics: &StaticState, xs: &[f64], force_n: f64) -> Vec<f64> {
    let net = Network::new(layout, statics);
    xs.iter().map(|&x| net.uplift_m(layout, x, force_n)).collect()
}

/// Points every `step_m` across span `span` (1-based), both supports included.
pub fn span_points(layout: &Layout, span: usize, step_m: f64) -> Vec<f64> {
    let sp = &layout.spans[span - 1];
    let n = (sp.length_m / step_m).round() as usize;
    (0..=n).map(|i| sp.x_start_m + sp.length_m * i as f64 / n as f64).collect()
}
