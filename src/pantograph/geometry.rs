//! Geometry of the paper's main frame (§4.2, eq. 30; Figs. 4, 6, 12).
//!
//! Plane x1 (along track) – y1 (up), origin at the link's base hinge O1. Bodies:
//! - link (body 1, length L1) from O1 at absolute angle θ1 to O2;
//! - upper frame (body 2, length L2) from O2 at θ2 to O3, which carries the supporting rack;
//!   O5 is fixed on the upper frame at distance L5 from O2, at angle θ5 to L2;
//! - lower frame (body 4, length L4) from its base hinge O4 = (La, Lb) at θ4 to O5.
//!
//! The loop O1–O2–O5–O4 is a four-bar with one degree of freedom; H3 = y(O3) selects the
//! working position. Angles are measured counter-clockwise from x1.
use crate::math;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

use super::{positive, Error};

/// θ10 of the paper's reference frame, deg; when eq. (30) has several roots on the admissible
/// branch, the one nearest to this is taken (all 49 cases of Table 4 have at most one).
pub const REFERENCE_THETA10_DEG: f64 = 141.87;

/// One of the seven size parameters of Table 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FrameParameter {
    L1,
    L2,
    L4,
    L5,
    Theta5,
    La,
    Lb,
}

impl FrameParameter {
    /// The seven parameters in the column order of Table 4.
    pub const ALL: [FrameParameter; 7] = [
        FrameParameter::L1,
        FrameParameter::L2,
        FrameParameter::L4,
        FrameParameter::L5,
        FrameParameter::Theta5,
        FrameParameter::La,
        FrameParameter::Lb,
    ];

    pub fn name(self) -> &'static str {
        match self {
            FrameParameter::L1 => "L1",
            FrameParameter::L2 => "L2",
            FrameParameter::L4 => "L4",
            FrameParameter::L5 => "L5",
            FrameParameter::Theta5 => "theta5",
            FrameParameter::La => "La",
            FrameParameter::Lb => "Lb",
        }
    }
}

impl fmt::Display for FrameParameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for FrameParameter {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        FrameParameter::ALL
            .into_iter()
            .find(|p| p.name() == s || (s.eq_ignore_ascii_case(p.name())))
            .or(if s == "θ5" { Some(FrameParameter::Theta5) } else { None })
            .ok_or_else(|| format!("unknown frame parameter `{s}` (expected one of L1, L2, L4, L5, theta5, La, Lb)"))
    }
}

/// The seven size parameters of Table 3 plus the design height H3 (§4.1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrameParameters {
    /// L1, length of the link O1–O2
    pub l1_m: f64,
    /// L2, length of the upper frame O2–O3
    pub l2_m: f64,
    /// L4, length of the lower frame O4–O5
    pub l4_m: f64,
    /// L5, distance O2–O5 on the upper frame
    pub l5_m: f64,
    /// θ5, angle between O2–O5 and L2
    pub theta5_deg: f64,
    /// La, x1 offset of O4 from O1
    pub la_m: f64,
    /// Lb, y1 offset of O4 from O1
    pub lb_m: f64,
    /// H3, height of O3 above O1 at the working position
    pub h3_m: f64,
}

impl Default for FrameParameters {
    fn default() -> Self {
        Self::reference()
    }
}

impl FrameParameters {
    /// Table 3 reference values with H3 = 1.6 m.
    pub fn reference() -> Self {
        FrameParameters {
            l1_m: 1.18,
            l2_m: 2.21,
            l4_m: 1.6,
            l5_m: 0.29,
            theta5_deg: 12.83,
            la_m: 0.72,
            lb_m: 0.15,
            h3_m: 1.6,
        }
    }

    pub fn get(&self, p: FrameParameter) -> f64 {
        match p {
            FrameParameter::L1 => self.l1_m,
            FrameParameter::L2 => self.l2_m,
            FrameParameter::L4 => self.l4_m,
            FrameParameter::L5 => self.l5_m,
            FrameParameter::Theta5 => self.theta5_deg,
            FrameParameter::La => self.la_m,
            FrameParameter::Lb => self.lb_m,
        }
    }

