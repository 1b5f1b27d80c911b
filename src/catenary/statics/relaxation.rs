//! The paper's static initialization (§3, Figs. 9–10): dynamic relaxation with large Rayleigh
//! α and β, first of the contact wire, then of the messenger.
//!
//! 1. Contact wire: held by very stiff springs at every dropper (at its pre-sag) and at every
//!    steady arm (at the support height), loaded by its weight and the point masses, released
//!    from rest and damped until it stops. The spring forces are the dropper and steady-arm forces.
//! 2. Messenger: loaded by its weight, its clamps and the dropper forces, held by stiff springs at
//!    the supports, relaxed the same way. The dropper lengths follow from the two wires' heights.
//!
//! This is a second, independent path to the static state of [`crate::catenary::statics::solve_static`]
//! (time integration of the modal equations instead of a direct solve); a test compares them.
use crate::catenary::modal::integrator::ModeStep;
use crate::catenary::statics::series::SineSeries;
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::modal::model::eigenmodes;
use crate::catenary::modal::ritz::WireBasis;
use crate::catenary::line::spec::GRAVITY_M_PER_S2;
use nalgebra::DVector;

/// Stiffness of the springs that hold the wires at their prescribed heights, N/m.
pub const PIN_STIFFNESS_N_PER_M: f64 = 1.0e9;

/// Result of the relaxation: dropper tensions and lengths, steps taken per stage.
#[derive(Clone, Debug)]
pub struct Relaxed {
    pub dropper_tension_n: Vec<f64>,
    pub dropper_length_m: Vec<f64>,
    pub steps: [usize; 2],
}

/// Relax one wire held by pins at `pins` (x, target height) under the generalized load `q` and
/// point loads; returns the wire heights at `probe` and the pin forces, and the steps taken.
fn relax_wire(layout: &Layout, w: WireId, pins: &[(f64, f64)], point_loads: &[(f64, f64)], probe: &[f64]) -> (Vec<f64>, Vec<f64>, usize) {
    let series = SineSeries::of(layout, w);
    let g = GRAVITY_M_PER_S2;
    // Full-series generalized load: weight, point weights and point loads (eq. 28/29).
    let mut q = crate::catenary::statics::series::weight_load(layout, w);
    let mut s = vec![0.0; series.terms];
    for &(x, f) in point_loads {
        series.sines_into(x, &mut s);
        for (qn, sn) in q.iter_mut().zip(&s) {
            *qn += f * sn;
        }
    }
    let pin_x: Vec<f64> = pins.iter().map(|p| p.0).collect();
    let mut attach = pin_x.clone();
    attach.extend(point_loads.iter().map(|p| p.0).filter(|x| !pin_x.contains(x)));
    let nc = ((2.0 * layout.length_m * 40.0 / (series.tension_n / series.rho_kg_per_m).sqrt()).ceil() as usize).min(series.terms);
    let basis = WireBasis::new(layout, w, nc, attach).with_load_tail(layout, &crate::catenary::statics::series::weight_load(layout, w));
    let (mut m, mut k) = basis.bare_matrices(layout);
    // Point masses (eqs. 19/23).
    let dx: Vec<f64> = layout.droppers.iter().map(|d| d.x_m).collect();
    let dv = basis.values(layout, &dx);
    for (i, d) in layout.droppers.iter().enumerate() {
        let r = dv.row(i).transpose();
        m.ger(layout.dropper_point_mass_kg(w, d), &r, &r, 1.0);
    }
    let sx: Vec<f64> = layout.interior_supports().map(|s| s.x_m).collect();
    let sv = basis.values(layout, &sx);
    for (i, sup) in layout.interior_supports().enumerate() {
        let r = sv.row(i).transpose();
        m.ger(layout.support_point_mass_at(w, sup), &r, &r, 1.0);
    }
    // Pins: stiff springs towards the target heights.
    let pv = basis.values(layout, &pin_x);
    let mut f = basis.project_load(&q);
    for (i, &(_, target)) in pins.iter().enumerate() {
        let r = pv.row(i).transpose();
        k.ger(PIN_STIFFNESS_N_PER_M, &r, &r, 1.0);
        f += &r * (PIN_STIFFNESS_N_PER_M * target);
    }
    let _ = g;
    let (omega, phi) = eigenmodes(&m, &k);
    let p = phi.transpose() * &f; // modal loads
    // Large damping: the lowest mode critically damped by α, the stiff ones relaxing with β.
    let alpha = 2.0 * omega[0];
    let beta = 1.0e-3;
    let dt = 0.01;
    let steps: Vec<ModeStep> = omega.iter().map(|&wk| ModeStep::new(wk, 0.5 * (alpha / wk + beta * wk), dt)).collect();
    let n = omega.len();
    let (mut eta, mut vel) = (vec![0.0; n], vec![0.0; n]);
    let mut taken = 0;
    for it in 0..100_000 {
        let mut change: f64 = 0.0;
        let mut size: f64 = 0.0;
        for i in 0..n {
            let (e, v) = steps[i].apply(eta[i], vel[i], p[i], p[i]);
            change = change.max((e - eta[i]).abs());
            size = size.max(e.abs());
            eta[i] = e;
            vel[i] = v;
        }
        taken = it + 1;
        if change <= 1e-15 * size {
            break;
        }
    }
    let coords = &phi * DVector::from_vec(eta);
    let heights_at = |xs: &[f64]| -> Vec<f64> { (basis.values(layout, xs) * &coords).iter().copied().collect() };
    let y_pins = heights_at(&pin_x);
    let pin_forces = pins.iter().zip(&y_pins).map(|(&(_, t), &y)| PIN_STIFFNESS_N_PER_M * (t - y)).collect();
    (heights_at(probe), pin_forces, taken)
}

/// The paper's two-stage dynamic relaxation.
pub fn relax(layout: &Layout) -> Relaxed {
    let dx: Vec<f64> = layout.droppers.iter().map(|d| d.x_m).collect();
    let nd = dx.len();
    let mut pins: Vec<(f64, f64)> = layout.droppers.iter().map(|d| (d.x_m, -d.presag_m)).collect();
    pins.extend(layout.interior_supports().map(|s| (s.x_m, 0.0)));
    let (yc, forces, s1) = relax_wire(layout, WireId::Contact, &pins, &[], &dx);
    let tension: Vec<f64> = forces[..nd].to_vec();
    let support_pins: Vec<(f64, f64)> = layout.interior_supports().map(|s| (s.x_m, 0.0)).collect();
    let loads: Vec<(f64, f64)> = dx.iter().zip(&tension).map(|(&x, &t)| (x, -t)).collect();
    let (ym, _, s2) = relax_wire(layout, WireId::Messenger, &support_pins, &loads, &dx);
    let h = layout.spec.encumbrance_m;
    let length = ym.iter().zip(&yc).map(|(m, c)| h + m - c).collect();
    Relaxed { dropper_tension_n: tension, dropper_length_m: length, steps: [s1, s2] }
}
