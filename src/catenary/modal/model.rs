//! The modal model: natural modes of the assembled catenary (eqs. 17–25 in the Ritz
//! coordinates of [`super::ritz`]), truncated at the cut-off frequency, with tables of the mode
//! shapes along the contact wire and at the droppers and supports, and the static flexibility
//! of the dropped modes at every loaded point (residual flexibility).
use crate::catenary::line::layout::{Layout, WireId};
use crate::catenary::statics::series::SineSeries;
use crate::catenary::statics::network::Network;
use crate::catenary::modal::ritz::Assembly;
use crate::catenary::line::spec::{CatenarySpec, SpecError};
use crate::catenary::statics::{solve_static, StaticState};
use nalgebra::DMatrix;
use crate::catenary::modal::residual::{Flexibility, Residual};
use crate::catenary::model::PerForce;
use crate::catenary::bytes::{Reader, Writer};
use crate::catenary::modal::screen::{Screen, BANDS};
pub use crate::catenary::modal::residual::{DROPPER_REACH_M, PAIR_REACH_M};
use rayon::prelude::*;

/// Low sine terms kept per wire, as a multiple of the terms whose bare frequency is below the
/// cut-off (the rest of the series enters through the attachment functions).
pub const LOW_TERMS_PER_CUTOFF_TERM: f64 = 1.2;
/// Spacing of the mode-shape table along the line, m.
pub const GRID_SPACING_M: f64 = 0.1;

/// Catmull–Rom weights of the four samples around a point at fraction t ∈ [0, 1] of the way
/// from the second to the third.
#[inline]
pub fn catmull_rom_weights(t: f64) -> [f64; 4] {
    let (t2, t3) = (t * t, t * t * t);
    [0.5 * (-t3 + 2.0 * t2 - t), 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0), 0.5 * (-3.0 * t3 + 4.0 * t2 + t), 0.5 * (t3 - t2)]
}

/// Sampled function along the line, interpolated by Catmull–Rom cubics.
#[derive(Clone, Debug)]
pub struct Grid {
    pub dx: f64,
    pub n: usize,
}

impl Grid {
    /// The table grid along a line: [`GRID_SPACING_M`] or just under, ends on the grid.
    pub fn along(layout: &Layout) -> Self {
        let n = (layout.length_m / GRID_SPACING_M).round() as usize + 1;
        Grid { dx: layout.length_m / (n - 1) as f64, n }
    }

    /// Index of the first of the four rows and the four weights for x.
    #[inline]
    pub fn stencil(&self, x_m: f64) -> ([usize; 4], [f64; 4]) {
        let s = (x_m / self.dx).clamp(0.0, (self.n - 1) as f64);
        let i = (s.floor() as usize).min(self.n - 2);
        let w = catmull_rom_weights(s - i as f64);
        let last = self.n - 1;
        let idx = [i.saturating_sub(1), i, (i + 1).min(last), (i + 2).min(last)];
        (idx, w)
    }

    pub fn points(&self) -> Vec<f64> {
        (0..self.n).map(|i| i as f64 * self.dx).collect()
    }

    pub fn interpolate(&self, values: &[f64], x_m: f64) -> f64 {
        let (idx, w) = self.stencil(x_m);
        (0..4).map(|j| w[j] * values[idx[j]]).sum()
    }
}

/// [`ModalModel::max_substep_s`] of modes `omega`: 2/ω of the fastest.
fn max_substep_of(omega: &[f64]) -> f64 {
    2.0 / omega.iter().copied().fold(0.0, f64::max)
}

/// Everything about a catenary that does not change while it is simulated.
pub struct ModalModel {
    pub layout: Layout,
    pub statics: StaticState,
    /// Circular frequencies of the kept modes, rad/s.
    pub omega: Vec<f64>,
    /// Modal damping ratios from C = αM + βK (eq. 26): ζ = (α/ω + βω)/2.
    pub zeta: Vec<f64>,
    /// Size of the reduced coordinates the modes were computed in.
    pub basis_size: usize,
    /// Low sine terms used per wire.
    pub low_terms: [usize; 2],
    pub grid: Grid,
    /// Contact-wire mode shapes on the grid: row g holds all modes at x = g·dx.
    grid_modes: Vec<f64>,
    /// Static contact-wire height on the grid, m.
    grid_static: Vec<f64>,
    /// Static flexibility of the dropped modes between every kind of unknown load.
    residual: Residual,
    /// Per dropper: y_C − y_M per unit modal coordinate (minus the elongation), row-major.
    dropper_modes: Vec<f64>,
    /// Contact-wire mode values at each interior support, row-major.
    support_modes: Vec<f64>,
    /// Interior support positions, m.
    pub support_x: Vec<f64>,
    /// The dropper patterns in f32 for the screened tension check (derived from
    /// `dropper_modes`).
    pub screen: Screen,
    /// [`ModalModel::loaded_mean_height_m`] per uplift (keyed by the force's bits), computed once.
    loaded_mean_heights: PerForce,
    /// [`ModalModel::max_substep_s`], computed once (a step asks for it).
    max_substep: f64,
    /// What the modes are modes of.
    pub origin: Origin,
}

