//! The catenary description: what a user writes in a JSON file.
//!
//! Every key carries its unit. The built-in default, [`CatenarySpec::benchmark`], is the 2015
//! pantograph–catenary benchmark (Bruni et al., VSD 53(3)) that the paper's Table 2 is computed
//! on; the same data ship as `data/benchmark-catenary.json`.
use serde::{Deserialize, Serialize};
use std::fmt;

/// Acceleration of gravity, m/s².
pub const GRAVITY_M_PER_S2: f64 = 9.81;

/// A complete catenary description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatenarySpec {
    /// Number of spans and their length.
    pub spans: Spans,
    /// Wire length beyond the first and the last support, up to the fixed ends of the sine
    /// series (the anchors), m.
    pub extra_length_m: f64,
    /// System height at the supports: messenger above contact wire, m.
    pub encumbrance_m: f64,
    pub droppers: Droppers,
    pub messenger: Wire,
    pub contact_wire: Wire,
    pub supports: Supports,
    pub damping: Damping,
    pub discretization: Discretization,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spans {
    pub count: usize,
    pub length_m: f64,
}

/// The dropper layout, the same in every span.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Droppers {
    /// Positions measured from the span's first support, m.
    pub positions_m: Vec<f64>,
    /// Contact-wire pre-sag (below the support height) at each dropper, m.
    pub presag_m: Vec<f64>,
    /// Axial stiffness EA; a dropper of unstretched length l₀ is a spring EA/l₀ in tension only, N.
    pub axial_stiffness_ea_n: f64,
    pub mass_per_length_kg_per_m: f64,
    /// Clamp on the messenger, kg.
    pub messenger_clamp_mass_kg: f64,
    /// Clamp on the contact wire, kg.
    pub contact_clamp_mass_kg: f64,
}

/// A tensioned wire: tension, line density and bending stiffness (eqs. 13–16).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wire {
    pub tension_n: f64,
    pub mass_per_length_kg_per_m: f64,
    pub bending_stiffness_n_m2: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Supports {
    /// Vertical spring of the messenger support (cantilever), N/m.
    pub messenger_stiffness_n_per_m: f64,
    /// Vertical spring of the steady arm (registration) on the contact wire, N/m.
    pub steady_arm_stiffness_n_per_m: f64,
    /// Steady-arm mass lumped on the contact wire at the support, kg.
    pub steady_arm_mass_kg: f64,
}

/// Rayleigh damping C = αM + βK (eq. 26), applied to the assembled system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    pub rayleigh_alpha_per_s: f64,
    pub rayleigh_beta_s: f64,
}

/// How finely the wires are resolved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Discretization {
    /// Terms of each wire's Fourier sine series over the whole length (m₀ = n₀ of eq. 8).
    pub sine_terms_per_wire: usize,
    /// Modes of the assembled catenary kept in the time stepping; higher modes enter only
    /// through their static flexibility at the loaded points, Hz.
    pub modal_cutoff_hz: f64,
    /// Finite-element formulation (`--catenary-model fe`) only: the longest beam element, m.
    /// Nodes sit at every dropper and support; each interval between them is cut into equal
    /// elements no longer than this. Absent: [`DEFAULT_FE_ELEMENT_LENGTH_M`].
    #[serde(default = "default_fe_element_length_m")]
    pub fe_element_length_m: f64,
}

/// Most unknowns a finite-element catenary may have (about 1.5 kB of memory each).
pub const MAX_FE_UNKNOWNS: usize = 250_000;

/// Default longest finite element, m (σ changes by well under 1 % when it is halved).
pub const DEFAULT_FE_ELEMENT_LENGTH_M: f64 = 0.25;

fn default_fe_element_length_m() -> f64 {
    DEFAULT_FE_ELEMENT_LENGTH_M
}

/// A bad catenary description: names the field and the value.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecError {
    pub field: String,
    pub message: String,
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "catenary field `{}`: {}", self.field, self.message)
    }
}
impl std::error::Error for SpecError {}

