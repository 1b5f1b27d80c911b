//! The TrainBody FMU's shared library: the FMI 2.0 C API for the TrainBody adapter.
contactline::export_fmi2!(contactline::fmu::train_body::TrainBody);
