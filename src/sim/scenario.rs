//! A coupled-run scenario: what runs under what, how fast, and what the statistics cover.
use crate::catenary::{CatenarySpec, CheckMode, Formulation};
use crate::vehicle::TrainBodySpec;
use serde::{Deserialize, Serialize};

/// EN 50367 mean contact force for AC lines: static part, N.
pub const EN50367_STATIC_N: f64 = 70.0;
/// EN 50367 mean contact force for AC lines: aerodynamic coefficient, N/(km/h)².
pub const EN50367_AERO_N_PER_KMH2: f64 = 0.00097;

/// EN 50367 target mean contact force for AC lines, F = 70 N + 0.00097·v² (v in km/h), N.
pub fn en50367_mean_force_n(speed_kmh: f64) -> f64 {
    70.0 + 0.00097 * speed_kmh * speed_kmh
}

/// Spans of the benchmark line for runs with two or more pantographs ([`benchmark_long`]).
pub const LONG_LINE_SPANS: usize = 20;

/// The benchmark catenary over [`LONG_LINE_SPANS`] spans (1100 m) with the same resolution per
/// metre (twice the sine terms): the default line of runs with two or more pantographs, which
/// need room for the spacing (`data/benchmark-20-spans.json` holds the same data).
pub fn benchmark_long() -> CatenarySpec {
    let mut s = CatenarySpec::benchmark();
    let base = s.spans.count();
    s.spans = crate::catenary::line::spec::Spans::uniform(LONG_LINE_SPANS, s.spans.length_m(0));
    s.discretization.sine_terms_per_wire = s.discretization.sine_terms_per_wire * LONG_LINE_SPANS / base;
    s
}

/// Statistics spans for runs with two or more pantographs on the default long line: 6 spans
/// (330 m) from the 4th, over which the last pantograph is measured (the others over the same
/// time, [`Scenario::stats_spans`]), so that up to 440 m of spacing every pantograph runs on
/// fully developed line, more than 3 spans from either end.
pub const LONG_LINE_STATS_SPANS: [usize; 2] = [4, 9];

/// Most pantographs one run (and the Catenary FMU) serves.
pub const MAX_PANTOGRAPHS: usize = 4;

/// Where the catenary comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CatenarySource {
    /// A path to a catenary JSON file.
    File(String),
    /// The description inline.
    Inline(Box<CatenarySpec>),
}

/// A coupled run. Every key has its unit in its name; absent keys take the defaults of
/// [`Scenario::default`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Train speed, km/h.
    pub speed_kmh: f64,
    /// Pantograph preset name or JSON file.
    pub pantograph: String,
    /// Catenary: absent for the built-in benchmark.
    pub catenary: Option<CatenarySource>,
    /// Mean uplift force the pantograph is set for; absent: EN 50367 at the speed, N.
    pub uplift_n: Option<f64>,
    /// Time step (and communication step of the coupling), s.
    pub dt_s: f64,
    /// Penalty contact stiffness at each collector strip, N/m.
    pub contact_stiffness_n_per_m: f64,
    /// First and last span (1-based, inclusive) over which statistics are taken. With several
    /// pantographs these are the last pantograph's spans; each other one is measured over the
    /// same time, i.e. over as many spans shifted by its distance ahead of the last.
    pub stats_spans: [usize; 2],
    /// Statistics window in metres from the first support, [start, end); when given it takes
    /// the place of `stats_spans` (for long or uneven lines).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stats_window_m: Option<[f64; 2]>,
    /// Where the pantograph starts, measured from the first support, m; with several, where
    /// the last one starts (the lead starts `(pantographs − 1)·spacing_m` ahead).
    pub start_m: f64,
    /// Where the run ends, measured from the first support, m; absent: 2 m before the end of
    /// the line. It must lie beyond the statistics spans. The run is causal, so ending it
    /// early changes nothing before the end; only the zero-phase 20 Hz filter's tail differs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_m: Option<f64>,
    /// Formulation of the catenary's dynamics: "fe-modal" (default: the finite elements reduced
    /// to their modes, every line), "modal" (the paper's sine series, two uniform wires), "fe"
    /// (the finite elements themselves, the check) or "fe-components" (the finite elements
    /// stepped in their component modes, span by span: build and step linear in the length).
    pub catenary_model: Formulation,
    /// How the run starts: "equilibrium" (default) or "at-rest".
    pub start_state: StartState,
    /// Droppers as linear springs that also carry compression (a check of the linear part);
    /// false (default): tension only.
    pub linear_droppers: bool,
    /// How the droppers' tension is checked: "screened" (default: decided from a proven bound,
    /// exactly where it cannot decide) or "full" (exactly every check); the results are the same.
    pub dropper_check: CheckMode,
    /// Geometry deviation of the contact wire's running surface (measured or from a PSD);
    /// absent: the perfect line. See [`super::deviation`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_wire_deviation: Option<super::deviation::DeviationSpec>,
    /// Number of pantographs of the train, 1 (default) to 4, all of the scenario's `pantograph`
    /// type, one behind the other under the same catenary. Absent catenary and two or more
    /// pantographs: the benchmark over 20 spans ([`benchmark_long`]).
    pub pantographs: usize,
    /// Distance between consecutive pantographs, m.
    pub spacing_m: f64,
    /// Car bodies under the pantographs (one per pantograph, on the same track): absent for a
    /// rigid roof at rest. `{}` takes every default ([`TrainBodySpec`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub train_body: Option<TrainBodySpec>,
    /// A speed that changes: points `[time_s, speed_kmh]`, linear between them and constant
    /// beyond the first and the last; `speed_kmh` is then not used. The speed is held over each
    /// step at its value at the step's start (as a master holds the FMUs' speed inputs), and
    /// with `uplift_n` absent the uplift's aerodynamic part follows it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_profile: Option<Vec<[f64; 2]>>,
}

