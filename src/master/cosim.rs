//! The co-simulation master: loads Pantograph.fmu and Catenary.fmu through [`super::import`],
//! wires every output to the input of the same name of the other FMU (as `scripts/cosim.py`
//! does with fmpy) and steps them with a fixed communication step.
//!
//! Start: in initialization mode the values are exchanged `init_passes` times; each exchange is
//! one iteration of the joint static equilibrium (start `equilibrium`, the FMUs' default), or the
//! FMUs start each in its own static state (start `at-rest`).
//!
//! Couplings ([`Coupling`]):
//! - Gauss–Seidel (default): per step the pantograph advances, then the catenary with its new
//!   outputs (`catenary_first`: the other way round); the Pantograph FMU applies the run's
//!   predictor–corrector itself.
//! - Jacobi (libcosim's fixed-step algorithm, `scripts/cosim_libcosim.py`): both advance from the
//!   same communication point with each other's outputs of the last step.
//! - rollback: the master's predictor–corrector (the pantograph's `coupling` = plain; its state
//!   saved, its step redone under the mean of the old and new forces).
//!
//! `ns_clock` takes libcosim's clock as well: communication points are whole nanoseconds, each
//! converted to seconds (tᵢ = i·step_ns/10⁹), and the step passed to fmi2DoStep is tᵢ₊₁ − tᵢ,
//! which differs from `step_s` by an ulp now and then. Jacobi with the ns clock reproduces
//! libcosim's run bit for bit.
use super::import::{Fmu, Instance};
use anyhow::Context;
use std::path::PathBuf;
use std::time::Instant;

/// How the master couples the two FMUs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coupling {
    GaussSeidel,
    Jacobi,
    Rollback,
}

impl Coupling {
    pub const NAMES: [&'static str; 3] = ["gauss-seidel", "jacobi", "rollback"];
}

impl std::str::FromStr for Coupling {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "gauss-seidel" => Ok(Coupling::GaussSeidel),
            "jacobi" => Ok(Coupling::Jacobi),
            "rollback" => Ok(Coupling::Rollback),
            _ => Err(format!("unknown coupling `{s}` (known: {})", Coupling::NAMES.join(", "))),
        }
    }
}

/// The order of each exchange of values in initialization mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitOrder {
    /// The pantograph's outputs to the catenary, then back.
    GaussSeidel,
    /// Both FMUs' outputs read, then both set (libcosim's initialization, with 2 passes).
    Jacobi,
}

/// One co-simulation of the two FMUs.
#[derive(Clone, Debug)]
pub struct Setup {
    /// Directory holding Pantograph.fmu and Catenary.fmu.
    pub fmus: PathBuf,
    pub coupling: Coupling,
    /// Gauss–Seidel with the catenary first.
    pub catenary_first: bool,
    /// The FMUs' `start` parameter: `equilibrium` or `at-rest`.
    pub start: String,
    pub speed_kmh: f64,
    /// Communication step, s.
    pub step_s: f64,
    /// libcosim's nanosecond clock.
    pub ns_clock: bool,
    /// Communication steps to take.
    pub steps: usize,
    pub init_passes: usize,
    pub init_order: InitOrder,
    /// Where the Catenary FMU must start, m (the scenario the result is compared with).
    pub start_position_m: f64,
}

/// What the master records: one sample per communication step, after it.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub time_s: Vec<f64>,
    pub position_m: Vec<f64>,
    pub strip_force_n: [Vec<f64>; 2],
    pub total_force_n: Vec<f64>,
    /// The Catenary FMU's largest support uplift over the whole line, m.
    pub uplift_max_m: f64,
    /// Wall time of the stepping, s.
    pub wall_s: f64,
    /// The FMUs loaded.
    pub pantograph_fmu: PathBuf,
    pub catenary_fmu: PathBuf,
}

