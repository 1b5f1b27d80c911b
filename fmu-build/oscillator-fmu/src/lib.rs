//! The Oscillator test FMU's shared library (the FMI layer's test model).
contactline::export_fmi2!(contactline::fmu::oscillator::Oscillator);
