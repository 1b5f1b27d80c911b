//! Contact-wire geometry deviation: a vertical profile d(x) of the contact wire's running
//! surface about its design position, measured (a CSV of x and deviation, interpolated
//! linearly) or random (a Gaussian process with a given one-sided power spectral density, drawn
//! from an explicit seed).
//!
//! **What a deviation is here (the modelling choice).** The deviation is a *geometric offset of
//! the contact surface*: the strip meets the wire at its static-plus-dynamic height plus d(x),
//! i.e. the static height the contact sees is `static_height_m(x) + d(x)`, while the wire's
//! forces, dropper tensions and modes are those of the designed line. This is the consistent
//! choice for a profile of any wavelength: the design rule positions the droppers so that the
//! *designed* wire sits at its pre-sag, and a wire hanging differently because its droppers are
//! too long or too short has different dropper forces and a different static shape, which only
//! the catenary model itself can represent — that is the dropper-length tolerance of the Monte
//! Carlo ([`super::montecarlo`]), which changes the pre-sag targets and rebuilds the model. A
//! surface offset leaves the catenary unchanged, so one modal model serves every profile.
//!
//! **Random profiles.** d(x) = Σⱼ aⱼ cos(2π kⱼ x) + bⱼ sin(2π kⱼ x) over the spatial frequencies
//! kⱼ = j/P (P the line's length) inside the PSD's band, with aⱼ, bⱼ independent normal of
//! variance S(kⱼ)·Δk (Δk = 1/P): a stationary Gaussian process whose one-sided PSD is S and whose
//! variance is Σ S(kⱼ)Δk ≈ ∫S dk. The normals come from ChaCha8 (rand_chacha, a fixed,
//! documented stream) seeded with `seed` on stream `stream` (Box–Muller), so a seed gives the
//! same profile bit for bit on any machine and any number of threads; Monte Carlo sample i uses
//! stream i.
use crate::math;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use serde::{Deserialize, Serialize};

/// A deviation in a scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DeviationSpec {
    /// A measured profile: a CSV file with columns x (m from the first support) and deviation
    /// (m, up positive), or the points inline.
    Measured {
        #[serde(default, skip_serializing_if = "Option::is_none")]
        file: Option<String>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        points: Option<Vec<[f64; 2]>>,
    },
    /// A random profile with the one-sided PSD `psd`, drawn with `seed` (and `stream`).
    Psd {
        psd: Psd,
        seed: u64,
        #[serde(default)]
        stream: u64,
    },
}

/// Shortest wavelength a random deviation may hold, m. A 1 m wave passes a pantograph at
/// 300 km/h at 83 Hz, beyond the catenary's modal cut-off (60 Hz for the benchmark) and far beyond the
/// 20 Hz of the EN 50317 statistics; shorter waves are roughness of the wire the model does not
/// carry (and the synthesis grid, 16 samples per shortest wave, would grow without bound: a
/// 1e-9 m wave asked for 4.4 TB).
pub const MIN_WAVELENGTH_M: f64 = 1.0;
/// Longest wavelength a random deviation may hold, m: a kilometre-long wave is the line's design
/// geometry, not a deviation (and passes at 0.08 Hz at 300 km/h, below every dynamics here).
/// Waves longer than the line itself are not drawn (the frequencies are j/P, P the line's length).
pub const MAX_WAVELENGTH_M: f64 = 1000.0;
/// Range of the power law's exponent n of S ∝ k⁻ⁿ: measured contact-wire and track geometry
/// give 2–4; beyond 10 the spectrum is a single line at the longest wave (and at 1e300 it
/// underflowed to no power at all).
pub const MAX_EXPONENT: f64 = 10.0;
/// Largest RMS of a random deviation, m (0.1 m: far beyond real lines, a few mm to a few cm).
pub const MAX_RMS_M: f64 = 0.1;
/// Largest |deviation| of a measured profile, m.
pub const MAX_MEASURED_M: f64 = 0.3;
/// Most operations (frequencies × synthesis samples) one random profile may take: about two
/// seconds of synthesis.
pub const MAX_SYNTHESIS_WORK: f64 = 2.0e9;
/// Fewest run steps per shortest wavelength: the strips sample the deviation once per step, and
/// a wave sampled less than 4 times is aliased to a longer one.
pub const MIN_STEPS_PER_WAVELENGTH: f64 = 4.0;

