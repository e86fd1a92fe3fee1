//! `sdof-oscillator`: `SdofOscillator.fmu`, an FMI 2.0 co-simulation FMU of a
//! single-degree-of-freedom oscillator, a partner for the ice-induced-vibration examples: a
//! compliant pile (modal mass m [kg], natural frequency f_n [Hz], damping ratio ζ) on a
//! carriage that moves at a constant velocity through the ice (ice-tank style).
//!
//! `fmi2DoStep` advances m x'' + c x' + k x = F, with the input force held over the step, by
//! its exact closed-form solution ([`model::Params::step`]), so any communication step size
//! is exact. The variables are [`instance::VARIABLES`], mirrored by `modelDescription.xml`
//! (checked by a test). Every export checks its pointers, catches panics and checks the
//! state machine (a wrong call → fmi2Error and a log message).

#![allow(clippy::missing_safety_doc)]

pub mod fmi2;
pub mod instance;
pub mod model;

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi2::*;
use instance::{Instance, ModelState, Saved, GUID};

/// Runs `f` on the instance behind `c`; a panic → the error state, a log message, fmi2Error.
unsafe fn with_instance(
    c: Component,
    function: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    let p = c as *mut Instance;
    if p.is_null() {
        return Status::Error;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *p))) {
        Ok(s) => s,
        Err(_) => (*p).fail(&format!("{function}: internal error (panic)")),
    }
}

/// A slice from an FMI (pointer, count) pair; `None` (and a log message) for a null pointer.
unsafe fn slice<'a, T>(i: &Instance, p: *const T, n: usize) -> Option<&'a [T]> {
    match n {
        0 => Some(&[]),
        _ if p.is_null() => {
            i.error("null array argument");
            None
        }
        _ => Some(std::slice::from_raw_parts(p, n)),
    }
}

/// Stores `saved` in `*state`, allocating it when `*state` is null.
unsafe fn put_state(state: *mut FmuState, saved: Saved) {
    match ((*state) as *mut Saved).as_mut() {
        Some(s) => *s = saved,
        None => *state = Box::into_raw(Box::new(saved)) as FmuState,
    }
}

/// `fmi2*` exports on an instance: `fn name(inst, args...) body` becomes
/// `extern "C" fn name(c: fmi2Component, args...) -> fmi2Status` that runs `body` through
/// [`with_instance`].
macro_rules! exports {
    ($(fn $name:ident($i:ident $(, $arg:ident: $ty:ty)*) $body:block)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Component $(, $arg: $ty)*) -> Status {
            with_instance(c, stringify!($name), |$i| $body)
        }
    )*};
}

/// Exports that are not provided: fmi2Error and a log message.
macro_rules! unsupported {
    ($($name:ident($($ty:ty),*): $why:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Component $(, _: $ty)*) -> Status {
            with_instance(c, stringify!($name), |i| {
                i.error(concat!(stringify!($name), ": ", $why))
            })
        }
    )*};
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: co-simulation only, the GUID must be [`GUID`]; null on failure.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: FmiString,
    fmu_type: Kind,
    guid: FmiString,
    _resource_location: FmiString,
    functions: *const Callbacks,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        let name = match instance_name.is_null() {
            true => "SdofOscillator".into(),
            false => CStr::from_ptr(instance_name).to_string_lossy().into_owned(),
        };
        let inst = Instance::new(&name, functions.as_ref().copied(), logging_on != 0);
        let guid = (!guid.is_null()).then(|| CStr::from_ptr(guid).to_string_lossy());
        if fmu_type != CO_SIMULATION {
            inst.error("fmi2Instantiate: SdofOscillator supports co-simulation only");
        } else if guid.as_deref() != Some(GUID) {
            inst.error(&format!(
                "fmi2Instantiate: GUID {guid:?} is not the FMU's {GUID}"
            ));
        } else {
            return Box::into_raw(Box::new(inst)) as Component;
        }
        std::ptr::null_mut()
    }));
    made.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    if !c.is_null() {
        let _ = catch_unwind(|| drop(Box::from_raw(c as *mut Instance)));
    }
}

