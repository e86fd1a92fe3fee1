//! The FMI 2.0 C types, from the shared crate `fmi2-abi` (`fmu/fmi2-abi/`).

pub use fmi2_abi::*;