/// The state a coupled run starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartState {
    /// Pantograph and catenary in their joint static equilibrium at the start position: the
    /// catenary deflected under the strips' static forces, no start-up impulse.
    #[default]
    Equilibrium,
    /// The catenary at rest in its own static state, the pantograph in its static state at its
    /// working height: the strips meet an undeflected wire.
    AtRest,
}

impl std::str::FromStr for StartState {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "equilibrium" => Ok(StartState::Equilibrium),
            "at-rest" => Ok(StartState::AtRest),
            _ => Err(format!("unknown start state `{s}` (known: equilibrium, at-rest)")),
        }
    }
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            speed_kmh: 300.0,
            pantograph: "multibody".into(),
            catenary: None,
            uplift_n: None,
            dt_s: 1.0e-3,
            contact_stiffness_n_per_m: 50_000.0,
            stats_spans: [4, 7],
            stats_window_m: None,
            start_m: 5.0,
            end_m: None,
            catenary_model: Formulation::default(),
            start_state: StartState::Equilibrium,
            linear_droppers: false,
            dropper_check: CheckMode::Screened,
            contact_wire_deviation: None,
            pantographs: 1,
            spacing_m: 200.0,
            train_body: None,
            speed_profile: None,
        }
    }
}

impl Scenario {
    pub fn from_json_str(text: &str) -> Result<Self, String> {
        // errors name the key with its path (`train_body.car.mass_kg`, `speed_profile[2]`)
        let de = &mut serde_json::Deserializer::from_str(text);
        let s = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
            let path = crate::limits::short_path(&e.path().to_string());
            let inner = e.into_inner();
            if path.is_empty() || path == "." {
                format!("scenario: {inner}")
            } else {
                format!("scenario field `{path}`: {inner}")
            }
        })?;
        // strict JSON: nothing but whitespace after the document
        de.end().map_err(|e| format!("scenario: text after the JSON document: {e}"))?;
        Ok(s)
    }

    /// Mean uplift force: as given, or EN 50367 at the scenario's (starting) speed, N.
    pub fn mean_uplift_n(&self) -> f64 {
        self.uplift_n.unwrap_or_else(|| en50367_mean_force_n(self.initial_speed_kmh()))
    }

    /// The speed at time t, km/h.
    pub fn speed_at_kmh(&self, t_s: f64) -> f64 {
        match self.speed_profile.as_deref() {
            None | Some([]) => self.speed_kmh,
            Some(p) => {
                if t_s <= p[0][0] {
                    return p[0][1];
                }
                let last = p[p.len() - 1];
                if t_s >= last[0] {
                    return last[1];
                }
                let j = p.partition_point(|q| q[0] <= t_s);
                let (a, b) = (p[j - 1], p[j]);
                a[1] + (b[1] - a[1]) * (t_s - a[0]) / (b[0] - a[0])
            }
        }
    }

    /// The speed at the start, km/h.
    pub fn initial_speed_kmh(&self) -> f64 {
        self.speed_at_kmh(0.0)
    }

    /// The statistics window along the line (absolute positions, from `stats_window_m` or
    /// `stats_spans`), m; an error names the key when it does not fit the line.
    pub fn stats_window_x_m(&self, layout: &crate::catenary::Layout) -> Result<(f64, f64), String> {
        let x_first = layout.spec.extra_length_m;
        let x_last = layout.span_end_m(layout.span_count());
        match self.stats_window_m {
            Some([a, b]) => {
                if !(a.is_finite() && b.is_finite() && a >= 0.0 && a < b && x_first + b <= x_last) {
                    return Err(format!(
                        "stats_window_m = [{a}, {b}] must be an increasing pair within the line (0 … {} m from the first support)",
                        x_last - x_first
                    ));
                }
                Ok((x_first + a, x_first + b))
            }
            None => {
                let [first, last] = self.stats_spans;
                let n = layout.span_count();
                if !(first >= 1 && first <= last && last <= n) {
                    return Err(format!("stats_spans = [{first}, {last}] must lie within spans 1..{n} and be in order"));
                }
                Ok((layout.span_start_m(first), layout.span_end_m(last)))
            }
        }
    }

    /// The catenary description (reads the file if there is one).
    pub fn catenary_spec(&self) -> Result<CatenarySpec, String> {
        match &self.catenary {
            None if self.pantographs > 1 => Ok(benchmark_long()),
            None => Ok(CatenarySpec::benchmark()),
            Some(CatenarySource::Inline(s)) => {
                s.validate().map_err(|e| e.to_string())?;
                Ok((**s).clone())
            }
            Some(CatenarySource::File(p)) => {
                let text = crate::limits::read_cli_input(std::path::Path::new(p), "catenary file")?;
                CatenarySpec::from_json_str(&text).map_err(|e| format!("in catenary file {p}: {e}"))
            }
        }
    }
}
