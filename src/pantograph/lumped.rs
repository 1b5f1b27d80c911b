//! Lumped mass–spring–damper pantographs (EN 50318:2002 two-mass, benchmark and DSA380
//! three-mass): a chain of masses, head first, each on a spring and damper to the mass below,
//! the last one to the roof.
//!
//! The static uplift F0 acts on the lowest mass and the contact force F on the head; in
//! displacements y from the static working position (F = F0, roof at rest at 0) the equations
//! are linear, M ÿ + C ẏ + K y = (F0 − F) e_head + roof terms, with gravity absorbed in the
//! static preloads. One strip, at offset 0.
//!
//! Integration: exact for inputs held constant over the step (zero-order hold): the state
//! transition exp(A·dt) and input matrix are computed once per time step size (matrix
//! exponential of the augmented system) and cached.
//!
//! A change of the drive force from the built F0 ([`Pantograph::set_uplift_n`]) acts on the
//! lowest mass, where the drive acts; the roof carries the weight, the static part of the drive
//! force and the roof spring's and damper's deviation ([`Pantograph::roof_force_n`]).
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use super::{Pantograph, RoofMotion};

/// One mass of the chain with the spring and damper that connect it to the next mass down
/// (or, for the last one, to the roof).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LumpedStage {
    pub mass_kg: f64,
    pub stiffness_n_per_m: f64,
    #[serde(default)]
    pub damping_n_s_per_m: f64,
}

#[derive(Clone, Debug)]
struct Discrete {
    dt_bits: u64,
    /// state transition, n×n row-major (n = 2·masses)
    phi: Vec<f64>,
    /// input matrix, n×3 row-major, inputs (roof displacement, roof velocity, F0 − F)
    gam: Vec<f64>,
    /// input column of a change of the drive force on the lowest mass, n
    gam_drive: Vec<f64>,
}

/// A lumped pantograph; state (y_1..y_n, ẏ_1..ẏ_n), head first.
#[derive(Clone, Debug)]
pub struct LumpedPantograph {
    name: String,
    stages: Vec<LumpedStage>,
    uplift_n: f64,
    /// drive force on the lowest mass now (static + aerodynamic part), N
    drive_n: f64,
    /// its aerodynamic part, N
    aero_n: f64,
    x: Vec<f64>,
    roof: RoofMotion,
    cache: Option<Discrete>,
    scratch: Vec<f64>,
}

impl LumpedPantograph {
    pub fn new(name: &str, stages: Vec<LumpedStage>, uplift_n: f64) -> Self {
        let n = 2 * stages.len();
        LumpedPantograph {
            name: name.to_string(),
            stages,
            uplift_n,
            drive_n: uplift_n,
            aero_n: 0.0,
            x: vec![0.0; n],
            roof: RoofMotion::default(),
            cache: None,
            scratch: vec![0.0; n],
        }
    }

    pub fn stages(&self) -> &[LumpedStage] {
        &self.stages
    }

    /// Mass, damping and stiffness matrices of the chain (head first).
    pub fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let m = self.stages.len();
        let mut mm = DMatrix::zeros(m, m);
        let mut cc = DMatrix::zeros(m, m);
        let mut kk = DMatrix::zeros(m, m);
        for (i, s) in self.stages.iter().enumerate() {
            mm[(i, i)] = s.mass_kg;
            // spring i between mass i and mass i+1 (or the roof)
            kk[(i, i)] += s.stiffness_n_per_m;
            cc[(i, i)] += s.damping_n_s_per_m;
            if i + 1 < m {
                kk[(i + 1, i + 1)] += s.stiffness_n_per_m;
                kk[(i, i + 1)] -= s.stiffness_n_per_m;
                kk[(i + 1, i)] -= s.stiffness_n_per_m;
                cc[(i + 1, i + 1)] += s.damping_n_s_per_m;
                cc[(i, i + 1)] -= s.damping_n_s_per_m;
                cc[(i + 1, i)] -= s.damping_n_s_per_m;
            }
        }
        (mm, cc, kk)
    }

    /// Undamped natural frequencies, Hz, ascending.
    pub fn natural_frequencies_hz(&self) -> Vec<f64> {
        let (mm, _, kk) = self.matrices();
        let m = mm.nrows();
        let mut s = DMatrix::zeros(m, m);
        for i in 0..m {
            for j in 0..m {
                s[(i, j)] = kk[(i, j)] / (mm[(i, i)] * mm[(j, j)]).sqrt();
            }
        }
        let mut w: Vec<f64> = s
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .map(|l| l.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }

    fn discretize(&self, dt: f64) -> Discrete {
        let m = self.stages.len();
        let n = 2 * m;
        let (mm, cc, kk) = self.matrices();
        // augmented [[A, B], [0, 0]] · dt, state (y, ẏ), inputs (z_roof, v_roof, F0 − F)
        let na = n + 3;
        let mut aug = DMatrix::zeros(na, na);
        for i in 0..m {
            aug[(i, m + i)] = 1.0;
            let mi = mm[(i, i)];
            for j in 0..m {
                aug[(m + i, j)] = -kk[(i, j)] / mi;
                aug[(m + i, m + j)] = -cc[(i, j)] / mi;
            }
        }
        let last = self.stages[m - 1];
        aug[(n - 1, n)] = last.stiffness_n_per_m / mm[(m - 1, m - 1)];
        aug[(n - 1, n + 1)] = last.damping_n_s_per_m / mm[(m - 1, m - 1)];
        aug[(m, n + 2)] = 1.0 / mm[(0, 0)];
        let e = (&aug * dt).exp();
        let mut phi = vec![0.0; n * n];
        let mut gam = vec![0.0; n * 3];
        for i in 0..n {
            for j in 0..n {
                phi[i * n + j] = e[(i, j)];
            }
            for j in 0..3 {
                gam[i * 3 + j] = e[(i, n + j)];
            }
        }
        // The drive column on its own augmented system (so that phi and gam keep their bits).
        let mut aug_d = DMatrix::zeros(n + 1, n + 1);
        aug_d.view_mut((0, 0), (n, n)).copy_from(&aug.view((0, 0), (n, n)));
        aug_d[(n - 1, n)] = 1.0 / mm[(m - 1, m - 1)];
        let ed = (aug_d * dt).exp();
        let gam_drive = (0..n).map(|i| ed[(i, n)]).collect();
        Discrete { dt_bits: dt.to_bits(), phi, gam, gam_drive }
    }
}

