//! Command-line front end: one file per subcommand, each with its clap `Args` and a `run`.
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod bench;
mod compare;
mod cosim;
mod frame;
mod montecarlo;
mod run;
mod static_cmd;
mod static_sections;
mod study;
mod validate;

#[derive(Parser)]
#[command(name = "contactline", version, about = "Pantograph–catenary dynamic interaction (sine-series catenary, multibody pantograph, EN 50318 statistics)")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Static state of the catenary: dropper forces and lengths, support forces, elasticity.
    Static(static_cmd::Args),
    /// The pantograph's main frame: working position (eq. 30), raising torque (eqs. 32–35), Table 4, equivalent lumped model.
    Frame(frame::Args),
    /// Coupled run of one or more pantographs (rigid roof or car bodies) under the catenary: EN 50317 contact-force statistics, CSV, plots.
    Run(run::Args),
    /// The same scenario with the modal and the finite-element catenary: every statistic side by side, exit 1 when σ differs beyond --tolerance.
    Compare(compare::Args),
    /// Rust co-simulation master: Pantograph.fmu + Catenary.fmu (FMI 2.0) over the default scenario, the statistics of `run`.
    Cosim(cosim::Args),
    /// Benchmark: µs per step of the default scenario and where the time goes; model build cold and warm.
    Bench(bench::Args),
    /// EN 50318:2002 validation of the two-mass pantograph at 250 and 300 km/h (on a reconstructed catenary).
    Validate(validate::Args),
    /// The paper's study: σ of the contact force per size parameter × ratio × speed, e (eq. 36), the paper's laws, Figs. 14, 16–18.
    Study(study::Args),
    /// Monte Carlo over random contact-wire geometry deviations (and tension / dropper-length tolerances): distribution of σ, F_max, F_min, contact loss.
    Montecarlo(montecarlo::Args),
}

/// The model cache options of every command that builds a catenary model.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct CacheArgs {
    /// Directory of the model cache (default: $XDG_CACHE_HOME/contactline, else ~/.cache/contactline).
    #[arg(long = "cache-dir", value_name = "DIR")]
    pub cache_dir: Option<std::path::PathBuf>,
    /// Build the catenary's reduced model anew: neither read nor write the cache.
    #[arg(long = "no-cache", conflicts_with = "cache_dir")]
    pub no_cache: bool,
}

impl CacheArgs {
    pub fn cache(&self) -> contactline::sim::ModelCache {
        contactline::sim::ModelCache::from_options(self.cache_dir.clone(), self.no_cache)
    }

    /// The catenary model of `spec`, through the cache; a note on stderr if the cache file was
    /// unusable or could not be written.
    pub fn build(
        &self,
        spec: &contactline::catenary::CatenarySpec,
        formulation: contactline::catenary::Formulation,
    ) -> anyhow::Result<std::sync::Arc<dyn contactline::catenary::CatenaryModel>> {
        let (m, outcome) = self.cache().build_model(spec, formulation)?;
        if let Some(n) = outcome.note() {
            eprintln!("note: {n}");
        }
        Ok(m)
    }
}

/// The command line, with negative numbers taken as values of the flags that take one
/// (`--speed-kmh -1` reaches the flag's own check, naming it, instead of clap's "unexpected
/// argument '-1'"; a value that is not a number, e.g. `-x`, is still not taken).
fn command() -> clap::Command {
    use clap::CommandFactory;
    fn negative(c: clap::Command) -> clap::Command {
        c.mut_args(|a| if a.get_num_args().is_some_and(|n| n.takes_values()) || a.get_action().takes_values() { a.allow_negative_numbers(true) } else { a })
            .mut_subcommands(negative)
    }
    negative(Cli::command())
}

pub fn main() -> ExitCode {
    use clap::FromArgMatches;
    let cli = Cli::from_arg_matches(&command().get_matches()).unwrap_or_else(|e| e.exit());
    let result = match cli.command {
        Command::Static(a) => static_cmd::run(a),
        Command::Frame(a) => frame::run(a),
        Command::Run(a) => run::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Cosim(a) => cosim::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Study(a) => study::run(a),
        Command::Montecarlo(a) => montecarlo::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
