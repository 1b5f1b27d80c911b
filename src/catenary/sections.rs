//! A line of tension sections side by side: each section is a catenary of its own (built by
//! any formulation from its own description, [`CatenarySpec::section_specs`]), placed at its
//! offset along the line. The sections share no wire: at an overlap two contact wires hang side
//! by side, and they meet only through the pantograph.
//!
//! - **Contact.** A strip meets every contact wire within its reach: each section whose wires
//!   span the strip's position solves its own penalty contact (one contact law per wire) for
//!   the same strip height, and the strip's force is the sum. Each wire's share is kept
//!   ([`CatenaryState::wire_contact_forces_n`]).
//! - **Heights.** The line's contact-wire height at x is the lowest of the wires there (the one
//!   a pantograph coming from below meets first).
//! - **Point forces** (a prescribed contact force, the Catenary FMU's force input) act on the
//!   lowest wire at their position.
//! - **Sections at rest.** A section that no contact or force has reached yet is at its static
//!   rest, where stepping leaves it (no load, no motion): it is not stepped until one reaches
//!   it. From then on it is stepped every step, so its vibration after a pantograph has passed
//!   is there for the next one.
use crate::catenary::line::layout::Layout;
use crate::catenary::line::sections::OverlapZone;
use crate::catenary::line::spec::{CatenarySpec, SpecError};
use crate::catenary::model::{CatenaryModel, CatenaryState, Formulation, PenaltyContact, PointForce};
use std::sync::Arc;

/// One tension section on the line.
pub struct Section {
    pub name: String,
    /// Where its x = 0 (its first anchor) lies on the line, m.
    pub offset_m: f64,
    pub model: Arc<dyn CatenaryModel>,
}

impl Section {
    /// The line's x lies strictly between the section's anchors.
    fn covers(&self, x_m: f64) -> bool {
        let local = x_m - self.offset_m;
        local > 0.0 && local < self.model.layout().length_m
    }
}

/// The line's tension sections, built once.
pub struct SectionedModel {
    /// The whole line: its spans and supports (the wires' data are the top level's, each
    /// section's own are in its model).
    layout: Layout,
    pub sections: Vec<Section>,
    /// Every section's interior supports along the line, by position (a shared support of an
    /// overlap once per section): the line's x and (section, the section's own index).
    support_x: Vec<f64>,
    support_of: Vec<(usize, usize)>,
    pub overlaps: Vec<OverlapZone>,
}

impl SectionedModel {
    /// Build every tension section of `spec` with `build`, side by side on the machine's cores
    /// (errors name the field of the line's description, the section in the message; the first
    /// section's error is the one returned).
    pub fn new<E: Send>(spec: &CatenarySpec, build: impl Fn(&CatenarySpec) -> Result<Arc<dyn CatenaryModel>, E> + Sync, wrap: impl Fn(SpecError) -> E) -> Result<Self, E> {
        use rayon::prelude::*;
        let specs = spec.section_specs().map_err(&wrap)?;
        let models: Vec<Result<Arc<dyn CatenaryModel>, E>> = specs.par_iter().map(|s| build(&s.spec)).collect();
        let mut sections = Vec::with_capacity(specs.len());
        for (s, m) in specs.into_iter().zip(models) {
            sections.push(Section { name: s.name, offset_m: s.offset_m, model: m? });
        }
        let formulation = sections[0].model.formulation();
        debug_assert!(sections.iter().all(|s| s.model.formulation() == formulation));
        let mut supports: Vec<(f64, (usize, usize))> = Vec::new();
        for (k, s) in sections.iter().enumerate() {
            supports.extend(s.model.support_x_m().iter().enumerate().map(|(j, &x)| (x + s.offset_m, (k, j))));
        }
        supports.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        Ok(SectionedModel {
            layout: Layout::new(spec),
            support_x: supports.iter().map(|s| s.0).collect(),
            support_of: supports.iter().map(|s| s.1).collect(),
            overlaps: spec.overlap_zones(),
            sections,
        })
    }

    /// The sections whose wires span x, in order.
    fn covering(&self, x_m: f64) -> impl Iterator<Item = (usize, &Section)> {
        self.sections.iter().enumerate().filter(move |(_, s)| s.covers(x_m))
    }
}

/// The lowest of `heights` (the wire a pantograph meets), with its section.
fn lowest(heights: impl Iterator<Item = (usize, f64)>) -> Option<(usize, f64)> {
    heights.fold(None, |best, (k, h)| match best {
        Some((_, b)) if b <= h => best,
        _ => Some((k, h)),
    })
}

