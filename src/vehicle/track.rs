//! Vertical track irregularity: the height of the rails along the line, up positive, m.
//!
//! Two sources:
//! - **built in** ([`TrackProfile::builtin`]): a deterministic sum of sines with wavelengths
//!   from 3 m to 120 m (48 of them, spaced evenly in log λ), amplitudes after the shape of the
//!   German high-speed ("low disturbance") vertical-level spectrum
//!   S(Ω) ∝ Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)), Ω_r = 0.0206 rad/m, Ω_c = 0.8246 rad/m, scaled
//!   so that the profile's standard deviation is the given one (1 mm by default, a good
//!   high-speed line's vertical level), phases from the golden-ratio sequence (no random seed:
//!   the same profile in every run, process and master);
//! - **a CSV file** ([`TrackProfile::from_csv_str`]): two columns `x_m,z_m` (a header line is
//!   allowed), positions ascending, linear between the points and constant beyond the ends.
//!
//! A bogie does not see the rail at one point: it follows the mean of its two wheelsets
//! ([`TrackProfile::bogie_m`]), a geometric filter of the short wavelengths.

use crate::math;

/// Shortest and longest wavelength of the built-in profile, m.
pub const BUILTIN_WAVELENGTHS_M: [f64; 2] = [3.0, 120.0];
/// Number of sines of the built-in profile.
pub const BUILTIN_COMPONENTS: usize = 48;
/// Default standard deviation of the built-in profile, m.
pub const DEFAULT_STD_M: f64 = 1.0e-3;
/// Largest standard deviation of the built-in irregularity, m (0.1 m, far beyond real track, a
/// few mm; at 1e6 m the pantograph's state overflowed).
pub const MAX_STD_M: f64 = 0.1;

/// A vertical track profile z(x), m.
#[derive(Clone, Debug, PartialEq)]
pub enum TrackProfile {
    /// A level track.
    Flat,
    /// Σ aᵢ sin(Ωᵢ x + φᵢ): (Ωᵢ rad/m, aᵢ m, φᵢ rad).
    Sines(Vec<(f64, f64, f64)>),
    /// Points (x_m, z_m), x ascending; linear between them.
    Points(Vec<(f64, f64)>),
}

impl TrackProfile {
    /// The built-in deterministic profile with standard deviation `std_m` (0: a level track).
    pub fn builtin(std_m: f64) -> Result<Self, String> {
        if !(std_m.is_finite() && (0.0..=MAX_STD_M).contains(&std_m)) {
            return Err(format!("the irregularity's standard deviation must be between 0 and {MAX_STD_M} m, got {}", crate::limits::short(std_m)));
        }
        if std_m == 0.0 {
            return Ok(TrackProfile::Flat);
        }
        let (omega_r, omega_c) = (0.0206, 0.8246);
        let [l0, l1] = BUILTIN_WAVELENGTHS_M;
        let n = BUILTIN_COMPONENTS;
        // Wavenumbers evenly spaced in log, each standing for a band of relative width r.
        let r = math::ln(l1 / l0) / (n - 1) as f64;
        let golden = 0.618_033_988_749_894_9;
        let mut comps: Vec<(f64, f64, f64)> = (0..n)
            .map(|i| {
                let lambda = l0 * math::exp(r * i as f64);
                let om = 2.0 * std::f64::consts::PI / lambda;
                let s = omega_c * omega_c / ((om * om + omega_r * omega_r) * (om * om + omega_c * omega_c));
                let band = om * r; // dΩ = Ω d(ln Ω)
                let phase = 2.0 * std::f64::consts::PI * (0.5 + golden * i as f64).fract();
                (om, (2.0 * s * band).sqrt(), phase)
            })
            .collect();
        let var: f64 = comps.iter().map(|c| 0.5 * c.1 * c.1).sum();
        let scale = std_m / var.sqrt();
        for c in &mut comps {
            c.1 *= scale;
        }
        Ok(TrackProfile::Sines(comps))
    }

