//! A car body on its secondary suspension: bounce z and pitch θ (nose up positive) of a rigid
//! body carried by two bogies, each through one vertical spring and damper (the secondary
//! suspension of that bogie: both air springs together).
//!
//! The bogies follow the track (the primary suspension is taken as rigid): bogie 1 (front) at
//! +a and bogie 2 (rear) at −a from the body's centre move with the mean rail height under
//! their two wheelsets ([`super::TrackProfile::bogie_m`]). The pantographs stand on the roof at
//! positions xₖ along the car (+ forward) and press it down with their roof forces Rₖ.
//! In displacements from the static state on a level track under the static roof forces R⁰ₖ:
//!
//! ```text
//! m z̈ = Σⱼ [k (wⱼ − z ∓ aθ) + c (ẇⱼ − ż ∓ aθ̇)] − Σₖ (Rₖ − R⁰ₖ)
//! I θ̈ = a [k (w₁ − z − aθ) + c (…)] − a [k (w₂ − z + aθ) + c (…)] − Σₖ xₖ (Rₖ − R⁰ₖ)
//! ```
//!
//! so the undamped bounce and pitch frequencies are √(2k/m)/2π and √(2ka²/I)/2π.
//!
//! Time stepping is exact for bogie displacements linear in time over a step (the track
//! sampled at the step's ends) and roof forces held over it: the augmented system
//! (state, bogie displacement, bogie velocity, roof forces) is integrated by its matrix
//! exponential, computed once per step size.
//!
//! The roof's displacement is reported from the body's position at the start (its static
//! state on the track under it then, under the static roof forces): the pantographs' working
//! heights are set for the roof where it is when the run starts.
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

use super::track::TrackProfile;
use crate::pantograph::RoofMotion;

/// Most pantographs one car carries.
pub const MAX_MOUNTS: usize = 4;

/// The car body's data. Defaults: our choice for a typical high-speed passenger car (a body of
/// about 25 m, bogie centres 19 m apart), not taken from one vehicle: 32 t, pitch inertia
/// 1.97·10⁶ kg·m², per bogie 0.6 MN/m and 20 kN·s/m — bounce 0.97 Hz (ζ 0.10), pitch 1.18 Hz
/// (ζ 0.12) — wheelbase 2.5 m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CarBodySpec {
    pub mass_kg: f64,
    /// about the lateral axis through the centre of mass
    pub pitch_inertia_kg_m2: f64,
    /// distance between the two bogie centres, 2a
    pub bogie_spacing_m: f64,
    /// secondary suspension of one bogie (both air springs)
    pub secondary_stiffness_n_per_m: f64,
    /// secondary suspension of one bogie (both dampers)
    pub secondary_damping_n_s_per_m: f64,
    /// distance between a bogie's two wheelsets
    pub wheelbase_m: f64,
}

impl Default for CarBodySpec {
    fn default() -> Self {
        CarBodySpec {
            mass_kg: 32_000.0,
            pitch_inertia_kg_m2: 1.97e6,
            bogie_spacing_m: 19.0,
            secondary_stiffness_n_per_m: 0.6e6,
            secondary_damping_n_s_per_m: 20.0e3,
            wheelbase_m: 2.5,
        }
    }
}

impl CarBodySpec {
    /// Checks every field; the error names it.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |n: &str, v: f64| if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("car body `{n}` must be a positive number, got {v}")) };
        let nonneg = |n: &str, v: f64| if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(format!("car body `{n}` must be ≥ 0 and finite, got {v}")) };
        pos("mass_kg", self.mass_kg)?;
        pos("pitch_inertia_kg_m2", self.pitch_inertia_kg_m2)?;
        pos("bogie_spacing_m", self.bogie_spacing_m)?;
        pos("secondary_stiffness_n_per_m", self.secondary_stiffness_n_per_m)?;
        nonneg("secondary_damping_n_s_per_m", self.secondary_damping_n_s_per_m)?;
        nonneg("wheelbase_m", self.wheelbase_m)?;
        Ok(())
    }

    /// Undamped bounce and pitch frequencies, √(2k/m)/2π and √(2ka²/I)/2π, Hz.
    pub fn natural_frequencies_hz(&self) -> (f64, f64) {
        let a = 0.5 * self.bogie_spacing_m;
        let k = self.secondary_stiffness_n_per_m;
        let tau = 2.0 * std::f64::consts::PI;
        ((2.0 * k / self.mass_kg).sqrt() / tau, (2.0 * k * a * a / self.pitch_inertia_kg_m2).sqrt() / tau)
    }

    /// Damping ratios of bounce and pitch, c/√(2km) and c a²/√(2ka²I).
    pub fn damping_ratios(&self) -> (f64, f64) {
        let a = 0.5 * self.bogie_spacing_m;
        let (k, c) = (self.secondary_stiffness_n_per_m, self.secondary_damping_n_s_per_m);
        (c / (2.0 * k * self.mass_kg).sqrt(), c * a * a / (2.0 * k * a * a * self.pitch_inertia_kg_m2).sqrt())
    }
}