impl CatenaryModel for SectionedModel {
    fn formulation(&self) -> Formulation {
        self.sections[0].model.formulation()
    }

    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn dofs(&self) -> usize {
        self.sections.iter().map(|s| s.model.dofs()).sum()
    }

    fn support_x_m(&self) -> &[f64] {
        &self.support_x
    }

    fn static_height_m(&self, x_m: f64) -> f64 {
        lowest(self.covering(x_m).map(|(k, s)| (k, s.model.static_height_m(x_m - s.offset_m)))).map_or(0.0, |(_, h)| h)
    }

    /// The first section's: where the train starts.
    fn loaded_mean_height_m(&self, uplift_n: f64) -> f64 {
        self.sections[0].model.loaded_mean_height_m(uplift_n)
    }

    /// The slowest of the sections' contact wires.
    fn contact_wave_speed_m_per_s(&self) -> f64 {
        self.sections.iter().map(|s| s.model.contact_wave_speed_m_per_s()).fold(f64::INFINITY, f64::min)
    }

    fn start(self: Arc<Self>) -> Box<dyn CatenaryState> {
        let states = self.sections.iter().map(|s| s.model.clone().start()).collect();
        let n = self.sections.len();
        Box::new(SectionedState {
            model: self,
            states,
            awake: vec![false; n],
            local_contacts: vec![Vec::new(); n],
            local_forces: vec![Vec::new(); n],
            local_index: vec![Vec::new(); n],
            contact_forces: Vec::new(),
            contact_heights: Vec::new(),
            wire_forces: Vec::new(),
        })
    }
}

/// The tension sections in time.
#[derive(Clone)]
pub struct SectionedState {
    model: Arc<SectionedModel>,
    states: Vec<Box<dyn CatenaryState>>,
    /// Reached by a contact or a force (stepped from then on).
    awake: Vec<bool>,
    local_contacts: Vec<Vec<PenaltyContact>>,
    local_forces: Vec<Vec<PointForce>>,
    /// Index of each local contact among the step's contacts.
    local_index: Vec<Vec<usize>>,
    contact_forces: Vec<f64>,
    contact_heights: Vec<f64>,
    /// Force of contact i on section k's wire at [i × sections + k], N.
    wire_forces: Vec<f64>,
}

impl SectionedState {
    /// The section states, in order along the line.
    pub fn sections(&self) -> &[Box<dyn CatenaryState>] {
        &self.states
    }

    /// Hand each point force to the lowest wire at its position (the static heights when
    /// `settled`, else the present ones), in the section's coordinates.
    fn route_forces(&mut self, forces: &[PointForce], settled: bool) {
        let m = Arc::clone(&self.model);
        self.local_forces.iter_mut().for_each(Vec::clear);
        for f in forces {
            let at = lowest(m.covering(f.x_m).map(|(k, s)| {
                let x = f.x_m - s.offset_m;
                (k, if settled { s.model.static_height_m(x) } else { self.states[k].height_m(x) })
            }));
            if let Some((k, _)) = at {
                self.local_forces[k].push(PointForce { x_m: f.x_m - m.sections[k].offset_m, ..*f });
            }
        }
    }
}

impl CatenaryState for SectionedState {
    fn step_with_contacts(&mut self, dt: f64, forces: &[PointForce], contacts: &[PenaltyContact]) -> &[f64] {
        let m = Arc::clone(&self.model);
        let ns = m.sections.len();
        self.route_forces(forces, false);
        for k in 0..ns {
            self.local_contacts[k].clear();
            self.local_index[k].clear();
        }
        for (i, c) in contacts.iter().enumerate() {
            for (k, s) in m.covering(c.x_m) {
                self.local_contacts[k].push(PenaltyContact { x_m: c.x_m - s.offset_m, ..*c });
                self.local_index[k].push(i);
            }
        }
        self.contact_forces.clear();
        self.contact_forces.resize(contacts.len(), 0.0);
        self.wire_forces.clear();
        self.wire_forces.resize(contacts.len() * ns, 0.0);
        self.contact_heights.clear();
        self.contact_heights.resize(contacts.len(), f64::INFINITY);
        for k in 0..ns {
            self.awake[k] |= !self.local_contacts[k].is_empty() || !self.local_forces[k].is_empty();
            if !self.awake[k] {
                continue;
            }
            let state = &mut self.states[k];
            let f = state.step_with_contacts(dt, &self.local_forces[k], &self.local_contacts[k]);
            for (&i, &fi) in self.local_index[k].iter().zip(f) {
                self.contact_forces[i] += fi;
                self.wire_forces[i * ns + k] = fi;
            }
            for (&i, &h) in self.local_index[k].iter().zip(state.contact_heights_m()) {
                self.contact_heights[i] = self.contact_heights[i].min(h);
            }
        }
        for (h, c) in self.contact_heights.iter_mut().zip(contacts) {
            if !h.is_finite() {
                *h = self.model.static_height_m(c.x_m);
            }
        }
        &self.contact_forces
    }