/// The model the modes were computed from: the sine series (the paper's formulation, whose
/// statics are [`ModalModel::statics`]), or another formulation's model reduced to modes
/// (`of`, behind the trait: [`crate::catenary::fe_modal`] reduces the finite elements), whose
/// static state and static uplift stay that model's; `formulation` is the reduction's name.
pub enum Origin {
    Series,
    Reduced { of: std::sync::Arc<dyn crate::catenary::model::CatenaryModel>, formulation: crate::catenary::model::Formulation },
}

/// The tables of a modal model, as a formulation computed them: kept modes (ascending), their
/// shapes at the loaded points, and the full static flexibility of the line.
pub struct ModalTables {
    pub omega: Vec<f64>,
    /// Contact-wire shapes on the grid, row-major (grid point × mode).
    pub grid_modes: Vec<f64>,
    pub grid_static: Vec<f64>,
    /// y_C − y_M of each dropper per mode, row-major.
    pub dropper_modes: Vec<f64>,
    /// Contact-wire values at each interior support per mode, row-major.
    pub support_modes: Vec<f64>,
    pub flexibility: crate::catenary::modal::residual::Flexibility,
}

impl ModalModel {
    pub fn new(spec: &CatenarySpec) -> Result<Self, SpecError> {
        spec.validate()?;
        spec.check_modal()?;
        super::budget::check_budget(spec)?;
        // a build that would take longer than the limit is refused before it starts
        super::budget::check_build_time(spec)?;
        crate::catenary::statics::plausibility::check_statics(spec)?;
        let layout = Layout::new(spec);
        let statics = solve_static(&layout);
        let cutoff = spec.discretization.modal_cutoff_hz;
        let low_terms = [WireId::Messenger, WireId::Contact].map(|w| {
            let s = SineSeries::of(&layout, w);
            // the slowest waves (the heaviest section, `wire_changes`) size the low terms
            let rho = layout.wire_sections(w).iter().map(|sec| sec.data.mass_per_length_kg_per_m).fold(s.rho_kg_per_m, f64::max);
            let c = (s.tension_n / rho).sqrt();
            let n = (LOW_TERMS_PER_CUTOFF_TERM * 2.0 * layout.length_m * cutoff / c).ceil() as usize;
            n.clamp(1, s.terms)
        });
        let asm = Assembly::new(&layout, &statics, low_terms);
        let (omega_all, shapes) = try_eigenmodes(&asm.mass, &asm.stiffness).map_err(|e| SpecError {
            field: "discretization.modal_cutoff_hz".into(),
            message: format!("{cutoff} Hz: the modal model cannot be built ({e}); lower the cut-off or raise sine_terms_per_wire"),
        })?;
        let kept = omega_all.iter().take_while(|&&w| w <= 2.0 * std::f64::consts::PI * cutoff).count().max(1);
        let phi = shapes.columns(0, kept).into_owned();
        let bm = asm.bases[0].len();
        let bc = asm.bases[1].len();
        let phi_m = phi.rows(0, bm).into_owned();
        let phi_c = phi.rows(bm, bc).into_owned();

        // Tables at droppers and supports.
        let dm = &asm.dropper_values[1] * &phi_c - &asm.dropper_values[0] * &phi_m;
        let sm = &asm.support_values[1] * &phi_c;
        let row_major = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();

        // Grid along the contact wire.
        let grid = Grid::along(&layout);
        let xs = grid.points();
        let chunk = 256;
        let mode_rows: Vec<Vec<f64>> = xs
            .par_chunks(chunk)
            .map(|c| {
                let v = asm.bases[1].values(&layout, c) * &phi_c;
                row_major(&v)
            })
            .collect();
        let grid_static: Vec<f64> = xs.iter().map(|&x| statics.height_m(&layout, WireId::Contact, x)).collect();
        let tables = ModalTables {
            omega: omega_all[..kept].to_vec(),
            grid_modes: mode_rows.concat(),
            grid_static,
            dropper_modes: row_major(&dm),
            support_modes: row_major(&sm),
            flexibility: Flexibility::of_network(&layout, &statics, &grid),
        };
        let (a, b) = (spec.damping.rayleigh_alpha_per_s, spec.damping.rayleigh_beta_s);
        Ok(Self::from_tables(layout, statics, Origin::Series, tables, [a, b], asm.size(), low_terms))
    }