#[derive(Clone, Debug)]
struct Discrete {
    dt_bits: u64,
    /// 4×4 transition, row-major
    phi: [f64; 16],
    /// 4×2: bogie displacements at the step's start
    gam_w: [f64; 8],
    /// 4×2: bogie velocities over the step
    gam_v: [f64; 8],
    /// 4×mounts: roof-force deviations, row-major
    gam_f: Vec<f64>,
}

/// One car body in time.
#[derive(Clone, Debug)]
pub struct CarBody {
    spec: CarBodySpec,
    track: Arc<TrackProfile>,
    /// pantograph positions along the car, + forward, m
    mounts: Vec<f64>,
    /// static roof force of each pantograph, N (down)
    static_roof_n: Vec<f64>,
    /// roof displacement at each mount in the start state, m
    datum_m: Vec<f64>,
    /// position of the body's centre along the line, m
    position_m: f64,
    /// z, θ, ż, θ̇
    x: [f64; 4],
    /// bogie displacements (front, rear) at the current position
    w: [f64; 2],
    cache: Option<Discrete>,
}

impl CarBody {
    /// The body at `position_m` (its centre), at rest in its static state on the track there,
    /// pantographs at `mounts_m` (along the car, + forward) pressing with `static_roof_n`.
    pub fn new(spec: CarBodySpec, track: Arc<TrackProfile>, position_m: f64, mounts_m: &[f64], static_roof_n: &[f64]) -> Result<Self, String> {
        spec.validate()?;
        if mounts_m.is_empty() || mounts_m.len() > MAX_MOUNTS || mounts_m.len() != static_roof_n.len() {
            return Err(format!("a car carries 1 to {MAX_MOUNTS} pantographs, each with a static roof force; got {} positions and {} forces", mounts_m.len(), static_roof_n.len()));
        }
        if let Some(x) = mounts_m.iter().chain(static_roof_n).chain([&position_m]).find(|v| !v.is_finite()) {
            return Err(format!("car body: {x} is not a finite number"));
        }
        let a = 0.5 * spec.bogie_spacing_m;
        let w = [track.bogie_m(position_m + a, spec.wheelbase_m), track.bogie_m(position_m - a, spec.wheelbase_m)];
        // Static state on the track: K q = K_b w with K = diag(2k, 2ka²): z = (w1+w2)/2, θ = (w1−w2)/2a.
        let (z, th) = (0.5 * (w[0] + w[1]), 0.5 * (w[0] - w[1]) / a);
        let datum_m = mounts_m.iter().map(|&xk| z + xk * th).collect();
        Ok(CarBody {
            spec,
            track,
            mounts: mounts_m.to_vec(),
            static_roof_n: static_roof_n.to_vec(),
            datum_m,
            position_m,
            x: [z, th, 0.0, 0.0],
            w,
            cache: None,
        })
    }

    pub fn spec(&self) -> &CarBodySpec {
        &self.spec
    }
    pub fn position_m(&self) -> f64 {
        self.position_m
    }
    /// Bounce z (m, up) and pitch θ (rad, nose up) from the level-track static state.
    pub fn bounce_pitch(&self) -> (f64, f64) {
        (self.x[0], self.x[1])
    }
    /// Bogie displacements (front, rear) under the body now, m.
    pub fn bogies_m(&self) -> [f64; 2] {
        self.w
    }

    /// Roof motion under pantograph `k`, from the start state.
    pub fn roof(&self, k: usize) -> RoofMotion {
        let xk = self.mounts[k];
        RoofMotion { displacement_m: self.x[0] + xk * self.x[1] - self.datum_m[k], velocity_m_s: self.x[2] + xk * self.x[3] }
    }

