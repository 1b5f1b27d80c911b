//! Masses, moments of inertia (eq. 31) and the raising torque for a static contact force
//! (§4.3, eqs. 32–35), with an independent check by virtual work.
//!
//! Sign of the raising torque: T > 0 turns the lower frame clockwise about O4 in the x1–y1 plane
//! (θ4 decreasing), which lifts the head of the paper's frame; Table 4 lists T in this sense.
use crate::math;
use serde::{Deserialize, Serialize};

use super::geometry::{FrameAngles, FrameGeometry};
use super::{positive, Error};

/// Standard gravity used by the paper, m/s².
pub const GRAVITY_M_S2: f64 = 9.81;
/// The paper's static contact force, N.
pub const PAPER_STATIC_FORCE_N: f64 = 70.0;

/// Masses of the main frame. The paper prints none; the default set (reference README §2)
/// reproduces all 46 feasible torques of Table 4 within 0.07 N·m under the paper's assumptions
/// (uniform bars, centres of mass at mid-length, strip and rack weight acting at O3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrameMasses {
    /// body 1, the link (L1)
    pub link_mass_kg: f64,
    /// body 2, the upper frame (L2)
    pub upper_frame_mass_kg: f64,
    /// body 3, the supporting rack (carried at O3)
    pub rack_mass_kg: f64,
    /// left collector strip (on its own spring and damper)
    pub left_strip_mass_kg: f64,
    /// right collector strip
    pub right_strip_mass_kg: f64,
    /// body 4, the lower frame (L4)
    pub lower_frame_mass_kg: f64,
}

impl Default for FrameMasses {
    fn default() -> Self {
        FrameMasses {
            link_mass_kg: 10.0,
            upper_frame_mass_kg: 12.632,
            rack_mass_kg: 6.269,
            left_strip_mass_kg: 3.5,
            right_strip_mass_kg: 3.5,
            lower_frame_mass_kg: 14.198,
        }
    }
}

impl FrameMasses {
    pub fn validate(&self) -> Result<(), Error> {
        positive("link_mass_kg", self.link_mass_kg)?;
        positive("upper_frame_mass_kg", self.upper_frame_mass_kg)?;
        positive("rack_mass_kg", self.rack_mass_kg)?;
        positive("left_strip_mass_kg", self.left_strip_mass_kg)?;
        positive("right_strip_mass_kg", self.right_strip_mass_kg)?;
        positive("lower_frame_mass_kg", self.lower_frame_mass_kg)?;
        Ok(())
    }

    /// Eq. (31): I_i = m_i L_i² / 12 about the centre of mass, uniform bars; returns
    /// (J1 link, J2 upper frame, J4 lower frame), kg·m².
    pub fn bar_inertias(&self, l1_m: f64, l2_m: f64, l4_m: f64) -> (f64, f64, f64) {
        (
            self.link_mass_kg * l1_m * l1_m / 12.0,
            self.upper_frame_mass_kg * l2_m * l2_m / 12.0,
            self.lower_frame_mass_kg * l4_m * l4_m / 12.0,
        )
    }

    /// Load carried at O3 besides the contact force: rack and both strips.
    pub fn head_mass_kg(&self) -> f64 {
        self.rack_mass_kg + self.left_strip_mass_kg + self.right_strip_mass_kg
    }
}

/// The static solution of eqs. (32)–(35): hinge forces (N, in the base frame) and torque.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StaticForces {
    /// T, clockwise on the lower frame at O4, N·m
    pub raising_torque_nm: f64,
    /// eq. (32): vertical load at O3 (static force + rack and strip weights), N
    pub load_at_o3_n: f64,
    /// force of the link on the upper frame at O2
    pub force_o2_n: [f64; 2],
    /// force of the lower frame on the upper frame at O5
    pub force_o5_n: [f64; 2],
    /// force of the base on the link at O1
    pub reaction_o1_n: [f64; 2],
}

fn cross(r: [f64; 2], f: [f64; 2]) -> f64 {
    r[0] * f[1] - r[1] * f[0]
}

impl FrameGeometry {
    /// The raising torque for `static_force_n` at the strips with the default masses and
    /// g = 9.81 m/s² (eqs. 32–35), N·m.
    pub fn raising_torque_nm(&self, static_force_n: f64) -> f64 {
        self.static_forces(&FrameMasses::default(), GRAVITY_M_S2, static_force_n).raising_torque_nm
    }

