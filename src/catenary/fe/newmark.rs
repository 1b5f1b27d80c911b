//! Time integration of the FE catenary: Newmark's average-acceleration rule (β = ¼, γ = ½:
//! trapezoidal, second order, unconditionally stable, no numerical damping) on
//!   M q̈ + C q̇ + K q = f,   C = αM + βK (eq. 26 on the assembled matrices, all droppers taut),
//! q the deviation from the static state. Equilibrium is imposed at the end of the step:
//!   K_eff q₁ = f₁ + M (4/h² q₀ + 4/h q̇₀ + q̈₀) + C (2/h q₀ + q̇₀),
//!   K_eff = K + (2/h) C + (4/h²) M,
//!   q̈₁ = 4/h² (q₁ − q₀) − 4/h q̇₀ − q̈₀,   q̇₁ = q̇₀ + h/2 (q̈₀ + q̈₁).
//! K_eff is factorized once per distinct h ([`Stepper`], in its envelope: [`Envelope`]); the
//! static problem K q = f is the same machinery with K_eff = K (h → ∞, `faer`'s Cholesky).
//!
//! The loads that depend on the motion (contacts, slack droppers) are unknown loads u b at the
//! end of the step: q₁ = q_free + Σ u K_eff⁻¹ b. The influence columns K_eff⁻¹ b are kept per
//! dropper (b = e_C − e_M at its node) and per contact-wire node (b = e_w, e_θ), each solved once
//! per step size when first needed and shared by every line of the model, so a contact at any x
//! is the Hermite combination of its element's node columns.
use super::assembly::Csr;
use super::mesh::{Dof, Mesh};
use super::solver::{Envelope, Factor};
use crate::catenary::line::layout::WireId;
use crate::catenary::modal::kernels::axpy;
use std::sync::OnceLock;

/// Entries of an influence column below this fraction of its largest are dropped: within a
/// step of 1 ms a point load reaches only a few metres of wire (K_eff⁻¹ decays like
/// exp(−2|x|/(c h)), c the wave speed), so the dynamic columns are a few hundred entries long;
/// the static ones (K⁻¹) keep every entry.
pub const COLUMN_CUTOFF: f64 = 1e-20;

/// A time step's influence column is swept only until it has decayed to this fraction of its
/// largest entry ([`Envelope::solve_decaying`]): ten orders below what a column keeps.
pub const COLUMN_SWEEP_CUTOFF: f64 = 1e-30;

/// An influence column: the entries from `start` on, zero outside.
#[derive(Clone, Debug, Default)]
pub struct Column {
    pub start: usize,
    pub values: Vec<f64>,
}

impl Column {
    /// [`Column::truncated`] of `v`, zero outside `range`.
    pub fn truncated_in(v: &[f64], range: std::ops::Range<usize>) -> Self {
        let mut c = Column::truncated(&v[range.clone()]);
        if !c.values.is_empty() {
            c.start += range.start;
        }
        c
    }

    /// The full column `v` without the leading and trailing entries below [`COLUMN_CUTOFF`] of its
    /// largest.
    pub fn truncated(v: &[f64]) -> Self {
        let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let keep = |x: &f64| x.abs() > COLUMN_CUTOFF * big;
        match (v.iter().position(keep), v.iter().rposition(keep)) {
            (Some(a), Some(b)) => Column { start: a, values: v[a..=b].to_vec() },
            _ => Column::default(),
        }
    }

    /// One past the last entry.
    pub fn end(&self) -> usize {
        self.start + self.values.len()
    }

    #[inline]
    pub fn at(&self, i: usize) -> f64 {
        match i.checked_sub(self.start) {
            Some(k) if k < self.values.len() => self.values[k],
            _ => 0.0,
        }
    }

    /// q += u × this column.
    #[inline]
    pub fn add_to(&self, u: f64, q: &mut [f64]) {
        axpy(u, &self.values, &mut q[self.start..self.end()]);
    }

