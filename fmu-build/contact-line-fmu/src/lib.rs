//! The ContactLine FMU's shared library: the FMI 2.0 C API for the ContactLine adapter.
contactline::export_fmi2!(contactline::fmu::contact_line::ContactLine);