    /// Eqs. (32)–(35): free-body equilibrium of the upper frame, the link and the lower frame.
    pub fn static_forces(&self, m: &FrameMasses, g: f64, static_force_n: f64) -> StaticForces {
        let p = &self.params;
        let j = self.joints();
        // Eq. (32): F_O3 = F_static + m_L g + m_R g (+ the rack, whose weight also acts at O3).
        let f_o3 = static_force_n + m.head_mass_kg() * g;
        let w1 = m.link_mass_kg * g;
        let w2 = m.upper_frame_mass_kg * g;
        let w4 = m.lower_frame_mass_kg * g;
        let r3 = [j.o3[0] - j.o2[0], j.o3[1] - j.o2[1]];
        let r5 = [j.o5[0] - j.o2[0], j.o5[1] - j.o2[1]];
        // unknowns x = [F2x, F2y, F5x, F5y], forces on the upper frame at O2 and O5
        // Eq. (33): upper frame ΣFx = 0, ΣFy = 0, ΣM_O2 = 0 (weight at mid-length, F_O3 at O3).
        // Eq. (34): link ΣM_O1 = 0 (its ΣFx, ΣFy give the base reaction at O1).
        let a = nalgebra::Matrix4::new(
            1.0, 0.0, 1.0, 0.0, //
            0.0, 1.0, 0.0, 1.0, //
            0.0, 0.0, -r5[1], r5[0], //
            j.o2[1], -j.o2[0], 0.0, 0.0,
        );
        let b = nalgebra::Vector4::new(0.0, f_o3 + w2, (f_o3 + 0.5 * w2) * r3[0], 0.5 * w1 * j.o2[0]);
        let x = a.lu().solve(&b).expect("frame statics singular (degenerate geometry)");
        let f2 = [x[0], x[1]];
        let f5 = [x[2], x[3]];
        let r1 = [f2[0], f2[1] + w1];
        // Eq. (35): lower frame ΣM_O4 = 0 with the drive moment M (counter-clockwise), the force
        // of the upper frame −F5 at O5 and the weight at mid-length; T = −M.
        let r45 = [j.o5[0] - p.la_m, j.o5[1] - p.lb_m];
        let moment_ccw = cross(r45, f5) + 0.5 * w4 * r45[0];
        StaticForces {
            raising_torque_nm: -moment_ccw,
            load_at_o3_n: f_o3,
            force_o2_n: f2,
            force_o5_n: f5,
            reaction_o1_n: r1,
        }
    }

    /// Potential energy of gravity and of a constant downward force at O3 for given bar angles, J
    /// (relative to y = 0 at O1).
    pub fn potential_energy_j(&self, a: &FrameAngles, m: &FrameMasses, g: f64, static_force_n: f64) -> f64 {
        let p = &self.params;
        let j = self.joints_at(a);
        let y4_end = p.lb_m + p.l4_m * math::sin(a.theta4_rad);
        g * (m.link_mass_kg * 0.5 * j.o2[1]
            + m.upper_frame_mass_kg * 0.5 * (j.o2[1] + j.o3[1])
            + m.lower_frame_mass_kg * 0.5 * (p.lb_m + y4_end)
            + m.head_mass_kg() * j.o3[1])
            + static_force_n * j.o3[1]
    }

    /// The raising torque by virtual work: T = −dV/dθ4 along the mechanism's one degree of
    /// freedom (the lower-frame angle), V = gravity + static force at O3; the derivative by
    /// Richardson-extrapolated central differences on the exactly closed loop.
    pub fn raising_torque_virtual_work_nm(&self, m: &FrameMasses, g: f64, static_force_n: f64) -> f64 {
        let v = |t4: f64| {
            let a = self.assemble_at_theta4(t4).expect("mechanism cannot move from its working position");
            self.potential_energy_j(&a, m, g, static_force_n)
        };
        let t0 = self.theta40_rad;
        let d = |h: f64| (v(t0 + h) - v(t0 - h)) / (2.0 * h);
        let h = 2e-3;
        let dv = (4.0 * d(0.5 * h) - d(h)) / 3.0;
        -dv
    }
}
