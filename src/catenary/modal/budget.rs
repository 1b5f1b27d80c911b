//! What building the sine-series models costs, estimated from the description before anything
//! is built: the cut-off must leave the series enough terms above it for the attachment
//! functions, and the estimated peak memory of the statics and the modal model ([`estimate`]:
//! sine tables, Ritz basis size² for the eigenproblem, the grid tables) must fit the memory
//! budget ([`crate::limits::memory_budget_bytes`]). [`check_budget`] runs the description's own
//! checks first; the modal model's build, its cache and `contactline static` call it.
use crate::catenary::line::spec::{CatenarySpec, SpecError, Spans};
use crate::catenary::modal::model::{GRID_SPACING_M, LOW_TERMS_PER_CUTOFF_TERM};
use crate::catenary::modal::residual::{DROPPER_REACH_M, PAIR_REACH_M};

/// Estimated sizes of the modal model a description builds (before building it).
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Loaded points (droppers and interior supports).
    pub points: usize,
    /// Low sine terms kept per wire (messenger, contact wire), before clamping to the series.
    pub low_terms: [f64; 2],
    /// Size of the Ritz basis, the order of the dense eigenproblem.
    pub basis: f64,
    /// Samples of the mode-shape grid along the line.
    pub grid: f64,
    /// Peak bytes of the sine tables (points × terms: statics, attachment functions, network).
    pub sine_bytes: f64,
    /// Peak bytes of the dense eigenproblem (mass, stiffness, factor, eigenvectors: basis²).
    pub eigen_bytes: f64,
    /// Bytes of the grid tables (mode shapes, residual flexibilities).
    pub grid_bytes: f64,
}

impl Estimate {
    pub fn total_bytes(&self) -> f64 {
        self.sine_bytes + self.eigen_bytes + self.grid_bytes
    }
}

/// Low sine terms per wire for the cut-off, as [`crate::catenary::ModalModel::new`] computes them
/// (unclamped, in f64 so that no cast overflows).
pub fn low_terms(spec: &CatenarySpec) -> [f64; 2] {
    let l = spec.total_length_m();
    let f = spec.discretization.modal_cutoff_hz;
    [&spec.messenger, &spec.contact_wire].map(|w| {
        let c = (w.tension_n / w.mass_per_length_kg_per_m).sqrt();
        (LOW_TERMS_PER_CUTOFF_TERM * 2.0 * l * f / c).ceil().max(1.0)
    })
}

/// Upper estimate of the memory [`crate::catenary::ModalModel::new`] needs at its peak. All in f64 (8-byte
/// values), summing the large transient and kept arrays; measured against the benchmark it is
/// about 1.5× the real peak resident memory (335 MB estimated, 230 MB measured), so it errs on
/// the safe side. Call only after [`crate::catenary::line::limits::check_structure`].
pub fn estimate(spec: &CatenarySpec) -> Estimate {
    let n0 = spec.discretization.sine_terms_per_wire as f64;
    let nd = spec.dropper_data().len() as f64;
    let n = spec.spans.count();
    let interior = if spec.extra_length_m > 0.0 { n + 1 } else { n.saturating_sub(1) };
    let ns = interior as f64;
    let p = nd + ns;
    let nu = nd + 2.0 * ns;
    let lt = low_terms(spec);
    let nc = lt.map(|x| x.min(n0));
    let basis = nc[0] + nc[1] + 2.0 * p;
    let l = spec.total_length_m();
    let grid = (l / GRID_SPACING_M).round() + 1.0;
    let threads = rayon::current_num_threads().max(1) as f64;
    let chunk = 256.0;
    let offsets = (PAIR_REACH_M / GRID_SPACING_M).ceil() + 1.0;
    let reach = (2.0 * DROPPER_REACH_M / GRID_SPACING_M).ceil() + 1.0;
    let f = 8.0;
    // statics, network, attachment tails and their weighted copies: 4 tables of points × terms;
    // per thread, the sines of a chunk of grid points (and the reach beyond it) × terms.
    let sine_bytes = f * (4.0 * p * n0 + threads * (2.0 * chunk + offsets + p) * n0);
    // assembled mass and stiffness, the factor, the reduced matrix and its symmetric copy, the
    // eigenvectors and the shapes: 8 dense basis × basis matrices at the peak.
    let eigen_bytes = f * 8.0 * basis * basis;
    // mode shapes on the grid (and their copy while concatenated), g(x) and H g(x) on the grid,
    // pair and dropper residual tables, the network matrices.
    let grid_bytes = f
        * (2.0 * grid * basis
            + 2.0 * grid * (p + nu)
            + 2.0 * grid * offsets
            + nd * reach.min(grid)
            + nd * nd
            + 3.0 * nu * nu
            + threads * 2.0 * chunk * basis);
    Estimate { points: p as usize, low_terms: lt, basis, grid, sine_bytes, eigen_bytes, grid_bytes }
}