    /// The model from a formulation's tables: the modes stored interleaved by band
    /// ([`interleaved_by_band`]), their damping ratios from C = αM + βK (eq. 26), the residual
    /// flexibility and the screened dropper patterns. `rayleigh`: α (1/s) and β (s).
    pub fn from_tables(layout: Layout, statics: StaticState, origin: Origin, t: ModalTables, rayleigh: [f64; 2], basis_size: usize, low_terms: [usize; 2]) -> Self {
        let k = t.omega.len();
        let grid = Grid::along(&layout);
        let order = interleaved_by_band(k);
        let permute = |table: &[f64]| -> Vec<f64> { table.chunks_exact(k).flat_map(|row| order.iter().map(move |&i| row[i])).collect() };
        let omega: Vec<f64> = order.iter().map(|&i| t.omega[i]).collect();
        let zeta = omega.iter().map(|w| 0.5 * (rayleigh[0] / w + rayleigh[1] * w)).collect();
        let grid_modes = permute(&t.grid_modes);
        let dropper_modes = permute(&t.dropper_modes);
        let support_modes = permute(&t.support_modes);
        let residual = Residual::from_full(t.flexibility, &grid, &grid_modes, &dropper_modes, &omega);
        let support_x = layout.interior_supports().map(|s| s.x_m).collect();
        let screen = Screen::new(&dropper_modes, k);
        ModalModel {
            max_substep: max_substep_of(&omega),
            layout,
            statics,
            omega,
            zeta,
            basis_size,
            low_terms,
            grid,
            grid_modes,
            grid_static: t.grid_static,
            residual,
            dropper_modes,
            support_modes,
            support_x,
            screen,
            loaded_mean_heights: PerForce::default(),
            origin,
        }
    }