    /// Σ wₖ cₖ over the columns, in their order.
    pub fn combination(parts: &[(&Column, f64)]) -> Column {
        let live: Vec<&(&Column, f64)> = parts.iter().filter(|(c, w)| *w != 0.0 && !c.values.is_empty()).collect();
        let (Some(a), Some(b)) = (live.iter().map(|(c, _)| c.start).min(), live.iter().map(|(c, _)| c.end()).max()) else {
            return Column::default();
        };
        let mut values = vec![0.0; b - a];
        for (c, w) in live {
            axpy(*w, &c.values, &mut values[c.start - a..c.end() - a]);
        }
        Column { start: a, values }
    }
}

/// The factor of a [`Stepper`]: the static problem keeps `faer`'s sparse Cholesky (the settled
/// start, the loaded mean height); a time step, solved every step, the envelope LDLᵀ.
#[derive(Debug)]
enum StepFactor {
    Static(Factor),
    Step(Envelope),
}

impl StepFactor {
    fn n(&self) -> usize {
        match self {
            StepFactor::Static(f) => f.n(),
            StepFactor::Step(f) => f.n(),
        }
    }

    fn solve_in_place(&self, x: &mut [f64]) {
        match self {
            StepFactor::Static(f) => f.solve_in_place(x),
            StepFactor::Step(f) => f.solve_in_place(x),
        }
    }

    fn solve_block_in_place(&self, x: &mut [f64]) {
        match self {
            StepFactor::Static(f) => f.solve_block_in_place(x),
            StepFactor::Step(f) => f.solve_block_in_place(x),
        }
    }

    /// An influence column: x ← A⁻¹ x, truncated. A time step's decays within metres and is
    /// swept locally ([`Envelope::solve_decaying`]); the static one spans the line.
    fn column(&self, x: &mut [f64]) -> Column {
        match self {
            StepFactor::Static(f) => {
                f.solve_in_place(x);
                Column::truncated(x)
            }
            StepFactor::Step(f) => {
                let r = f.solve_decaying(x, COLUMN_SWEEP_CUTOFF);
                Column::truncated_in(x, r)
            }
        }
    }
}

/// One factorized step size and its influence columns.
#[derive(Debug)]
pub struct Stepper {
    /// Step, s (∞ for the static problem).
    pub dt: f64,
    factor: StepFactor,
    /// K_eff⁻¹ (e_C − e_M) of each dropper, solved when first asked for (few droppers ever
    /// slacken; the static columns span the whole line).
    dropper_columns: Vec<OnceLock<Column>>,
    /// (messenger, contact-wire) w unknowns of each dropper.
    dropper_dofs: Vec<(usize, usize)>,
    /// K_eff⁻¹ e_w, K_eff⁻¹ e_θ of the contact wire at each node, solved when a contact first
    /// reaches the node.
    node_columns: Vec<OnceLock<[Column; 2]>>,
}

impl Stepper {
    /// The step of size `dt` (`f64::INFINITY`: statics) for mass `m`, stiffness `k` and Rayleigh
    /// coefficients α, β.
    pub fn new(mesh: &Mesh, m: &Csr, k: &Csr, alpha: f64, beta: f64, dt: f64) -> Result<Self, String> {
        let n = m.n;
        let (cm, ck) = Self::coefficients(dt, alpha, beta);
        let mut t = k.scaled_triplets(ck);
        if cm != 0.0 {
            t.extend(m.scaled_triplets(cm));
        }
        let factor = if dt.is_infinite() { StepFactor::Static(Factor::new(n, &t)?) } else { StepFactor::Step(Envelope::new(n, &t)?) };
        let dropper_dofs = mesh.dropper_dofs.clone();
        let dropper_columns = dropper_dofs.iter().map(|_| OnceLock::new()).collect();
        let node_columns = (0..mesh.nodes()).map(|_| OnceLock::new()).collect();
        Ok(Stepper { dt, factor, dropper_columns, dropper_dofs, node_columns })
    }

    /// K_eff = c_M M + c_K K: (4/h² + 2α/h, 1 + 2β/h), or (0, 1) for statics.
    pub fn coefficients(dt: f64, alpha: f64, beta: f64) -> (f64, f64) {
        if dt.is_infinite() {
            (0.0, 1.0)
        } else {
            (4.0 / (dt * dt) + 2.0 * alpha / dt, 1.0 + 2.0 * beta / dt)
        }
    }

