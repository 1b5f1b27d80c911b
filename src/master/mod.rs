//! The importing side of FMI 2.0 and a co-simulation master, in Rust: what `contactline cosim`
//! uses to load Pantograph.fmu and Catenary.fmu and couple them as any FMI master would.
//! - [`import`]: an .fmu opened, its library loaded, instances driven through the C ABI;
//! - [`cosim`]: the master loop (Gauss–Seidel, Jacobi or rollback), wiring outputs to inputs of
//!   the same name.
pub mod cosim;
pub mod import;