impl Pantograph for LumpedPantograph {
    fn name(&self) -> &str {
        &self.name
    }
    fn strip_count(&self) -> usize {
        1
    }
    fn strip_offset_m(&self, _i: usize) -> f64 {
        0.0
    }
    fn strip_displacement_m(&self, _i: usize) -> f64 {
        self.x[0]
    }
    fn strip_velocity_m_s(&self, _i: usize) -> f64 {
        self.x[self.stages.len()]
    }
    fn static_uplift_n(&self) -> f64 {
        self.uplift_n
    }
    /// The head's contact force is the sum of the slice (normally one value).
    fn step(&mut self, dt_s: f64, roof: RoofMotion, contact_force_n: &[f64]) {
        if !(dt_s > 0.0) {
            self.roof = roof;
            return;
        }
        if self.cache.as_ref().map(|c| c.dt_bits) != Some(dt_s.to_bits()) {
            self.cache = Some(self.discretize(dt_s));
        }
        let d = self.cache.as_ref().unwrap();
        let f: f64 = contact_force_n.iter().sum();
        let u = [roof.displacement_m, roof.velocity_m_s, self.uplift_n - f];
        let drive = self.drive_n - self.uplift_n;
        let n = self.x.len();
        for i in 0..n {
            let mut acc = 0.0;
            for j in 0..n {
                acc += d.phi[i * n + j] * self.x[j];
            }
            for j in 0..3 {
                acc += d.gam[i * 3 + j] * u[j];
            }
            if drive != 0.0 {
                acc += d.gam_drive[i] * drive;
            }
            self.scratch[i] = acc;
        }
        std::mem::swap(&mut self.x, &mut self.scratch);
        self.roof = roof;
    }
    fn set_uplift_n(&mut self, static_n: f64, aerodynamic_n: f64) {
        self.drive_n = static_n + aerodynamic_n;
        self.aero_n = aerodynamic_n;
    }
    fn uplift_n(&self) -> (f64, f64) {
        (self.drive_n - self.aero_n, self.aero_n)
    }
    fn weight_n(&self) -> f64 {
        self.stages.iter().map(|s| s.mass_kg).sum::<f64>() * super::torque::GRAVITY_M_S2
    }
    /// Weight, the static part of the drive force, and the deviation of the roof spring and
    /// damper from their static state (the lowest mass's displacement y is absolute).
    fn roof_force_n(&self) -> f64 {
        let m = self.stages.len();
        let last = self.stages[m - 1];
        let (y, v) = (self.x[m - 1], self.x[2 * m - 1]);
        self.weight_n() + (self.drive_n - self.aero_n)
            + last.stiffness_n_per_m * (self.roof.displacement_m - y)
            + last.damping_n_s_per_m * (self.roof.velocity_m_s - v)
    }
    /// (y, ẏ), the roof motion of the last step, the drive force and its aerodynamic part.
    fn state(&self) -> Vec<f64> {
        let mut s = self.x.clone();
        s.extend([self.roof.displacement_m, self.roof.velocity_m_s, self.drive_n, self.aero_n]);
        s
    }
    fn restore(&mut self, state: &[f64]) -> Result<(), String> {
        let n = self.x.len();
        if state.len() != n + 4 {
            return Err(format!("{} state has {} values, got {}", self.name, n + 4, state.len()));
        }
        if state.iter().any(|v| !v.is_finite()) {
            return Err(format!("{} state has a non-finite value", self.name));
        }
        self.x.copy_from_slice(&state[..n]);
        self.roof = RoofMotion { displacement_m: state[n], velocity_m_s: state[n + 1] };
        self.drive_n = state[n + 2];
        self.aero_n = state[n + 3];
        Ok(())
    }
    fn clone_box(&self) -> Box<dyn Pantograph> {
        Box::new(self.clone())
    }
}