/// The wavelength band [min, max] of a random deviation: 1 m ≤ min < max ≤ 1000 m
/// ([`MIN_WAVELENGTH_M`], [`MAX_WAVELENGTH_M`]). The error tells what is wrong, for the caller to
/// prefix with the key or flag.
pub fn check_wavelengths(min_m: f64, max_m: f64) -> Result<(), String> {
    use crate::limits::short;
    if !(min_m.is_finite() && max_m.is_finite() && min_m < max_m) {
        return Err(format!("{} m to {} m is not a band of finite, increasing wavelengths", short(min_m), short(max_m)));
    }
    if min_m < MIN_WAVELENGTH_M {
        return Err(format!("the shortest wavelength {} m is below {MIN_WAVELENGTH_M} m, roughness the model does not carry (a 1 m wave already passes at 83 Hz at 300 km/h)", short(min_m)));
    }
    if max_m > MAX_WAVELENGTH_M {
        return Err(format!("the longest wavelength {} m is beyond {MAX_WAVELENGTH_M} m, the line's design geometry rather than a deviation", short(max_m)));
    }
    Ok(())
}

/// The power law's exponent: 0 ≤ n ≤ [`MAX_EXPONENT`].
pub fn check_exponent(n: f64) -> Result<(), String> {
    if n.is_finite() && (0.0..=MAX_EXPONENT).contains(&n) {
        Ok(())
    } else {
        Err(format!("{} is outside 0 to {MAX_EXPONENT} (measured geometry gives 2 to 4)", crate::limits::short(n)))
    }
}

/// A one-sided PSD of the vertical deviation over spatial frequency k (cycles per metre).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "form", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Psd {
    /// S(k) given at increasing k, interpolated log-log between the points, zero outside,
    /// m²/(1/m).
    Table { spatial_frequency_per_m: Vec<f64>, psd_m2_per_cycle_per_m: Vec<f64> },
    /// S(k) ∝ k^−exponent on [1/wavelength_max, 1/wavelength_min], zero outside, scaled so that
    /// the profile's variance is rms_m².
    PowerLaw { rms_m: f64, wavelength_min_m: f64, wavelength_max_m: f64, exponent: f64 },
}

impl DeviationSpec {
    /// The checks that need the line and the run: a random deviation's 3σ within half the
    /// encumbrance (the offset surface stays well inside the system height, where the designed
    /// dropper geometry holds), and its shortest wave sampled by at least
    /// [`MIN_STEPS_PER_WAVELENGTH`] steps of `step_m` (the fastest speed × dt). Errors name the
    /// key (and the `contactline run` flag that sets it).
    pub fn check_for_run(&self, encumbrance_m: f64, step_m: f64) -> Result<(), String> {
        use crate::limits::{short, short4};
        if let DeviationSpec::Psd { psd: Psd::PowerLaw { rms_m, wavelength_min_m, .. }, .. } = self {
            if 3.0 * rms_m > 0.5 * encumbrance_m {
                return Err(format!(
                    "psd.rms_m (--deviation-rms-mm) {} m: three times the RMS must stay within half the catenary's encumbrance_m {} m (the deviation offsets the running surface inside the system height), i.e. at most {} m",
                    short(*rms_m),
                    short(encumbrance_m),
                    short4(encumbrance_m / 6.0)
                ));
            }
            if *wavelength_min_m < MIN_STEPS_PER_WAVELENGTH * step_m {
                return Err(format!(
                    "psd.wavelength_min_m (--deviation-wavelengths-m) {} m: the run's steps are {} m apart (speed × dt_s) and sample a wave less than {MIN_STEPS_PER_WAVELENGTH} times: use a shortest wavelength of at least {} m or a smaller dt_s",
                    short(*wavelength_min_m),
                    short4(step_m),
                    short4(MIN_STEPS_PER_WAVELENGTH * step_m)
                ));
            }
        }
        Ok(())
    }
}

impl Psd {
    /// The band [k_min, k_max] where S may be non-zero, 1/m.
    pub fn band_per_m(&self) -> (f64, f64) {
        match self {
            Psd::Table { spatial_frequency_per_m: k, .. } => (k[0], k[k.len() - 1]),
            Psd::PowerLaw { wavelength_min_m, wavelength_max_m, .. } => (1.0 / wavelength_max_m, 1.0 / wavelength_min_m),
        }
    }