    pub fn is_static(&self) -> bool {
        self.dt.is_infinite()
    }

    /// x ← K_eff⁻¹ x.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        self.factor.solve_in_place(x);
    }

    /// x ← K_eff⁻¹ x for a block of right-hand sides, column-major (n × columns).
    pub fn solve_block_in_place(&self, x: &mut [f64]) {
        self.factor.solve_block_in_place(x);
    }

    /// K_eff⁻¹ (e_C − e_M) of dropper d (one solve the first time; the same bits whichever line
    /// or thread asks first).
    pub fn dropper_column(&self, d: usize) -> &Column {
        super::active_set::Influence::dropper_column(self, d)
    }

    /// K_eff⁻¹ e_w and K_eff⁻¹ e_θ of the contact wire at `node` (`mesh` is the mesh this
    /// stepper was built on), one block of two columns the first time (zero where the unknown is
    /// pinned); the same bits whichever line or thread asks first.
    pub fn node_columns(&self, mesh: &Mesh, node: usize) -> &[Column; 2] {
        self.node_columns[node].get_or_init(|| {
            let n = self.factor.n();
            let mut block = vec![0.0; 2 * n];
            for (j, dof) in [Dof::W, Dof::Theta].into_iter().enumerate() {
                if let Some(i) = mesh.dof(node, WireId::Contact, dof) {
                    block[j * n + i] = 1.0;
                }
            }
            if self.is_static() {
                self.factor.solve_block_in_place(&mut block);
                return [Column::truncated(&block[..n]), Column::truncated(&block[n..])];
            }
            let (w, theta) = block.split_at_mut(n);
            [self.factor.column(w), self.factor.column(theta)]
        })
    }

    /// A point load at x on the contact wire: its pattern b (the Hermite weights of x's element)
    /// and K_eff⁻¹ b, the Hermite combination of the element's node columns.
    pub fn point(&self, mesh: &Mesh, x_m: f64) -> (super::active_set::Pattern, Column) {
        let p = mesh.point(WireId::Contact, x_m);
        let (e, xi) = mesh.locate(x_m);
        let h = mesh.x_m[e + 1] - mesh.x_m[e];
        let w = super::beam::shape(xi, h);
        let (c0, c1) = (self.node_columns(mesh, e), self.node_columns(mesh, e + 1));
        let col = Column::combination(&[(&c0[0], w[0]), (&c0[1], w[1]), (&c1[0], w[2]), (&c1[1], w[3])]);
        (super::active_set::Pattern::terms(p.terms().to_vec()), col)
    }
}

impl super::active_set::Influence for Stepper {
    /// The finite elements leave nothing out.
    type Site = ();
    fn site(&self, _kind: &crate::catenary::load_law::Kind) {}
    fn point_site(&self, _x_m: f64) {}
    fn residual(&self, _a: &(), _b: &()) -> f64 {
        0.0
    }
    fn dropper_column(&self, d: usize) -> &Column {
        self.dropper_columns[d].get_or_init(|| {
            let (a, b) = self.dropper_dofs[d];
            let mut x = vec![0.0; self.factor.n()];
            x[b] = 1.0;
            x[a] = -1.0;
            self.factor.column(&mut x)
        })
    }
}

/// The factored steps a model keeps, one per distinct dt (the oldest dropped beyond `kept`),
/// shared by every line of the model.
#[derive(Debug)]
pub struct StepCache<S> {
    kept: usize,
    steps: std::sync::Mutex<Vec<(u64, std::sync::Arc<S>)>>,
}

impl<S> StepCache<S> {
    pub fn new(kept: usize) -> Self {
        StepCache { kept, steps: std::sync::Mutex::new(Vec::new()) }
    }

    /// The step for `dt`, made by `make` the first time.
    pub fn get_or_make(&self, dt: f64, make: impl FnOnce() -> S) -> std::sync::Arc<S> {
        let key = dt.to_bits();
        let mut cache = self.steps.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, s)) = cache.iter().find(|(k, _)| *k == key) {
            return s.clone();
        }
        let s = std::sync::Arc::new(make());
        if cache.len() >= self.kept {
            cache.remove(0);
        }
        cache.push((key, s.clone()));
        s
    }
}