    fn get_mut(&mut self, p: FrameParameter) -> &mut f64 {
        match p {
            FrameParameter::L1 => &mut self.l1_m,
            FrameParameter::L2 => &mut self.l2_m,
            FrameParameter::L4 => &mut self.l4_m,
            FrameParameter::L5 => &mut self.l5_m,
            FrameParameter::Theta5 => &mut self.theta5_deg,
            FrameParameter::La => &mut self.la_m,
            FrameParameter::Lb => &mut self.lb_m,
        }
    }

    /// These parameters with one of them scaled by (1 + ratio), as in Table 4 (ratio −0.15 … 0.15).
    /// A ratio that is not finite or ≤ −1 (a size that would vanish or change sign) is an error.
    pub fn with_varied(&self, parameter: FrameParameter, ratio: f64) -> Result<Self, Error> {
        if !ratio.is_finite() || ratio <= -1.0 {
            return Err(Error::invalid(
                "ratio",
                ratio,
                &format!("{parameter} × (1 + ratio) must keep its sign; the ratio must be finite and > −1"),
            ));
        }
        let mut p = *self;
        *p.get_mut(parameter) *= 1.0 + ratio;
        p.validate()?;
        Ok(p)
    }

    /// Lengths L1, L2, L4, L5 and H3 must be positive; La, Lb, θ5 finite (O4 may lie anywhere)
    /// and |θ5| < 180°.
    pub fn validate(&self) -> Result<(), Error> {
        positive("l1_m", self.l1_m)?;
        positive("l2_m", self.l2_m)?;
        positive("l4_m", self.l4_m)?;
        positive("l5_m", self.l5_m)?;
        positive("h3_m", self.h3_m)?;
        for (f, v) in [("la_m", self.la_m), ("lb_m", self.lb_m)] {
            if !v.is_finite() {
                return Err(Error::invalid(f, v, "must be a finite number"));
            }
        }
        if !(self.theta5_deg.is_finite() && self.theta5_deg.abs() < 180.0) {
            return Err(Error::invalid("theta5_deg", self.theta5_deg, "must be finite and within (−180°, 180°)"));
        }
        Ok(())
    }

    /// Upper-frame angle θ20 from the height condition (third line of eq. 30) for a given θ10, on
    /// the branch whose upper frame points forward (|θ20| ≤ 90°); `None` when H3 is out of reach.
    fn theta20_for(&self, theta10: f64) -> Option<f64> {
        let s = (self.h3_m - self.l1_m * math::sin(theta10)) / self.l2_m;
        if s.abs() <= 1.0 {
            Some(math::asin(s))
        } else {
            None
        }
    }

    /// |O4O5| − L4 for a given θ10 with θ20 from the height condition: zero where the first two
    /// lines of eq. (30) hold.
    fn closure_gap(&self, theta10: f64) -> Option<f64> {
        let t2 = self.theta20_for(theta10)?;
        let t5 = self.theta5_deg.to_radians();
        let x5 = self.l1_m * math::cos(theta10) + self.l5_m * math::cos(t5 + t2);
        let y5 = self.l1_m * math::sin(theta10) + self.l5_m * math::sin(t5 + t2);
        Some(math::hypot(x5 - self.la_m, y5 - self.lb_m) - self.l4_m)
    }

