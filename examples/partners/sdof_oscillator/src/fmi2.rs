//! The few FMI 2.0 C types this FMU needs (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

use std::ffi::{c_char, c_int, c_uint, c_void};

/// `fmi2Component`: a boxed [`crate::instance::Instance`].
pub type Component = *mut c_void;
/// `fmi2FMUstate`: a boxed [`crate::instance::Saved`].
pub type FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type ValueReference = c_uint;
/// `fmi2Boolean` (0 false, otherwise true).
pub type Boolean = c_int;
/// `fmi2String`.
pub type FmiString = *const c_char;
/// `fmi2Type` / `fmi2StatusKind` as plain ints (an out-of-range value must not be UB).
pub type Kind = c_int;
/// `fmi2CoSimulation`.
pub const CO_SIMULATION: Kind = 1;
/// `fmi2LastSuccessfulTime` (an `fmi2StatusKind`).
pub const LAST_SUCCESSFUL_TIME: Kind = 2;
/// `fmi2Terminated` (an `fmi2StatusKind`).
pub const TERMINATED: Kind = 3;

/// `fmi2Status`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// fmi2OK
    Ok = 0,
    /// fmi2Warning
    Warning = 1,
    /// fmi2Discard
    Discard = 2,
    /// fmi2Error
    Error = 3,
    /// fmi2Fatal
    Fatal = 4,
    /// fmi2Pending
    Pending = 5,
}

/// `fmi2CallbackLogger` (printf-style: always called with `"%s"` and the message).
pub type Logger = unsafe extern "C" fn(*mut c_void, FmiString, Status, FmiString, FmiString, ...);

/// `fmi2CallbackFunctions`; the pointers are `Option` so that a null is representable. Only
/// the logger is used (memory comes from Rust's allocator, doStep is synchronous).
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Callbacks {
    /// Logger (may be null).
    pub logger: Option<Logger>,
    /// allocateMemory (unused).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (unused).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    /// Passed back to the logger.
    pub component_environment: *mut c_void,
}