    /// The model as bytes (everything but the layout, which [`ModalModel::from_bytes`] rebuilds
    /// from the description, and what is derived on load): little-endian, each array preceded by
    /// its length. The format is [`MODEL_FORMAT_VERSION`]; a file cache adds the checks.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::default();
        let st = &self.statics;
        w.f64s(&st.dropper_tension_n);
        w.f64s(&st.dropper_length_m);
        w.f64s(&st.dropper_stiffness_n_per_m);
        w.u64(st.supports.len() as u64);
        for s in &st.supports {
            w.u64(s.number as u64);
            w.f64s(&[s.x_m, s.messenger_n, s.steady_arm_n]);
        }
        w.f64s(&[st.anchor_reactions_n[0][0], st.anchor_reactions_n[0][1], st.anchor_reactions_n[1][0], st.anchor_reactions_n[1][1]]);
        w.f64s(&st.coefficients[0]);
        w.f64s(&st.coefficients[1]);
        w.f64s(&self.omega);
        w.f64s(&self.zeta);
        w.u64(self.basis_size as u64);
        w.u64(self.low_terms[0] as u64);
        w.u64(self.low_terms[1] as u64);
        w.f64s(&[self.grid.dx]);
        w.u64(self.grid.n as u64);
        w.f64s(&self.grid_modes);
        w.f64s(&self.grid_static);
        let r = &self.residual;
        w.u64(r.droppers as u64);
        w.f64s(&r.dropper_pair);
        w.u64(r.contact_dropper.len() as u64);
        for (lo, vals) in &r.contact_dropper {
            w.u64(*lo as u64);
            w.f64s(vals);
        }
        w.f64s(&r.contact_pair);
        w.u64(r.offsets as u64);
        w.f64s(&self.dropper_modes);
        w.f64s(&self.support_modes);
        w.f64s(&self.support_x);
        w.buf
    }

    /// The model of `spec` from [`ModalModel::to_bytes`]; an error (never a panic) for bytes
    /// that are truncated or do not fit the description's layout.
    pub fn from_bytes(spec: &CatenarySpec, bytes: &[u8]) -> Result<Self, String> {
        spec.validate().map_err(|e| e.to_string())?;
        spec.check_modal().map_err(|e| e.to_string())?;
        super::budget::check_budget(spec).map_err(|e| e.to_string())?;
        Self::decode(Layout::new(spec), Origin::Series, bytes)
    }

    /// [`ModalModel::to_bytes`] back, for `layout` and the model the modes came from.
    pub fn decode(layout: Layout, origin: Origin, bytes: &[u8]) -> Result<Self, String> {
        let nd = layout.droppers.len();
        let mut r = Reader::new(bytes);
        let dropper_tension_n = r.f64s()?;
        let dropper_length_m = r.f64s()?;
        let dropper_stiffness_n_per_m = r.f64s()?;
        let ns = r.len(1 << 20)?;
        let mut supports = Vec::with_capacity(ns);
        for _ in 0..ns {
            let number = r.len(usize::MAX)?;
            let v = r.f64s()?;
            let [x_m, messenger_n, steady_arm_n] = v[..].try_into().map_err(|_| "support record of the wrong size")?;
            supports.push(crate::catenary::statics::SupportForces { number, x_m, messenger_n, steady_arm_n });
        }
        let a = r.f64s()?;
        let anchor: [f64; 4] = a[..].try_into().map_err(|_| "anchor reactions of the wrong size")?;
        let coefficients = [r.f64s()?, r.f64s()?];
        let statics = StaticState {
            dropper_tension_n,
            dropper_length_m,
            dropper_stiffness_n_per_m,
            supports,
            anchor_reactions_n: [[anchor[0], anchor[1]], [anchor[2], anchor[3]]],
            coefficients,
        };
        let omega = r.f64s()?;
        let zeta = r.f64s()?;
        let basis_size = r.len(usize::MAX)?;
        let low_terms = [r.len(usize::MAX)?, r.len(usize::MAX)?];
        let dx = r.f64s()?;
        let grid = Grid { dx: *dx.first().ok_or("grid spacing missing")?, n: r.len(usize::MAX)? };
        let grid_modes = r.f64s()?;
        let grid_static = r.f64s()?;
        let droppers = r.len(usize::MAX)?;
        let dropper_pair = r.f64s()?;
        let ncd = r.len(1 << 20)?;
        let mut contact_dropper = Vec::with_capacity(ncd);
        for _ in 0..ncd {
            let lo = r.len(usize::MAX)?;
            contact_dropper.push((lo, r.f64s()?));
        }
        let contact_pair = r.f64s()?;
        let offsets = r.len(usize::MAX)?;
        let dropper_modes = r.f64s()?;
        let support_modes = r.f64s()?;
        let support_x = r.f64s()?;
        if r.pos != bytes.len() {
            return Err(format!("{} bytes after the model", bytes.len() - r.pos));
        }
        // Every size must fit the layout.
        let k = omega.len();
        let nsup = layout.interior_supports().count();
        let expected_n = (layout.length_m / GRID_SPACING_M).round() as usize + 1;
        let fits = k >= 1
            && zeta.len() == k
            && statics.dropper_tension_n.len() == nd
            && statics.dropper_length_m.len() == nd
            && statics.dropper_stiffness_n_per_m.len() == nd
            && grid.n == expected_n
            && grid.n >= 2
            && grid.dx == layout.length_m / (grid.n - 1) as f64
            && grid_modes.len() == grid.n.checked_mul(k).unwrap_or(usize::MAX)
            && grid_static.len() == grid.n
            && droppers == nd
            && dropper_pair.len() == nd * nd
            && contact_dropper.len() == nd
            && contact_dropper.iter().all(|(lo, v)| !v.is_empty() && lo.checked_add(v.len()).is_some_and(|e| e <= grid.n))
            && offsets >= 2
            && contact_pair.len() == grid.n.checked_mul(offsets).unwrap_or(usize::MAX)
            && dropper_modes.len() == nd * k
            && support_x.len() == nsup
            && support_modes.len() == nsup * k;
        if !fits {
            return Err("the model's tables do not fit the catenary's layout".into());
        }
        let residual = Residual { droppers, dropper_pair, contact_dropper, contact_pair, offsets };
        let screen = Screen::new(&dropper_modes, k);
        Ok(ModalModel {
            max_substep: max_substep_of(&omega),
            layout,
            statics,
            omega,
            zeta,
            basis_size,
            low_terms,
            grid,
            grid_modes,
            grid_static,
            residual,
            dropper_modes,
            support_modes,
            support_x,
            screen,
            loaded_mean_heights: PerForce::default(),
            origin,
        })
    }

    /// Longest step taken as one, s: 2/ω of the fastest kept mode. The loads solved for at the
    /// end of a step (contacts, slack droppers) are stiff, and a mode that carries one becomes
    /// unstable in that implicit solve once ω·dt nears π (the droppers' residual modes of the
    /// finite elements, at 130–150 Hz, above 3 ms); the sine series' modes at 60 Hz allow
    /// 5.3 ms, more than any step the run takes.
    pub fn max_substep_s(&self) -> f64 {
        self.max_substep
    }

    /// Number of kept modes.
    pub fn modes(&self) -> usize {
        self.omega.len()
    }

    /// The four grid rows and weights whose combination is the contact-wire mode shapes at x
    /// ([`ModalModel::contact_modes_into`]).
    #[inline]
    pub fn contact_stencil(&self, x_m: f64) -> ([f64; 4], [&[f64]; 4]) {
        let k = self.modes();
        let (idx, w) = self.grid.stencil(x_m);
        let r = |j: usize| &self.grid_modes[idx[j] * k..(idx[j] + 1) * k];
        (w, [r(0), r(1), r(2), r(3)])
    }

    /// The grid row that a contact moving from `from_m` to `x_m` enters next: the one beyond its
    /// stencil in the direction of motion (none at the ends or standing still). At speed a
    /// contact enters a new row (8 kB at the default cut-off) most steps, and the rows of a whole
    /// line are too many to stay in the caches, so the step prefetches it.
    pub fn next_row(&self, from_m: f64, x_m: f64) -> Option<&[f64]> {
        let k = self.modes();
        let (idx, _) = self.grid.stencil(x_m);
        let next = if x_m > from_m {
            idx[3] + 1
        } else if x_m < from_m {
            idx[0].checked_sub(1)?
        } else {
            return None;
        };
        (next < self.grid.n).then(|| &self.grid_modes[next * k..(next + 1) * k])
    }

    /// Contact-wire mode shapes at x, into `out` (length = modes).
    #[inline]
    pub fn contact_modes_into(&self, x_m: f64, out: &mut [f64]) {
        let k = self.modes();
        let (idx, w) = self.grid.stencil(x_m);
        let r = |j: usize| &self.grid_modes[idx[j] * k..(idx[j] + 1) * k];
        crate::catenary::modal::kernels::interpolate4(w, r(0), r(1), r(2), r(3), &mut out[..k]);
    }

    /// Static contact-wire height at x relative to the support level, m.
    pub fn static_height_m(&self, x_m: f64) -> f64 {
        self.grid.interpolate(&self.grid_static, x_m)
    }

    /// Residual flexibility between contact-wire points x and y (a force at one, the
    /// displacement at the other), m/N; zero beyond [`PAIR_REACH_M`].
    pub fn residual_contact_pair(&self, x_m: f64, y_m: f64) -> f64 {
        self.residual.contact_pair(&self.grid, x_m, y_m)
    }

    /// Residual flexibility between a force at contact-wire point x and the elongation pattern
    /// (y_C − y_M) of dropper d, m/N; zero beyond [`DROPPER_REACH_M`].
    pub fn residual_contact_dropper(&self, x_m: f64, d: usize) -> f64 {
        self.residual.contact_dropper(&self.grid, x_m, d)
    }

    /// Residual flexibility between the elongation patterns of droppers d and e, m/N.
    pub fn residual_dropper_pair(&self, d: usize, e: usize) -> f64 {
        self.residual.dropper_pair[d * self.residual.droppers + e]
    }

    /// y_C − y_M at dropper d per unit modal coordinate.
    #[inline]
    pub fn dropper_modes(&self, d: usize) -> &[f64] {
        let k = self.modes();
        &self.dropper_modes[d * k..(d + 1) * k]
    }

    /// Contact-wire mode values at every interior support, row-major (one row per support).
    pub fn support_modes_table(&self) -> &[f64] {
        &self.support_modes
    }

    pub fn support_modes(&self, s: usize) -> &[f64] {
        let k = self.modes();
        &self.support_modes[s * k..(s + 1) * k]
    }

    /// Mean height of the contact wire over the central span under a static upward force
    /// `uplift_n` moving along it ([`Layout::central_span_mean`], each the static height plus the static uplift
    /// of the tension-only network), m — the working height a pantograph pressing with that force
    /// settles about. It depends only on the catenary and the force, so it is computed once per
    /// force and remembered (every run with the same model and uplift reuses it; the value is
    /// the same whichever run asks first).
    pub fn loaded_mean_height_m(&self, uplift_n: f64) -> f64 {
        if let Origin::Reduced { of, .. } = &self.origin {
            return of.loaded_mean_height_m(uplift_n);
        }
        self.loaded_mean_heights.get_or_compute(uplift_n, || {
            let net = Network::new(&self.layout, &self.statics);
            self.layout.central_span_mean(|x| self.static_height_m(x) + net.uplift_m(&self.layout, x, uplift_n))
        })
    }

    /// Speed of transverse waves on the contact wire, √(T/ρ), m/s.
    pub fn contact_wave_speed_m_per_s(&self) -> f64 {
        let w = &self.layout.spec.contact_wire;
        (w.tension_n / w.mass_per_length_kg_per_m).sqrt()
    }
}