fn err(field: &str, message: impl Into<String>) -> SpecError {
    SpecError { field: field.to_string(), message: message.into() }
}

fn positive(field: &str, v: f64) -> Result<(), SpecError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(err(field, format!("must be a positive finite number, got {}", crate::limits::short(v))))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), SpecError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(err(field, format!("must be zero or positive and finite, got {}", crate::limits::short(v))))
    }
}

impl CatenarySpec {
    /// The 2015 benchmark catenary (reference README §1) with 10 spans.
    ///
    /// Choices of ours where the source is silent: steady-arm mass 1.0 kg; Rayleigh damping
    /// α = 0.0125 s⁻¹, β = 1·10⁻⁴ s (the benchmark's values); anchors 0 m beyond the end supports.
    pub fn benchmark() -> Self {
        CatenarySpec {
            spans: Spans { count: 10, length_m: 55.0 },
            extra_length_m: 0.0,
            encumbrance_m: 1.2,
            droppers: Droppers {
                positions_m: vec![4.5, 10.25, 16.0, 21.75, 27.5, 33.25, 39.0, 44.75, 50.5],
                presag_m: vec![0.0, 0.024, 0.041, 0.052, 0.055, 0.052, 0.041, 0.024, 0.0],
                axial_stiffness_ea_n: 200_000.0,
                mass_per_length_kg_per_m: 0.117,
                messenger_clamp_mass_kg: 0.195,
                contact_clamp_mass_kg: 0.165,
            },
            messenger: Wire { tension_n: 16_000.0, mass_per_length_kg_per_m: 1.08, bending_stiffness_n_m2: 131.7 },
            contact_wire: Wire { tension_n: 22_000.0, mass_per_length_kg_per_m: 1.35, bending_stiffness_n_m2: 195.0 },
            supports: Supports {
                messenger_stiffness_n_per_m: 5.0e5,
                steady_arm_stiffness_n_per_m: 2673.58,
                steady_arm_mass_kg: 1.0,
            },
            damping: Damping { rayleigh_alpha_per_s: 0.0125, rayleigh_beta_s: 1.0e-4 },
            discretization: Discretization { sine_terms_per_wire: 2400, modal_cutoff_hz: 60.0, fe_element_length_m: DEFAULT_FE_ELEMENT_LENGTH_M },
        }
    }

    /// Parse and validate a JSON description; errors name the field.
    pub fn from_json_str(text: &str) -> Result<Self, SpecError> {
        let spec: CatenarySpec = serde_json::from_str(text).map_err(|e| {
            // serde names unknown and missing fields in its message; keep its position too.
            err("<json>", e.to_string())
        })?;
        spec.validate()?;
        Ok(spec)
    }

    /// Total length of the sine series, L (eq. 8), m.
    pub fn total_length_m(&self) -> f64 {
        2.0 * self.extra_length_m + self.spans.count as f64 * self.spans.length_m
    }

    /// Support positions along the line, m.
    pub fn support_positions_m(&self) -> Vec<f64> {
        (0..=self.spans.count).map(|i| self.extra_length_m + i as f64 * self.spans.length_m).collect()
    }

