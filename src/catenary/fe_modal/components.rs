//! Component modes (Craig–Bampton) of the finite-element catenary, one component per span.
//!
//! The interface is every unknown at the interior supports (both wires' w and θ, a stitch
//! wire's w), and every unknown that the matrices couple directly to another span's (the
//! messenger's w at the two clamps of a stitch wire, joined by its chord spring); the interior of
//! span j is the other unknowns of the nodes strictly between its supports.
//! With u_B the interface unknowns, the interior is
//!
//!   u_I = Ψ u_B + Φ η,   Ψ = −K_II⁻¹ K_IB (constraint modes),   K_II Φ = M_II Φ Ω² (fixed-interface modes),
//!
//! Φ M_II-orthonormal and cut at the component cut-off. In q = (u_B, η₀, η₁, …) the reduced
//! stiffness is block diagonal (K_BB + Σ K_BI Ψ, then Ω² per span: the constraint modes are
//! K-orthogonal to the fixed-interface modes) and the reduced mass couples each span's η with its
//! two supports only: M_ηB = Φᵀ(M_IB + M_II Ψ). The line's modes are then the modes of that
//! reduced pair ([`Components::line_modes`]), and each is expanded back to every unknown.
use crate::catenary::fe::assembly::Csr;
use crate::catenary::fe::FeModel;
use crate::catenary::modal::model::try_eigenmodes;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// One span's component: its interior unknowns, the interface unknowns it touches, and its modes.
pub struct Component {
    /// Interior unknowns, increasing.
    pub interior: Vec<usize>,
    /// Interface unknowns it couples to, as positions in the line's interface list.
    pub interface: Vec<usize>,
    /// Constraint modes Ψ (interior × interface).
    pub psi: DMatrix<f64>,
    /// Fixed-interface modes Φ kept (interior × kept), M_II-orthonormal.
    pub phi: DMatrix<f64>,
    /// Their circular frequencies, rad/s.
    pub omega: Vec<f64>,
    /// Φᵀ(M_IB + M_II Ψ) (kept × interface).
    pub mass_coupling: DMatrix<f64>,
}

/// The line cut into components.
pub struct Components {
    /// Interface unknowns, in order.
    pub interface: Vec<usize>,
    pub spans: Vec<Component>,
    /// Reduced interface stiffness K_BB + Σ K_BI Ψ and mass (Guyan).
    pub interface_stiffness: DMatrix<f64>,
    pub interface_mass: DMatrix<f64>,
}

fn dense(a: &Csr, rows: &[usize], cols: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), cols.len(), |i, j| a.get(rows[i], cols[j]))
}

impl Components {
    /// The components of `fe`, each keeping its fixed-interface modes up to `cutoff_hz`.
    pub fn new(fe: &FeModel, cutoff_hz: f64) -> Result<Self, String> {
        let mesh = &fe.mesh;
        let supports = &mesh.support_nodes;
        // the span of every unknown (None: at a support)
        let mut span_of: Vec<Option<usize>> = vec![None; mesh.dofs];
        let mut span = 0usize;
        for node in 0..mesh.nodes() {
            let at_support = supports.get(span) == Some(&node);
            for d in mesh.node_dofs(node) {
                span_of[d] = if at_support { None } else { Some(span) };
            }
            if at_support {
                span += 1;
            }
        }
        let spans_n = supports.len() + 1;
        // unknowns coupled across a support join the interface
        for a in [&fe.stiffness, &fe.mass] {
            for r in 0..a.n {
                for &c in &a.col[a.row_ptr[r]..a.row_ptr[r + 1]] {
                    if let (Some(x), Some(y)) = (span_of[r], span_of[c]) {
                        if x != y {
                            span_of[r] = None;
                            span_of[c] = None;
                        }
                    }
                }
            }
        }
        let interface: Vec<usize> = (0..mesh.dofs).filter(|&d| span_of[d].is_none()).collect();
        let position = |dof: usize| interface.binary_search(&dof).expect("an interface unknown");
        let omega_max = 2.0 * std::f64::consts::PI * cutoff_hz;
        let mut interiors: Vec<Vec<usize>> = vec![Vec::new(); spans_n];
        for (d, s) in span_of.iter().enumerate() {
            if let Some(s) = s {
                interiors[*s].push(d);
            }
        }
        // each span's component and its share of the Guyan interface matrices (below)
        let parts: Vec<(Component, DMatrix<f64>, DMatrix<f64>)> = interiors
            .into_par_iter()
            .enumerate()
            .map(|(j, rows)| -> Result<(Component, DMatrix<f64>, DMatrix<f64>), String> {
                // the interface unknowns this span's interior touches
                let mut sides: Vec<usize> = Vec::new();
                for a in [&fe.stiffness, &fe.mass] {
                    for &r in &rows {
                        sides.extend(a.col[a.row_ptr[r]..a.row_ptr[r + 1]].iter().filter(|&&c| span_of[c].is_none()));
                    }
                }
                sides.sort_unstable();
                sides.dedup();
                let k_ii = dense(&fe.stiffness, &rows, &rows);
                let m_ii = dense(&fe.mass, &rows, &rows);
                let k_ib = dense(&fe.stiffness, &rows, &sides);
                let m_ib = dense(&fe.mass, &rows, &sides);
                let chol = k_ii.clone().cholesky().ok_or_else(|| format!("span {}: the interior stiffness is not positive definite", j + 1))?;
                let psi = -chol.solve(&k_ib);
                let (omega_all, shapes) = try_eigenmodes(&m_ii, &k_ii).map_err(|e| format!("span {}: {e}", j + 1))?;
                let kept = omega_all.iter().take_while(|&&w| w <= omega_max).count();
                let phi = shapes.columns(0, kept).into_owned();
                let mass_coupling = phi.transpose() * (&m_ib + &m_ii * &psi);
                let kb = k_ib.transpose() * &psi;
                let mp = psi.transpose() * &m_ib;
                let mb = &mp + mp.transpose() + psi.transpose() * (&m_ii * &psi);
                let c = Component { interior: rows, interface: sides.iter().map(|&d| position(d)).collect(), psi, phi, omega: omega_all[..kept].to_vec(), mass_coupling };
                Ok((c, kb, mb))
            })
            .collect::<Result<_, String>>()?;
        // Guyan interface matrices: K_BB + Σ K_BI Ψ, M_BB + Σ (Ψᵀ M_IB + M_BI Ψ + Ψᵀ M_II Ψ),
        // summed span by span in order.
        let nb = interface.len();
        let mut interface_stiffness = dense(&fe.stiffness, &interface, &interface);
        let mut interface_mass = dense(&fe.mass, &interface, &interface);
        let mut spans = Vec::with_capacity(parts.len());
        for (c, kb, mb) in parts {
            for (a, &pa) in c.interface.iter().enumerate() {
                for (b, &pb) in c.interface.iter().enumerate() {
                    interface_stiffness[(pa, pb)] += kb[(a, b)];
                    interface_mass[(pa, pb)] += mb[(a, b)];
                }
            }
            spans.push(c);
        }
        let sym = |m: &mut DMatrix<f64>| {
            for i in 0..nb {
                for j in 0..i {
                    let v = 0.5 * (m[(i, j)] + m[(j, i)]);
                    m[(i, j)] = v;
                    m[(j, i)] = v;
                }
            }
        };
        sym(&mut interface_stiffness);
        sym(&mut interface_mass);
        Ok(Components { interface, spans, interface_stiffness, interface_mass })
    }