/// Version of the layout of [`ModalModel::to_bytes`] and of the numerics that fill it: bump it
/// whenever either changes (a cached model of another version is rebuilt). 2: per-site support
/// and dropper data, stitch wires in the statics (the real-lines merge). 3: the modes stored
/// interleaved by band ([`interleaved_by_band`]). 4: the elementary functions by [`crate::math`],
/// not the C library (the last bits of a model built on some machines move).
pub const MODEL_FORMAT_VERSION: u32 = 4;

/// The order the kept modes are stored in: position p holds mode `order[p]` of the ascending
/// list. The ascending list is cut into [`BANDS`] bands of neighbouring frequencies (the first
/// `k mod BANDS` one mode longer), and the bands are interleaved: position p holds the
/// (p div BANDS)-th mode of band p mod BANDS. A sum over the modes in [`BANDS`] lanes then
/// gathers one band per lane, which the dropper screening's bound works with
/// ([`crate::catenary::modal::screen::ScreenReference`]); everything else is the same in any order of the modes.
pub fn interleaved_by_band(k: usize) -> Vec<usize> {
    let size = |b: usize| (k + BANDS - 1 - b) / BANDS; // positions p < k with p mod BANDS = b
    let mut start = [0usize; BANDS];
    for b in 1..BANDS {
        start[b] = start[b - 1] + size(b - 1);
    }
    (0..k).map(|p| start[p % BANDS] + p / BANDS).collect()
}