    /// Eq. (30): the working position (θ10, θ20, θ40) with y(O3) = H3, on the branch
    /// 0 < θ10 < 180° (link above its base hinge) with the upper frame pointing forward.
    ///
    /// Eq. (30) is reduced to one equation in θ10: the third line gives θ20(θ10), then the
    /// first two lines say that O5, reached through the link and the upper frame, lies at
    /// distance L4 from O4, and θ40 is the direction O4 → O5. The root is bracketed on a fine
    /// grid of θ10 and refined by bisection to machine precision.
    pub fn solve_geometry(&self) -> Result<FrameGeometry, Infeasible> {
        if let Err(e) = self.validate() {
            return Err(Infeasible { reason: e.to_string() });
        }
        const N: usize = 3600;
        let mut roots: Vec<f64> = Vec::new();
        let (mut gmin, mut gmax) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut prev: Option<(f64, f64)> = None;
        for i in 1..N {
            let t = PI * i as f64 / N as f64;
            match self.closure_gap(t) {
                Some(g) => {
                    gmin = gmin.min(g);
                    gmax = gmax.max(g);
                    if let Some((tp, gp)) = prev {
                        if g == 0.0 {
                            roots.push(t);
                        } else if gp * g < 0.0 {
                            roots.push(self.bisect(tp, gp, t));
                        }
                    }
                    prev = Some((t, g));
                }
                None => prev = None,
            }
        }
        if roots.is_empty() {
            let reason = if gmin.is_infinite() {
                format!(
                    "H3 = {} m cannot be reached: |H3 − L1·sin θ10| > L2 for every 0 < θ10 < 180°",
                    self.h3_m
                )
            } else if gmax < 0.0 {
                format!(
                    "the lower frame is too long: L4 = {:.4} m exceeds the largest O4–O5 distance {:.4} m \
                     reachable with y(O3) = H3 on the branch 0 < θ10 < 180°",
                    self.l4_m,
                    self.l4_m + gmax
                )
            } else if gmin > 0.0 {
                format!(
                    "the lower frame is too short: L4 = {:.4} m is below the smallest O4–O5 distance {:.4} m \
                     reachable with y(O3) = H3 on the branch 0 < θ10 < 180°",
                    self.l4_m,
                    self.l4_m + gmin
                )
            } else {
                "eq. (30) has no root on the branch 0 < θ10 < 180° (the loop O1–O2–O5–O4 cannot close at height H3)"
                    .to_string()
            };
            return Err(Infeasible { reason });
        }
        let hint = REFERENCE_THETA10_DEG.to_radians();
        let theta10 = roots
            .into_iter()
            .min_by(|a, b| (a - hint).abs().total_cmp(&(b - hint).abs()))
            .unwrap();
        let theta20 = self.theta20_for(theta10).unwrap();
        let t5 = self.theta5_deg.to_radians();
        let x5 = self.l1_m * math::cos(theta10) + self.l5_m * math::cos(t5 + theta20);
        let y5 = self.l1_m * math::sin(theta10) + self.l5_m * math::sin(t5 + theta20);
        let theta40 = math::atan2(y5 - self.lb_m, x5 - self.la_m);
        Ok(FrameGeometry { params: *self, theta10_rad: theta10, theta20_rad: theta20, theta40_rad: theta40 })
    }

    fn bisect(&self, mut a: f64, ga: f64, mut b: f64) -> f64 {
        let sa = ga.signum();
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            match self.closure_gap(m) {
                Some(g) if g == 0.0 => return m,
                Some(g) if g.signum() == sa => a = m,
                _ => b = m,
            }
        }
        0.5 * (a + b)
    }
}

/// Why a frame has no working position on the admissible branch of eq. (30).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{reason}")]
pub struct Infeasible {
    pub reason: String,
}

/// Absolute angles of the three bars, rad, counter-clockwise from x1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameAngles {
    pub theta1_rad: f64,
    pub theta2_rad: f64,
    pub theta4_rad: f64,
}

/// Hinge positions in the base frame (x1 along track, y1 up, origin O1), m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FrameJoints {
    pub o1: [f64; 2],
    pub o2: [f64; 2],
    pub o3: [f64; 2],
    pub o4: [f64; 2],
    pub o5: [f64; 2],
}