    /// The unscaled shape at k (the table's value; the power law's k^−exponent in its band).
    fn shape(&self, k: f64) -> f64 {
        let (lo, hi) = self.band_per_m();
        if !(k >= lo && k <= hi) {
            return 0.0;
        }
        match self {
            Psd::PowerLaw { exponent, .. } => math::powf(k, -exponent),
            Psd::Table { spatial_frequency_per_m: ks, psd_m2_per_cycle_per_m: s } => {
                let i = ks.partition_point(|&v| v <= k).clamp(1, ks.len() - 1);
                let (k0, k1, s0, s1) = (ks[i - 1], ks[i], s[i - 1], s[i]);
                if s0 <= 0.0 || s1 <= 0.0 {
                    // a zero in the table: linear there
                    return s0 + (s1 - s0) * (k - k0) / (k1 - k0);
                }
                let t = math::ln(k / k0) / math::ln(k1 / k0);
                math::exp(math::ln(s0) + t * (math::ln(s1) - math::ln(s0)))
            }
        }
    }

    /// Check the description; errors name the key.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Psd::PowerLaw { rms_m, wavelength_min_m, wavelength_max_m, exponent } => {
                if !(rms_m.is_finite() && (0.0..=MAX_RMS_M).contains(rms_m)) {
                    return Err(format!("psd.rms_m must be between 0 and {MAX_RMS_M} m, got {}", crate::limits::short(*rms_m)));
                }
                check_wavelengths(*wavelength_min_m, *wavelength_max_m).map_err(|e| {
                    let key = if !(*wavelength_min_m >= MIN_WAVELENGTH_M) {
                        "psd.wavelength_min_m"
                    } else if !(*wavelength_max_m <= MAX_WAVELENGTH_M) {
                        "psd.wavelength_max_m"
                    } else {
                        "psd.wavelength_min_m, psd.wavelength_max_m"
                    };
                    format!("{key}: {e}")
                })?;
                check_exponent(*exponent).map_err(|e| format!("psd.exponent: {e}"))?;
            }
            Psd::Table { spatial_frequency_per_m: k, psd_m2_per_cycle_per_m: s } => {
                if k.len() < 2 || k.len() != s.len() {
                    return Err(format!("psd table needs at least two points and one PSD value per frequency ({} frequencies, {} values)", k.len(), s.len()));
                }
                for i in 0..k.len() {
                    if !(k[i].is_finite() && k[i] > 0.0 && (i == 0 || k[i] > k[i - 1])) {
                        return Err(format!("psd.spatial_frequency_per_m[{i}] = {} must be positive and increasing", k[i]));
                    }
                    if !(1.0 / MAX_WAVELENGTH_M..=1.0 / MIN_WAVELENGTH_M).contains(&k[i]) {
                        return Err(format!(
                            "psd.spatial_frequency_per_m[{i}] = {} 1/m is outside {} to {} 1/m (wavelengths {MIN_WAVELENGTH_M} to {MAX_WAVELENGTH_M} m)",
                            crate::limits::short(k[i]),
                            1.0 / MAX_WAVELENGTH_M,
                            1.0 / MIN_WAVELENGTH_M
                        ));
                    }
                    if !(s[i].is_finite() && s[i] >= 0.0) {
                        return Err(format!("psd.psd_m2_per_cycle_per_m[{i}] = {} must be zero or positive", s[i]));
                    }
                }
            }
        }
        Ok(())
    }
}

/// A deviation profile along the line: samples on a uniform grid from x = 0 (the first
/// support), linear in between, the end values held beyond the ends.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviationProfile {
    /// Sample positions: measured points, or the synthesis grid.
    pub x_m: Vec<f64>,
    pub d_m: Vec<f64>,
    /// Uniform spacing of `x_m` (random profiles), for O(1) look-up; None for measured points.
    uniform_dx: Option<f64>,
    /// What the profile is, for the report.
    pub info: DeviationInfo,
}

/// What the statistics report about the deviation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeviationInfo {
    /// "measured" or "psd".
    pub kind: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stream: Option<u64>,
    /// RMS of the profile over the statistics window, mm (set by the run).
    pub rms_mm: f64,
}

/// Largest synthesis grid spacing, m (and at least 16 samples per shortest wavelength).
pub const SYNTHESIS_DX_M: f64 = 0.05;