    /// A profile from CSV text: `x_m,z_m` per line, x strictly ascending (a first line that is
    /// not two numbers is taken as the header).
    pub fn from_csv_str(text: &str) -> Result<Self, String> {
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line.split([',', ';', '\t']).map(str::trim).collect();
            let parsed = (cols.len() >= 2).then(|| (cols[0].parse::<f64>(), cols[1].parse::<f64>()));
            match parsed {
                Some((Ok(x), Ok(z))) if x.is_finite() && z.is_finite() => {
                    if let Some(&(xp, _)) = pts.last() {
                        if x <= xp {
                            return Err(format!("track irregularity line {}: x = {x} m does not increase (previous {xp} m)", i + 1));
                        }
                    }
                    pts.push((x, z));
                }
                _ if pts.is_empty() && i == 0 => continue, // header
                _ => return Err(format!("track irregularity line {}: expected two numbers x_m,z_m, got {line:?}", i + 1)),
            }
        }
        if pts.len() < 2 {
            return Err("track irregularity file needs at least two points x_m,z_m".into());
        }
        Ok(TrackProfile::Points(pts))
    }

    /// Rail height at x, m.
    pub fn height_m(&self, x_m: f64) -> f64 {
        match self {
            TrackProfile::Flat => 0.0,
            TrackProfile::Sines(c) => c.iter().map(|&(om, a, ph)| a * math::sin(om * x_m + ph)).sum(),
            TrackProfile::Points(p) => {
                if x_m <= p[0].0 {
                    return p[0].1;
                }
                let last = p[p.len() - 1];
                if x_m >= last.0 {
                    return last.1;
                }
                let j = p.partition_point(|q| q.0 <= x_m);
                let (a, b) = (p[j - 1], p[j]);
                a.1 + (b.1 - a.1) * (x_m - a.0) / (b.0 - a.0)
            }
        }
    }

    /// Vertical displacement of a bogie centred at x with wheelbase `wheelbase_m`: the mean of
    /// the rail heights under its two wheelsets, m.
    pub fn bogie_m(&self, x_m: f64, wheelbase_m: f64) -> f64 {
        if matches!(self, TrackProfile::Flat) {
            return 0.0;
        }
        let h = 0.5 * wheelbase_m;
        0.5 * (self.height_m(x_m + h) + self.height_m(x_m - h))
    }

    /// Standard deviation of the built-in profile (√Σaᵢ²/2), m; `None` for other profiles.
    pub fn nominal_std_m(&self) -> Option<f64> {
        match self {
            TrackProfile::Flat => Some(0.0),
            TrackProfile::Sines(c) => Some(c.iter().map(|x| 0.5 * x.1 * x.1).sum::<f64>().sqrt()),
            TrackProfile::Points(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_profile_has_the_requested_spread_and_no_seed() {
        let p = TrackProfile::builtin(1e-3).unwrap();
        assert!((p.nominal_std_m().unwrap() - 1e-3).abs() < 1e-15);
        assert_eq!(p, TrackProfile::builtin(1e-3).unwrap());
        // Sampled over a long stretch, the spread is the nominal one within a few per cent.
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|i| i as f64 * 0.05).collect();
        let z: Vec<f64> = xs.iter().map(|&x| p.height_m(x)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let std = (z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
        assert!((std - 1e-3).abs() < 0.1e-3, "std {std}");
        assert_eq!(TrackProfile::builtin(0.0).unwrap(), TrackProfile::Flat);
        assert!(TrackProfile::builtin(-1.0).is_err());
    }

    #[test]
    fn csv_profile_interpolates_and_refuses_bad_input() {
        let p = TrackProfile::from_csv_str("x_m,z_m\n0,0\n10,0.002\n20,-0.002\n").unwrap();
        assert_eq!(p.height_m(5.0), 0.001);
        assert_eq!(p.height_m(15.0), 0.0);
        assert_eq!(p.height_m(-3.0), 0.0);
        assert_eq!(p.height_m(30.0), -0.002);
        assert!((p.bogie_m(10.0, 2.0) - 0.0017).abs() < 1e-15); // (0.0016 + 0.0018) / 2
        assert!(TrackProfile::from_csv_str("0,0\n0,1\n").unwrap_err().contains("does not increase"));
        assert!(TrackProfile::from_csv_str("0,0\n1,abc\n").unwrap_err().contains("line 2"));
        assert!(TrackProfile::from_csv_str("x,z\n1,2\n").unwrap_err().contains("two points"));
    }
}