/// A solved working position: the parameters and the initial angles θ10, θ20, θ40 of eq. (30).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameGeometry {
    pub params: FrameParameters,
    pub theta10_rad: f64,
    pub theta20_rad: f64,
    pub theta40_rad: f64,
}

impl FrameGeometry {
    pub fn theta10_deg(&self) -> f64 {
        self.theta10_rad.to_degrees()
    }
    pub fn theta20_deg(&self) -> f64 {
        self.theta20_rad.to_degrees()
    }
    pub fn theta40_deg(&self) -> f64 {
        self.theta40_rad.to_degrees()
    }

    /// The working-position angles.
    pub fn initial_angles(&self) -> FrameAngles {
        FrameAngles { theta1_rad: self.theta10_rad, theta2_rad: self.theta20_rad, theta4_rad: self.theta40_rad }
    }

    /// Hinges at the working position (for plotting Fig. 14).
    pub fn joints(&self) -> FrameJoints {
        self.joints_at(&self.initial_angles())
    }

    /// Hinges for given bar angles; O5 is taken on the upper frame (it coincides with the lower
    /// frame's end when the loop is closed).
    pub fn joints_at(&self, a: &FrameAngles) -> FrameJoints {
        let p = &self.params;
        let o2 = [p.l1_m * math::cos(a.theta1_rad), p.l1_m * math::sin(a.theta1_rad)];
        let o3 = [o2[0] + p.l2_m * math::cos(a.theta2_rad), o2[1] + p.l2_m * math::sin(a.theta2_rad)];
        let t25 = a.theta2_rad + p.theta5_deg.to_radians();
        let o5 = [o2[0] + p.l5_m * math::cos(t25), o2[1] + p.l5_m * math::sin(t25)];
        FrameJoints { o1: [0.0, 0.0], o2, o3, o4: [p.la_m, p.lb_m], o5 }
    }

    /// Residual of the first two lines of eq. (30) (the loop closure at O5), m.
    pub fn closure_residual(&self, a: &FrameAngles) -> [f64; 2] {
        let p = &self.params;
        let j = self.joints_at(a);
        [
            j.o5[0] - p.la_m - p.l4_m * math::cos(a.theta4_rad),
            j.o5[1] - p.lb_m - p.l4_m * math::sin(a.theta4_rad),
        ]
    }

    /// The mechanism moved along its one degree of freedom: the closed loop with the lower frame
    /// at angle θ4 (O3 free to leave H3), on the assembly branch of the working position.
    /// `None` when the loop cannot close there.
    pub fn assemble_at_theta4(&self, theta4: f64) -> Option<FrameAngles> {
        let p = &self.params;
        let (x5, y5) = (p.la_m + p.l4_m * math::cos(theta4), p.lb_m + p.l4_m * math::sin(theta4));
        let d = math::hypot(x5, y5);
        // O2 on the circle of radius L1 about O1 and at distance L5 from O5
        let a = (p.l1_m * p.l1_m - p.l5_m * p.l5_m + d * d) / (2.0 * d);
        let h2 = p.l1_m * p.l1_m - a * a;
        if !(h2 >= 0.0) {
            return None;
        }
        let h = h2.sqrt();
        let (ux, uy) = (x5 / d, y5 / d);
        // branch: same side of O1→O5 as the working position
        let j0 = self.joints();
        let side0 = (j0.o5[0] * j0.o2[1] - j0.o5[1] * j0.o2[0]).signum();
        // cross(O5, O2) for O2 = a·u + s·h·n with n = (−uy, ux): = s·h·d
        let s = side0;
        let o2 = [a * ux - s * h * uy, a * uy + s * h * ux];
        let theta1 = math::atan2(o2[1], o2[0]);
        let phi = math::atan2(y5 - o2[1], x5 - o2[0]);
        let theta2 = phi - p.theta5_deg.to_radians();
        Some(FrameAngles { theta1_rad: theta1, theta2_rad: theta2, theta4_rad: theta4 })
    }
}