/// Extra sine terms above the low terms that the attachment functions need: two per loaded
/// point (at exactly one per point the reduced mass matrix was found singular).
pub const TAIL_TERMS_PER_POINT: usize = 2;

fn gib(b: f64) -> String {
    if b >= 1024.0 * 1024.0 * 1024.0 {
        format!("{:.1} GiB", b / (1024.0 * 1024.0 * 1024.0))
    } else {
        format!("{:.0} MiB", b / (1024.0 * 1024.0))
    }
}

/// The cut-off against the series' resolution, and the estimated memory against the budget.
pub fn check_budget(spec: &CatenarySpec) -> Result<(), SpecError> {
    let e = estimate(spec);
    let n0 = spec.discretization.sine_terms_per_wire;
    let cutoff = spec.discretization.modal_cutoff_hz;
    let tail = TAIL_TERMS_PER_POINT * e.points;
    // The cut-off: both wires need their low terms plus the attachment functions' tail terms.
    let worst = e.low_terms[0].max(e.low_terms[1]);
    // (without loaded points there are no attachment functions: the low terms are simply
    // clamped to the series, as a bare wire needs)
    if e.points > 0 && worst + tail as f64 > n0 as f64 {
        // the largest cut-off these terms allow (the low-term count scales with the cut-off)
        let max_hz = cutoff * (n0 as f64 - tail as f64).max(0.0) / worst;
        let need = worst as u64 + tail as u64;
        return Err(err(
            "discretization.modal_cutoff_hz",
            format!(
                "{cutoff} Hz needs {worst} low sine terms per wire plus {tail} for the {} loaded points, {need} in all, but sine_terms_per_wire is {n0}: use a cut-off of at most {max_hz:.1} Hz, or at least {need} sine terms",
                e.points
            ),
        ));
    }
    let budget = crate::limits::memory_budget_bytes() as f64;
    let total = e.total_bytes();
    if total > budget {
        let parts = [
            ("discretization.sine_terms_per_wire", e.sine_bytes, format!("{n0} terms: sine tables of {} points × {n0} terms, {}", e.points, gib(e.sine_bytes))),
            ("discretization.modal_cutoff_hz", e.eigen_bytes, format!("{cutoff} Hz: a Ritz basis of {} functions, its eigenproblem {}", e.basis, gib(e.eigen_bytes))),
            (if matches!(spec.spans, Spans::List(_)) { "spans" } else { "spans.count" }, e.grid_bytes, format!("{} spans: a {} m line, grid tables {}", spec.spans.count(), crate::limits::short(spec.total_length_m()), gib(e.grid_bytes))),
        ];
        let (field, _, _) = parts.iter().max_by(|a, b| a.1.total_cmp(&b.1)).expect("three parts");
        let detail: Vec<&str> = parts.iter().map(|p| p.2.as_str()).collect();
        return Err(err(
            field,
            format!(
                "building this catenary's modal model would need about {} ({}), over the memory budget of {} ({} to change it)",
                gib(total),
                detail.join("; "),
                gib(budget),
                crate::limits::MEMORY_BUDGET_ENV
            ),
        ));
    }
    Ok(())
}

fn err(field: &str, message: String) -> SpecError {
    SpecError { field: field.to_string(), message }
}