exports! {
    fn fmi2SetDebugLogging(i, on: Boolean, _n: usize, _categories: *const FmiString) {
        i.set_debug_logging(on != 0);
        Status::Ok
    }
    fn fmi2SetupExperiment(
        i, _tol_defined: Boolean, _tol: f64, start: f64, _stop_defined: Boolean, _stop: f64
    ) {
        i.setup_experiment(start)
    }
    fn fmi2EnterInitializationMode(i) { i.enter_initialization() }
    fn fmi2ExitInitializationMode(i) { i.exit_initialization() }
    fn fmi2Terminate(i) { i.terminate() }
    fn fmi2Reset(i) { i.reset() }
    fn fmi2DoStep(i, current: f64, h: f64, _no_set_prior_state: Boolean) {
        i.do_step(current, h)
    }

    fn fmi2GetReal(i, vr: *const ValueReference, n: usize, value: *mut f64) {
        match (slice(i, vr, n), slice(i, value, n)) {
            (Some(vr), Some(_)) => i.get_real(vr, std::slice::from_raw_parts_mut(value, n)),
            _ => Status::Error,
        }
    }
    fn fmi2SetReal(i, vr: *const ValueReference, n: usize, value: *const f64) {
        match (slice(i, vr, n), slice(i, value, n)) {
            (Some(vr), Some(value)) => i.set_real(vr, value),
            _ => Status::Error,
        }
    }

    fn fmi2GetFMUstate(i, state: *mut FmuState) {
        if state.is_null() {
            return i.error("fmi2GetFMUstate: null FMUstate pointer");
        }
        put_state(state, i.save());
        Status::Ok
    }
    fn fmi2SetFMUstate(i, state: FmuState) {
        match (state as *const Saved).as_ref() {
            Some(s) => {
                i.restore(s);
                Status::Ok
            }
            None => i.error("fmi2SetFMUstate: null FMUstate"),
        }
    }
    fn fmi2FreeFMUstate(_i, state: *mut FmuState) {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw((*state) as *mut Saved));
            *state = std::ptr::null_mut();
        }
        Status::Ok
    }
    fn fmi2SerializedFMUstateSize(i, state: FmuState, size: *mut usize) {
        match ((state as *const Saved).as_ref(), size.as_mut()) {
            (Some(s), Some(size)) => {
                *size = s.serialize().len();
                Status::Ok
            }
            _ => i.error("fmi2SerializedFMUstateSize: null argument"),
        }
    }
    fn fmi2SerializeFMUstate(i, state: FmuState, bytes: *mut c_char, size: usize) {
        let Some(s) = (state as *const Saved).as_ref().filter(|_| !bytes.is_null()) else {
            return i.error("fmi2SerializeFMUstate: null argument");
        };
        let b = s.serialize();
        if b.len() > size {
            let m = format!("fmi2SerializeFMUstate: buffer of {size} bytes, {} needed", b.len());
            return i.error(&m);
        }
        std::ptr::copy_nonoverlapping(b.as_ptr(), bytes as *mut u8, b.len());
        Status::Ok
    }
    fn fmi2DeSerializeFMUstate(i, bytes: *const c_char, size: usize, state: *mut FmuState) {
        if bytes.is_null() || state.is_null() {
            return i.error("fmi2DeSerializeFMUstate: null argument");
        }
        match Saved::deserialize(std::slice::from_raw_parts(bytes as *const u8, size)) {
            Ok(saved) => {
                put_state(state, saved);
                Status::Ok
            }
            Err(e) => i.error(&format!("fmi2DeSerializeFMUstate: {e}")),
        }
    }

    fn fmi2GetStatus(i, _kind: Kind, _value: *mut Status) {
        i.log(Status::Discard, "fmi2GetStatus: doStep is synchronous, no status is pending");
        Status::Discard
    }
    fn fmi2GetRealStatus(i, kind: Kind, value: *mut f64) {
        match value.as_mut() {
            Some(v) if kind == LAST_SUCCESSFUL_TIME => {
                *v = i.time();
                Status::Ok
            }
            Some(_) => Status::Discard,
            None => i.error("fmi2GetRealStatus: null argument"),
        }
    }
    fn fmi2GetIntegerStatus(_i, _kind: Kind, _value: *mut i32) { Status::Discard }
    fn fmi2GetBooleanStatus(i, kind: Kind, value: *mut Boolean) {
        match value.as_mut() {
            Some(v) if kind == TERMINATED => {
                *v = 0;
                Status::Ok
            }
            Some(_) => Status::Discard,
            None => i.error("fmi2GetBooleanStatus: null argument"),
        }
    }
    fn fmi2GetStringStatus(_i, _kind: Kind, _value: *mut FmiString) { Status::Discard }
}

unsupported! {
    fmi2GetDirectionalDerivative(
        *const ValueReference, usize, *const ValueReference, usize, *const f64, *mut f64
    ): "not provided (providesDirectionalDerivative=false)";
    fmi2SetRealInputDerivatives(*const ValueReference, usize, *const i32, *const f64):
        "not supported (canInterpolateInputs=false)";
    fmi2GetRealOutputDerivatives(*const ValueReference, usize, *const i32, *mut f64):
        "not supported (maxOutputDerivativeOrder=0)";
    fmi2CancelStep(): "doStep is synchronous, there is no step to cancel";
}

/// The FMU has only Real variables: another type's get/set of n > 0 values is an error.
macro_rules! no_variables {
    ($($name:ident($ty:ty);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: Component,
            _vr: *const ValueReference,
            n: usize,
            _value: $ty,
        ) -> Status {
            with_instance(c, stringify!($name), |i| match n {
                0 => Status::Ok,
                _ => i.error(concat!(stringify!($name), ": SdofOscillator has only Real variables")),
            })
        }
    )*};
}

no_variables! {
    fmi2GetInteger(*mut i32);
    fmi2SetInteger(*const i32);
    fmi2GetBoolean(*mut Boolean);
    fmi2SetBoolean(*const Boolean);
    fmi2GetString(*mut FmiString);
    fmi2SetString(*const FmiString);
}

/// The state of the instance behind a component pointer (for tests).
pub unsafe fn instance_state(c: Component) -> Option<ModelState> {
    (c as *const Instance).as_ref().map(Instance::state)
}