    /// A (4×4), B_w and B_v (4×2), B_f (4×mounts) of ẋ = A x + B_w w + B_v ẇ + B_f (R − R⁰).
    fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let s = &self.spec;
        let a = 0.5 * s.bogie_spacing_m;
        let (k, c) = (s.secondary_stiffness_n_per_m, s.secondary_damping_n_s_per_m);
        let minv = [1.0 / s.mass_kg, 1.0 / s.pitch_inertia_kg_m2];
        let mut am = DMatrix::zeros(4, 4);
        am[(0, 2)] = 1.0;
        am[(1, 3)] = 1.0;
        am[(2, 0)] = -2.0 * k * minv[0];
        am[(2, 2)] = -2.0 * c * minv[0];
        am[(3, 1)] = -2.0 * k * a * a * minv[1];
        am[(3, 3)] = -2.0 * c * a * a * minv[1];
        let mut bw = DMatrix::zeros(4, 2);
        let mut bv = DMatrix::zeros(4, 2);
        for (j, sign) in [(0, 1.0), (1, -1.0)] {
            bw[(2, j)] = k * minv[0];
            bw[(3, j)] = sign * a * k * minv[1];
            bv[(2, j)] = c * minv[0];
            bv[(3, j)] = sign * a * c * minv[1];
        }
        let n = self.mounts.len();
        let mut bf = DMatrix::zeros(4, n);
        for (j, &xk) in self.mounts.iter().enumerate() {
            bf[(2, j)] = -minv[0];
            bf[(3, j)] = -xk * minv[1];
        }
        (am, bw, bv, bf)
    }

    fn discretize(&self, dt: f64) -> Discrete {
        let (am, bw, bv, bf) = self.matrices();
        let n = self.mounts.len();
        // states (x 4, w 2, r 2, F n): ẋ = A x + B_w w + B_v r + B_f F, ẇ = r, ṙ = 0, Ḟ = 0
        let na = 8 + n;
        let mut aug = DMatrix::zeros(na, na);
        aug.view_mut((0, 0), (4, 4)).copy_from(&am);
        aug.view_mut((0, 4), (4, 2)).copy_from(&bw);
        aug.view_mut((0, 6), (4, 2)).copy_from(&bv);
        aug.view_mut((0, 8), (4, n)).copy_from(&bf);
        aug[(4, 6)] = 1.0;
        aug[(5, 7)] = 1.0;
        let e = (aug * dt).exp();
        let mut d = Discrete { dt_bits: dt.to_bits(), phi: [0.0; 16], gam_w: [0.0; 8], gam_v: [0.0; 8], gam_f: vec![0.0; 4 * n] };
        for i in 0..4 {
            for j in 0..4 {
                d.phi[i * 4 + j] = e[(i, j)];
            }
            for j in 0..2 {
                d.gam_w[i * 2 + j] = e[(i, 4 + j)];
                d.gam_v[i * 2 + j] = e[(i, 6 + j)];
            }
            for j in 0..n {
                d.gam_f[i * n + j] = e[(i, 8 + j)];
            }
        }
        d
    }

    /// Eigenvalues of the continuous system (bounce pair, pitch pair), as (σ, ω) rad/s: the
    /// free motion e^{σt}·cos ωt.
    pub fn continuous_eigenvalues(&self) -> Vec<(f64, f64)> {
        let (am, ..) = self.matrices();
        let ev = am.complex_eigenvalues();
        let mut v: Vec<(f64, f64)> = ev.iter().filter(|c| c.im >= 0.0).map(|c| (c.re, c.im)).collect();
        v.sort_by(|a, b| a.1.total_cmp(&b.1));
        v
    }

    /// Advance by dt at `speed_m_s` (held over the step) with the pantographs' roof forces
    /// (N, down, held over the step).
    pub fn step(&mut self, dt: f64, speed_m_s: f64, roof_force_n: &[f64]) {
        if !(dt > 0.0) {
            return;
        }
        if self.cache.as_ref().map(|c| c.dt_bits) != Some(dt.to_bits()) {
            self.cache = Some(self.discretize(dt));
        }
        let d = self.cache.as_ref().unwrap();
        self.position_m += speed_m_s * dt;
        let a = 0.5 * self.spec.bogie_spacing_m;
        let wb = self.spec.wheelbase_m;
        let w1 = [self.track.bogie_m(self.position_m + a, wb), self.track.bogie_m(self.position_m - a, wb)];
        let r = [(w1[0] - self.w[0]) / dt, (w1[1] - self.w[1]) / dt];
        let n = self.mounts.len();
        let df: Vec<f64> = (0..n).map(|k| roof_force_n.get(k).copied().unwrap_or(self.static_roof_n[k]) - self.static_roof_n[k]).collect();
        let mut x1 = [0.0; 4];
        for (i, xi) in x1.iter_mut().enumerate() {
            let mut acc = 0.0;
            for j in 0..4 {
                acc += d.phi[i * 4 + j] * self.x[j];
            }
            for j in 0..2 {
                acc += d.gam_w[i * 2 + j] * self.w[j] + d.gam_v[i * 2 + j] * r[j];
            }
            for (j, f) in df.iter().enumerate() {
                acc += d.gam_f[i * n + j] * f;
            }
            *xi = acc;
        }
        self.x = x1;
        self.w = w1;
    }

    /// position, z, θ, ż, θ̇, bogie displacements (2), then per mount its datum and static roof force.
    pub fn state(&self) -> Vec<f64> {
        let mut s = vec![self.position_m];
        s.extend(self.x);
        s.extend(self.w);
        s.extend(&self.datum_m);
        s.extend(&self.static_roof_n);
        s
    }

    pub fn restore(&mut self, s: &[f64]) -> Result<(), String> {
        let n = self.mounts.len();
        if s.len() != 7 + 2 * n {
            return Err(format!("car body state has {} values, needs {}", s.len(), 7 + 2 * n));
        }
        if s.iter().any(|v| !v.is_finite()) {
            return Err("car body state holds a value that is not finite".into());
        }
        self.position_m = s[0];
        self.x.copy_from_slice(&s[1..5]);
        self.w.copy_from_slice(&s[5..7]);
        self.datum_m.copy_from_slice(&s[7..7 + n]);
        self.static_roof_n.copy_from_slice(&s[7 + n..]);
        Ok(())
    }
}