/// Generalized symmetric eigenproblem K φ = ω² M φ by Cholesky reduction (M = LLᵀ,
/// A = L⁻¹ K L⁻ᵀ, φ = L⁻ᵀ v); modes M-orthonormal, sorted by frequency. Returns the circular
/// frequencies and the shapes (columns). The dense work is done by `faer` on one thread (fast,
/// and the same bits on every run).
pub fn eigenmodes(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> (Vec<f64>, DMatrix<f64>) {
    try_eigenmodes(mass, stiffness).expect("mass matrix is positive definite")
}

/// [`eigenmodes`], with an error instead of a panic when the mass matrix is not positive
/// definite or the result is not finite.
pub fn try_eigenmodes(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), String> {
    use faer::{Mat, Parallelism, Side};
    faer::set_global_parallelism(Parallelism::None);
    let n = mass.nrows();
    if mass.iter().chain(stiffness.iter()).any(|v| !v.is_finite()) {
        return Err("the reduced mass or stiffness matrix holds a non-finite value".into());
    }
    let m = Mat::<f64>::from_fn(n, n, |i, j| mass[(i, j)]);
    let l = m.cholesky(Side::Lower).map_err(|_| "the reduced mass matrix is not positive definite".to_string())?.compute_l();
    let mut x = Mat::<f64>::from_fn(n, n, |i, j| stiffness[(i, j)]);
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut a = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(a.as_mut());
    let a = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a.read(i, j) + a.read(j, i)));
    let eig = a.selfadjoint_eigendecomposition(Side::Lower);
    let (s, u) = (eig.s().column_vector(), eig.u());
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| s.read(i).total_cmp(&s.read(j)));
    let omega: Vec<f64> = order.iter().map(|&i| s.read(i).max(0.0).sqrt()).collect();
    let mut v = Mat::<f64>::from_fn(n, n, |r, c| u.read(r, order[c]));
    l.transpose().solve_upper_triangular_in_place(v.as_mut());
    let phi = DMatrix::from_fn(n, n, |r, c| v.read(r, c));
    if omega.iter().chain(phi.iter()).any(|v| !v.is_finite()) {
        return Err("the eigenproblem gave non-finite modes".into());
    }
    Ok((omega, phi))
}