    /// Size of the reduced coordinates q = (u_B, η₀, η₁, …).
    pub fn size(&self) -> usize {
        self.interface.len() + self.spans.iter().map(|c| c.omega.len()).sum::<usize>()
    }

    /// First reduced coordinate of each span's η.
    fn offsets(&self) -> Vec<usize> {
        let mut at = self.interface.len();
        self.spans
            .iter()
            .map(|c| {
                let o = at;
                at += c.omega.len();
                o
            })
            .collect()
    }

    /// The reduced mass and stiffness.
    pub fn reduced(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = self.size();
        let nb = self.interface.len();
        let mut m = DMatrix::zeros(n, n);
        let mut k = DMatrix::zeros(n, n);
        m.view_mut((0, 0), (nb, nb)).copy_from(&self.interface_mass);
        k.view_mut((0, 0), (nb, nb)).copy_from(&self.interface_stiffness);
        for (c, o) in self.spans.iter().zip(self.offsets()) {
            for (i, w) in c.omega.iter().enumerate() {
                m[(o + i, o + i)] = 1.0;
                k[(o + i, o + i)] = w * w;
                for (a, &p) in c.interface.iter().enumerate() {
                    m[(o + i, p)] = c.mass_coupling[(i, a)];
                    m[(p, o + i)] = c.mass_coupling[(i, a)];
                }
            }
        }
        (m, k)
    }

    /// The line's modes up to `cutoff_hz`: circular frequencies (ascending) and the shapes on
    /// every FE unknown, row-major (unknown × mode), M-orthonormal.
    pub fn line_modes(&self, dofs: usize, cutoff_hz: f64) -> Result<(Vec<f64>, Vec<f64>), String> {
        let (m, k) = self.reduced();
        let (omega_all, shapes) = try_eigenmodes(&m, &k)?;
        let kept = omega_all.iter().take_while(|&&w| w <= 2.0 * std::f64::consts::PI * cutoff_hz).count().max(1);
        let q = shapes.columns(0, kept);
        let nb = self.interface.len();
        let mut full = vec![0.0; dofs * kept];
        for (r, &dof) in self.interface.iter().enumerate() {
            for p in 0..kept {
                full[dof * kept + p] = q[(r, p)];
            }
        }
        let offsets = self.offsets();
        let parts: Vec<(&[usize], DMatrix<f64>)> = self
            .spans
            .par_iter()
            .zip(offsets)
            .map(|(c, o)| {
                let qb = DMatrix::from_fn(c.interface.len(), kept, |a, p| q[(c.interface[a], p)]);
                let qe = q.rows(o, c.omega.len());
                (&c.interior[..], &c.psi * qb + &c.phi * qe)
            })
            .collect();
        debug_assert!(nb <= dofs);
        for (rows, u) in parts {
            for (i, &dof) in rows.iter().enumerate() {
                for p in 0..kept {
                    full[dof * kept + p] = u[(i, p)];
                }
            }
        }
        Ok((omega_all[..kept].to_vec(), full))
    }
}
