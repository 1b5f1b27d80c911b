//! contactline: pantograph–catenary dynamic interaction after "Effect of Pantograph's Main
//! Structure on the Contact Quality in High-Speed Railway" (the paper).
//!
//! Layers, each knowing only the one below it:
//! - physics: [`catenary`], [`pantograph`], [`vehicle`] (car bodies, track), [`stats`] — no FMI,
//!   no terminal; they compute sines, exponentials and the like with [`math`] (the same bits on
//!   every machine);
//! - [`sim`]: scenarios, the in-process coupled run and the paper's study;
//! - [`fmi2`]: the generic FMI 2.0 co-simulation layer, and [`fmu`]: one small adapter per FMU;
//!   [`master`]: the importing side and the co-simulation master (loading .fmu files and
//!   coupling them), used by `contactline cosim`.
//! - output helpers: [`plot`] (PNG figures, embedded font) and [`csv_out`] (CSV, the `--out` directory);
//! - `fuzzing` (feature `fuzzing`, for the fuzz targets and the tests): the fuzz entry points.
pub mod catenary;
pub mod pantograph;
pub mod vehicle;
pub mod stats;
pub mod sim;
pub mod fmi2;
pub mod fmu;
pub mod master;
pub mod csv_out;
pub mod plot;
pub mod limits;
pub mod math;
#[cfg(feature = "fuzzing")]
pub mod fuzzing;