    /// Check every field; the first problem found is returned.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.spans.count == 0 {
            return Err(err("spans.count", "must be at least 1, got 0"));
        }
        super::limits::check_structure(self)?;
        positive("spans.length_m", self.spans.length_m)?;
        non_negative("extra_length_m", self.extra_length_m)?;
        positive("encumbrance_m", self.encumbrance_m)?;
        for (name, w) in [("messenger", &self.messenger), ("contact_wire", &self.contact_wire)] {
            positive(&format!("{name}.tension_n"), w.tension_n)?;
            positive(&format!("{name}.mass_per_length_kg_per_m"), w.mass_per_length_kg_per_m)?;
            non_negative(&format!("{name}.bending_stiffness_n_m2"), w.bending_stiffness_n_m2)?;
        }
        let d = &self.droppers;
        positive("droppers.axial_stiffness_ea_n", d.axial_stiffness_ea_n)?;
        non_negative("droppers.mass_per_length_kg_per_m", d.mass_per_length_kg_per_m)?;
        non_negative("droppers.messenger_clamp_mass_kg", d.messenger_clamp_mass_kg)?;
        non_negative("droppers.contact_clamp_mass_kg", d.contact_clamp_mass_kg)?;
        if d.presag_m.len() != d.positions_m.len() {
            return Err(err(
                "droppers.presag_m",
                format!("needs one value per dropper: {} droppers, {} pre-sag values", d.positions_m.len(), d.presag_m.len()),
            ));
        }
        let mut last = 0.0;
        for (i, &x) in d.positions_m.iter().enumerate() {
            if !(x.is_finite() && x > last && x < self.spans.length_m) {
                return Err(err(
                    &format!("droppers.positions_m[{i}]"),
                    format!("{x} m is not strictly inside the span (0, {} m) after the previous dropper", self.spans.length_m),
                ));
            }
            last = x;
        }
        for (i, &s) in d.presag_m.iter().enumerate() {
            if !(s.is_finite() && s.abs() < self.encumbrance_m) {
                return Err(err(&format!("droppers.presag_m[{i}]"), format!("{s} m must be finite and smaller than the encumbrance")));
            }
        }
        let s = &self.supports;
        non_negative("supports.messenger_stiffness_n_per_m", s.messenger_stiffness_n_per_m)?;
        non_negative("supports.steady_arm_stiffness_n_per_m", s.steady_arm_stiffness_n_per_m)?;
        non_negative("supports.steady_arm_mass_kg", s.steady_arm_mass_kg)?;
        non_negative("damping.rayleigh_alpha_per_s", self.damping.rayleigh_alpha_per_s)?;
        non_negative("damping.rayleigh_beta_s", self.damping.rayleigh_beta_s)?;
        positive("discretization.modal_cutoff_hz", self.discretization.modal_cutoff_hz)?;
        let h = self.discretization.fe_element_length_m;
        if !(h.is_finite() && h > 0.0 && h <= self.spans.length_m) {
            return Err(err("discretization.fe_element_length_m", format!("must be positive, finite and at most the span length ({} m), got {h}", self.spans.length_m)));
        }
        let points = self.spans.count as f64 * (self.droppers.positions_m.len() + 1) as f64 + 3.0;
        let unknowns = 4.0 * ((self.total_length_m() / h).ceil() + points);
        if unknowns > MAX_FE_UNKNOWNS as f64 {
            let shortest = 4.0 * self.total_length_m() / (MAX_FE_UNKNOWNS as f64 - 4.0 * points).max(1.0);
            return Err(err(
                "discretization.fe_element_length_m",
                format!("{h} m elements give about {unknowns:.0} finite-element unknowns over {:.1} m, more than {MAX_FE_UNKNOWNS}; use at least {shortest:.4} m", self.total_length_m()),
            ));
        }
        // Resolution: the shortest half-wave L/n must be well below the smallest spacing of
        // loaded points (droppers, supports), or the point loads are smeared out.
        let n = self.discretization.sine_terms_per_wire;
        let spacing = self.min_point_spacing_m();
        let needed = (POINTS_PER_HALF_WAVE * self.total_length_m() / spacing).ceil() as usize;
        if n < needed {
            return Err(err(
                "discretization.sine_terms_per_wire",
                format!("{n} terms cannot resolve the {spacing:.3} m spacing of droppers and supports over {:.1} m; use at least {needed}", self.total_length_m()),
            ));
        }
        // ranges of the physical values, cut-off against the terms, memory budget
        super::limits::check_budget(self)

    }

    /// Smallest distance between two loaded points (droppers and supports), m.
    pub fn min_point_spacing_m(&self) -> f64 {
        let mut xs: Vec<f64> = self.droppers.positions_m.clone();
        xs.push(0.0);
        xs.push(self.spans.length_m);
        xs.sort_by(f64::total_cmp);
        xs.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min)
    }
}

/// Half-waves of the highest sine term per smallest point spacing that a valid description needs.
pub const POINTS_PER_HALF_WAVE: f64 = 4.0;