/// Run the co-simulation `s`.
pub fn cosimulate(s: &Setup) -> anyhow::Result<Trace> {
    let h = s.step_s;
    let step_ns = (h * 1e9).round();
    if s.ns_clock && (step_ns * 1e-9 - h).abs() > 1e-15 * h {
        anyhow::bail!("ns clock: the step {h} s is not a whole number of nanoseconds");
    }
    // Communication point and step size of step i, s.
    let clock = |i: usize| -> (f64, f64) {
        if s.ns_clock {
            let t = (i as f64 * step_ns) / 1e9;
            (t, ((i + 1) as f64 * step_ns) / 1e9 - t)
        } else {
            (i as f64 * h, h)
        }
    };

    let pan_fmu = Fmu::open(s.fmus.join("Pantograph.fmu")).context("Pantograph FMU")?;
    let cat_fmu = Fmu::open(s.fmus.join("Catenary.fmu")).context("Catenary FMU")?;
    let p_force = pan_fmu.vrs(["strip1_contact_force_n", "strip2_contact_force_n"])?;
    let c_start = cat_fmu.vr("start_position_m")?;
    let c_force = cat_fmu.vrs(["strip1_contact_force_n", "strip2_contact_force_n"])?;
    let c_position = cat_fmu.vr("position_m")?;
    let c_uplift_max = cat_fmu.vr("max_support_uplift_m")?;
    let (p2c, c2p) = (pan_fmu.links_to(&cat_fmu), cat_fmu.links_to(&pan_fmu));

    // Instances borrow their FMUs: they are freed before the libraries are unloaded.
    let mut pan = pan_fmu.instantiate("pantograph", false)?;
    let mut cat = cat_fmu.instantiate("catenary", false)?;
    for (inst, f) in [(&mut pan, &pan_fmu), (&mut cat, &cat_fmu)] {
        inst.setup_experiment(0.0, None)?;
        inst.set_string(f.vr("start")?, &s.start)?;
        // the pantograph's uplift follows its speed input (EN 50367, as `contactline run`)
        inst.set_real(&[f.vr("speed_kmh")?], &[s.speed_kmh])?;
    }
    if s.coupling == Coupling::Rollback {
        pan.set_string(pan_fmu.vr("coupling")?, "plain")?;
    }
    for inst in [&mut pan, &mut cat] {
        inst.enter_initialization_mode()?;
    }
    for _ in 0..s.init_passes {
        match s.init_order {
            InitOrder::Jacobi => {
                let to_cat = outputs(&pan, &p2c)?;
                let to_pan = outputs(&cat, &c2p)?;
                set_inputs(&mut cat, &p2c, &to_cat)?;
                set_inputs(&mut pan, &c2p, &to_pan)?;
            }
            InitOrder::GaussSeidel => {
                exchange(&pan, &mut cat, &p2c)?;
                exchange(&cat, &mut pan, &c2p)?;
            }
        }
    }
    for inst in [&mut pan, &mut cat] {
        inst.exit_initialization_mode()?;
    }
    let [start] = cat.get_reals(&[c_start])?;
    if start != s.start_position_m {
        anyhow::bail!("the Catenary FMU starts at {start} m, the scenario at {} m", s.start_position_m);
    }

    let mut rec = Trace { pantograph_fmu: pan_fmu.path().to_path_buf(), catenary_fmu: cat_fmu.path().to_path_buf(), ..Default::default() };
    let t0 = Instant::now();
    for i in 0..s.steps {
        let (t, hi) = clock(i);
        match s.coupling {
            Coupling::Jacobi => {
                exchange(&pan, &mut cat, &p2c)?;
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
                cat.do_step(t, hi)?;
            }
            Coupling::GaussSeidel if s.catenary_first => {
                exchange(&pan, &mut cat, &p2c)?;
                cat.do_step(t, hi)?;
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
            }
            Coupling::GaussSeidel => {
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
                exchange(&pan, &mut cat, &p2c)?;
                cat.do_step(t, hi)?;
            }
            Coupling::Rollback => {
                // The master's predictor–corrector: predict the strips under the last forces,
                // solve the contact, then redo the pantograph's step under the mean force.
                let old = cat.get_reals(&c_force)?;
                pan.save_state()?;
                exchange(&cat, &mut pan, &c2p)?;
                pan.do_step(t, hi)?;
                exchange(&pan, &mut cat, &p2c)?;
                cat.do_step(t, hi)?;
                let new = cat.get_reals(&c_force)?;
                pan.restore_state()?;
                pan.set_real(&p_force, &[0.5 * (old[0] + new[0]), 0.5 * (old[1] + new[1])])?;
                pan.do_step(t, hi)?;
            }
        }
        let [x] = cat.get_reals(&[c_position])?;
        let forces = cat.get_reals(&c_force)?;
        rec.time_s.push(t + hi);
        rec.position_m.push(x);
        rec.strip_force_n[0].push(forces[0]);
        rec.strip_force_n[1].push(forces[1]);
        rec.total_force_n.push(forces[0] + forces[1]);
    }
    rec.wall_s = t0.elapsed().as_secs_f64();
    let [uplift_max_m] = cat.get_reals(&[c_uplift_max])?;
    rec.uplift_max_m = uplift_max_m;
    pan.terminate()?;
    cat.terminate()?;
    Ok(rec)
}

/// Copies the outputs of `from` to the inputs of `to` along `links` (value-reference pairs).
fn exchange(from: &Instance<'_>, to: &mut Instance<'_>, links: &[(u32, u32)]) -> anyhow::Result<()> {
    let values = outputs(from, links)?;
    set_inputs(to, links, &values)
}

/// The values of the outputs of `links` (their first value references) in `from`.
fn outputs(from: &Instance<'_>, links: &[(u32, u32)]) -> anyhow::Result<Vec<f64>> {
    let src: Vec<u32> = links.iter().map(|l| l.0).collect();
    let mut values = vec![0.0; src.len()];
    if !src.is_empty() {
        from.get_real(&src, &mut values)?;
    }
    Ok(values)
}

/// Sets the inputs of `links` (their second value references) in `to`.
fn set_inputs(to: &mut Instance<'_>, links: &[(u32, u32)], values: &[f64]) -> anyhow::Result<()> {
    let dst: Vec<u32> = links.iter().map(|l| l.1).collect();
    if !dst.is_empty() {
        to.set_real(&dst, values)?;
    }
    Ok(())
}
