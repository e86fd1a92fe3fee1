//! The FMI 2.0 C types this FMU needs, from the shared crate `fmi2-abi`, under short names.

pub use fmi2_abi::{
    Fmi2Boolean as Boolean, Fmi2CallbackFunctions as Callbacks, Fmi2CallbackLogger as Logger,
    Fmi2Component as Component, Fmi2FmuState as FmuState, Fmi2Status as Status,
    Fmi2String as FmiString, Fmi2Type as Kind, Fmi2ValueReference as ValueReference,
    FMI2_CO_SIMULATION as CO_SIMULATION, FMI2_LAST_SUCCESSFUL_TIME as LAST_SUCCESSFUL_TIME,
    FMI2_TERMINATED as TERMINATED,
};