impl DeviationProfile {
    /// A measured profile from points (x from the first support, m; deviation, m).
    pub fn measured(points: &[[f64; 2]]) -> Result<Self, String> {
        if points.is_empty() {
            return Err("the deviation profile has no points".into());
        }
        for (i, p) in points.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite()) {
                return Err(format!("deviation point {i} ({}, {}) is not finite", p[0], p[1]));
            }
            if i > 0 && p[0] <= points[i - 1][0] {
                return Err(format!("deviation point {i}: x = {} m does not increase (previous {} m)", p[0], points[i - 1][0]));
            }
        }
        Ok(DeviationProfile {
            x_m: points.iter().map(|p| p[0]).collect(),
            d_m: points.iter().map(|p| p[1]).collect(),
            uniform_dx: None,
            info: DeviationInfo { kind: "measured", seed: None, stream: None, rms_mm: 0.0 },
        })
    }

    /// A measured profile from CSV text: two columns x_m, deviation_m; a header line and lines
    /// starting with '#' are skipped.
    pub fn from_csv(text: &str) -> Result<Self, String> {
        let mut pts = Vec::new();
        let mut first = true;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let header = std::mem::replace(&mut first, false);
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            let parsed: Option<[f64; 2]> = (cols.len() >= 2).then(|| Some([cols[0].parse().ok()?, cols[1].parse().ok()?])).flatten();
            match parsed {
                Some(p) => pts.push(p),
                None if header => continue, // the first line that is not a comment: a header
                None => return Err(format!("line {}: expected two numbers `x_m, deviation_m`, got `{line}`", n + 1)),
            }
        }
        Self::measured(&pts)
    }

    /// A random profile over [0, length_m] with the one-sided PSD `psd`, from `seed` on `stream`.
    pub fn random(psd: &Psd, seed: u64, stream: u64, length_m: f64) -> Result<Self, String> {
        psd.validate()?;
        if !(length_m.is_finite() && length_m > 0.0) {
            return Err(format!("line length {length_m} m"));
        }
        let (klo, khi) = psd.band_per_m();
        let dk = 1.0 / length_m;
        let j0 = ((klo / dk).ceil() as usize).max(1);
        let j1 = (khi / dk).floor() as usize;
        if j1 < j0 {
            return Err(format!("the PSD's band [{klo}, {khi}] 1/m holds no frequency of a {length_m} m line (its longest wavelength must be below the line's length)"));
        }
        // the work of the synthesis below (frequencies × samples), before anything is allocated
        let samples = (length_m / SYNTHESIS_DX_M.min(1.0 / (16.0 * khi))).ceil() + 1.0;
        let work = (j1 - j0 + 1) as f64 * samples;
        if work > MAX_SYNTHESIS_WORK {
            let min_wave = (MAX_SYNTHESIS_WORK / (samples * length_m)).recip();
            return Err(format!(
                "psd.wavelength_min_m: the band up to {} 1/m over a {} m line takes {} frequencies × {} samples = {} operations to draw, more than the limit of {MAX_SYNTHESIS_WORK:e}: raise the shortest wavelength to about {} m or more, or shorten the line",
                crate::limits::short(khi),
                crate::limits::short4(length_m),
                j1 - j0 + 1,
                samples,
                crate::limits::short4(work),
                crate::limits::short4(min_wave.max(1.0 / khi))
            ));
        }
        let ks: Vec<f64> = (j0..=j1).map(|j| j as f64 * dk).collect();
        let mut s: Vec<f64> = ks.iter().map(|&k| psd.shape(k)).collect();
        if let Psd::PowerLaw { rms_m, .. } = psd {
            let var: f64 = s.iter().sum::<f64>() * dk;
            if !(var.is_finite() && var > 0.0) {
                return Err(format!("psd: the power law has no finite power in its band (variance {var:e})"));
            }
            let scale = rms_m * rms_m / var;
            s.iter_mut().for_each(|v| *v *= scale);
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        let unit = |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64);
        let coeffs: Vec<(f64, f64)> = s
            .iter()
            .map(|&sj| {
                // Box–Muller: two independent standard normals from two uniforms in (0, 1)
                let (u1, u2) = (unit(&mut rng), unit(&mut rng));
                let r = (-2.0 * math::ln(u1)).sqrt();
                let (sn, cs) = math::sin_cos(std::f64::consts::TAU * u2);
                let sd = (sj * dk).sqrt();
                (sd * r * cs, sd * r * sn)
            })
            .collect();
        let dx = SYNTHESIS_DX_M.min(1.0 / (16.0 * khi));
        let n = (length_m / dx).ceil() as usize + 1;
        let dx = length_m / (n - 1) as f64;
        let x_m: Vec<f64> = (0..n).map(|i| i as f64 * dx).collect();
        let mut d_m = vec![0.0; n];
        // Σ a cos + b sin, each frequency's phasor rotated along the grid, recomputed exactly
        // every 64 samples (fixed order: the same bits every time).
        for (&k, &(a, b)) in ks.iter().zip(&coeffs) {
            let step = std::f64::consts::TAU * k * dx;
            let (rs, rc) = math::sin_cos(step);
            let (mut c, mut sn) = (1.0, 0.0);
            for (i, d) in d_m.iter_mut().enumerate() {
                if i % 64 == 0 {
                    (sn, c) = math::sin_cos(std::f64::consts::TAU * k * x_m[i]);
                }
                *d += a * c + b * sn;
                let c2 = c * rc - sn * rs;
                sn = sn * rc + c * rs;
                c = c2;
            }
        }
        Ok(DeviationProfile { x_m, d_m, uniform_dx: Some(dx), info: DeviationInfo { kind: "psd", seed: Some(seed), stream: Some(stream), rms_mm: 0.0 } })
    }

    /// The profile that a scenario's deviation describes, over a line of `length_m` (from the
    /// first support).
    pub fn from_spec(spec: &DeviationSpec, length_m: f64) -> Result<Self, String> {
        match spec {
            DeviationSpec::Measured { file: Some(f), points: None } => {
                let text = crate::limits::read_cli_input(std::path::Path::new(f), "deviation profile")?;
                Self::from_csv(&text).map_err(|e| format!("deviation profile {f}: {e}"))
            }
            DeviationSpec::Measured { file: None, points: Some(p) } => Self::measured(p),
            DeviationSpec::Measured { .. } => Err("contact_wire_deviation: a measured profile needs exactly one of `file` and `points`".into()),
            DeviationSpec::Psd { psd, seed, stream } => Self::random(psd, *seed, *stream, length_m).map_err(|e| format!("contact_wire_deviation: {e}")),
        }
    }

    /// A measured profile's largest |deviation| against [`MAX_MEASURED_M`] and half the
    /// catenary's encumbrance.
    pub fn check_peak(&self, encumbrance_m: f64) -> Result<(), String> {
        let (i, peak) = self.d_m.iter().enumerate().fold((0, 0.0f64), |b, (i, d)| if d.abs() > b.1 { (i, d.abs()) } else { b });
        let limit = MAX_MEASURED_M.min(0.5 * encumbrance_m);
        if self.info.kind == "measured" && peak > limit {
            return Err(format!(
                "deviation point {i} (x = {} m): |deviation| {} m is beyond {} m (at most {MAX_MEASURED_M} m, and half the catenary's encumbrance_m {} m: the offset running surface must stay inside the system height)",
                crate::limits::short(self.x_m[i]),
                crate::limits::short(peak),
                crate::limits::short(limit),
                crate::limits::short(encumbrance_m)
            ));
        }
        Ok(())
    }

    /// Deviation at x (from the first support), m.
    pub fn at(&self, x_m: f64) -> f64 {
        let (xs, ds) = (&self.x_m, &self.d_m);
        let n = xs.len();
        if n == 1 || x_m <= xs[0] {
            return ds[0];
        }
        if x_m >= xs[n - 1] {
            return ds[n - 1];
        }
        let i = match self.uniform_dx {
            Some(dx) => (((x_m - xs[0]) / dx) as usize).min(n - 2),
            None => xs.partition_point(|&v| v <= x_m) - 1,
        };
        let t = (x_m - xs[i]) / (xs[i + 1] - xs[i]);
        ds[i] + t * (ds[i + 1] - ds[i])
    }

    /// RMS of the profile over [a, b) (from the first support), sampled every 10 mm, m.
    pub fn rms_m(&self, a: f64, b: f64) -> f64 {
        let n = (((b - a) / 0.01).round() as usize).max(1);
        let sum: f64 = (0..n).map(|i| self.at(a + (i as f64 + 0.5) * (b - a) / n as f64).powi(2)).sum();
        (sum / n as f64).sqrt()
    }
}