    fn settle(&mut self, forces: &[PointForce], speed_m_per_s: f64) {
        self.route_forces(forces, true);
        for (k, state) in self.states.iter_mut().enumerate() {
            state.settle(&self.local_forces[k], speed_m_per_s);
            self.awake[k] = !self.local_forces[k].is_empty();
        }
        self.contact_forces = forces.iter().map(|f| f.force_n).collect();
        self.contact_heights = forces.iter().map(|f| self.height_m(f.x_m)).collect();
        let ns = self.states.len();
        self.wire_forces = vec![0.0; forces.len() * ns];
    }

    fn height_m(&self, x_m: f64) -> f64 {
        lowest(self.model.covering(x_m).map(|(k, s)| (k, self.states[k].height_m(x_m - s.offset_m)))).map_or(0.0, |(_, h)| h)
    }

    fn support_uplift_at_m(&self, s: usize) -> f64 {
        let (k, j) = self.model.support_of[s];
        self.states[k].support_uplift_at_m(j)
    }

    fn contact_forces_n(&self) -> &[f64] {
        &self.contact_forces
    }

    fn contact_heights_m(&self) -> &[f64] {
        &self.contact_heights
    }

    fn contact_wires(&self) -> usize {
        self.states.len()
    }

    fn wire_contact_forces_n(&self) -> &[f64] {
        &self.wire_forces
    }

    fn slack_droppers(&self) -> usize {
        self.states.iter().map(|s| s.slack_droppers()).sum()
    }

    fn set_tension_only(&mut self, on: bool) {
        self.states.iter_mut().for_each(|s| s.set_tension_only(on));
    }

    fn set_check_mode(&mut self, mode: crate::catenary::CheckMode) {
        self.states.iter_mut().for_each(|s| s.set_check_mode(mode));
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }

    /// [sections, awake flags…, then per section: its state's length and the state;
    /// the last step's contact forces, heights and wire shares (count, values)].
    fn state(&self) -> Vec<f64> {
        let mut s = vec![self.states.len() as f64];
        s.extend(self.awake.iter().map(|&a| f64::from(u8::from(a))));
        for st in &self.states {
            let own = st.state();
            s.push(own.len() as f64);
            s.extend(own);
        }
        for v in [&self.contact_forces, &self.contact_heights, &self.wire_forces] {
            s.push(v.len() as f64);
            s.extend(v.iter());
        }
        s
    }

    fn restore(&mut self, s: &[f64]) -> Result<(), String> {
        let ns = self.states.len();
        let mut at = 0usize;
        let mut take = |n: usize| -> Result<&[f64], String> {
            let part = s.get(at..at + n).ok_or_else(|| format!("the state of the tension sections is cut short at value {at} (of {})", s.len()))?;
            at += n;
            Ok(part)
        };
        let count = |v: f64| -> Result<usize, String> {
            if v >= 0.0 && v.fract() == 0.0 && v <= s.len() as f64 {
                Ok(v as usize)
            } else {
                Err(format!("the state of the tension sections holds a bad count {v}"))
            }
        };
        if take(1)?[0] != ns as f64 {
            return Err(format!("the state is of a line of {} tension sections, this one has {ns}", s[0]));
        }
        let awake: Vec<bool> = take(ns)?.iter().map(|&a| a != 0.0).collect();
        let mut parts = Vec::with_capacity(ns);
        for _ in 0..ns {
            let n = count(take(1)?[0])?;
            parts.push(take(n)?.to_vec());
        }
        let mut tail = Vec::with_capacity(3);
        for _ in 0..3 {
            let n = count(take(1)?[0])?;
            tail.push(take(n)?.to_vec());
        }
        if at != s.len() {
            return Err(format!("the state of the tension sections has {} values too many", s.len() - at));
        }
        // every section or none: a refused part leaves the state as it was
        let mut states = self.states.clone();
        for (st, p) in states.iter_mut().zip(&parts) {
            st.restore(p)?;
        }
        self.states = states;
        self.awake = awake;
        let mut tail = tail.into_iter();
        self.contact_forces = tail.next().unwrap_or_default();
        self.contact_heights = tail.next().unwrap_or_default();
        self.wire_forces = tail.next().unwrap_or_default();
        Ok(())
    }

    fn clone_box(&self) -> Box<dyn CatenaryState> {
        Box::new(self.clone())
    }
}
