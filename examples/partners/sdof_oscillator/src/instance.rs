//! One FMU instance: the variable table, the FMI 2.0 co-simulation state machine and the
//! oscillator state. Everything lives in the instance (no global mutable state).

use std::ffi::{CStr, CString};

use crate::fmi2::{Callbacks, Status};
use crate::model::Params;

/// The GUID of `modelDescription.xml`, checked at `fmi2Instantiate`.
pub const GUID: &str = "{5d0f7c1e-8a2b-4c6d-9e3f-50f0a11a7e01}";

/// Causality of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Fixed parameter (settable before the end of initialization).
    Parameter,
    /// Continuous input.
    Input,
    /// Continuous output.
    Output,
}

impl Causality {
    /// The modelDescription spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// One Real variable; its value reference is its index in [`VARIABLES`].
#[derive(Clone, Copy, Debug)]
pub struct Variable {
    /// Name in the modelDescription.
    pub name: &'static str,
    /// Causality.
    pub causality: Causality,
    /// SI unit ("" for none).
    pub unit: &'static str,
    /// Start value (parameters and inputs).
    pub start: f64,
    /// Description.
    pub description: &'static str,
}

const fn var(
    name: &'static str,
    causality: Causality,
    unit: &'static str,
    start: f64,
    description: &'static str,
) -> Variable {
    Variable {
        name,
        causality,
        unit,
        start,
        description,
    }
}

use Causality::{Input, Output, Parameter};

/// All variables, by value reference. Mirrored by `modelDescription.xml` (checked by a test).
#[rustfmt::skip]
pub const VARIABLES: [Variable; 13] = [
    var("modal_mass", Parameter, "kg", 1.0e6, "modal mass m"),
    var("natural_frequency", Parameter, "Hz", 0.33, "undamped natural frequency f_n"),
    var("damping_ratio", Parameter, "", 0.02, "damping ratio (fraction of critical)"),
    var("x0", Parameter, "m", 0.0, "initial displacement relative to the carriage"),
    var("v0", Parameter, "m/s", 0.0, "initial velocity relative to the carriage"),
    var("carriage_position", Parameter, "m", 0.0, "carriage position at the start time"),
    var("carriage_velocity", Parameter, "m/s", 0.0, "constant carriage velocity"),
    var("force", Input, "N", 0.0, "external force on the mass along x (held over each step)"),
    var("x", Output, "m", 0.0, "displacement of the pile relative to the carriage"),
    var("v", Output, "m/s", 0.0, "velocity of the pile relative to the carriage"),
    var("a", Output, "m/s2", 0.0, "acceleration at the end of the step, under that step's force"),
    var("position", Output, "m", 0.0, "world position: carriage position + x"),
    var("velocity", Output, "m/s", 0.0, "world velocity: carriage velocity + v"),
];

/// Value references.
pub const VR_MASS: usize = 0;
/// `natural_frequency`.
pub const VR_FREQUENCY: usize = 1;
/// `damping_ratio`.
pub const VR_DAMPING: usize = 2;
/// `x0`.
pub const VR_X0: usize = 3;
/// `v0`.
pub const VR_V0: usize = 4;
/// `carriage_position`.
pub const VR_CARRIAGE_POSITION: usize = 5;
/// `carriage_velocity`.
pub const VR_CARRIAGE_VELOCITY: usize = 6;
/// `force`.
pub const VR_FORCE: usize = 7;
/// First output (`x`); then `v`, `a`, `position`, `velocity`.
pub const VR_X: usize = 8;

/// FMI 2.0 co-simulation states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelState {
    /// After fmi2Instantiate / fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// slaveInitialized / stepComplete.
    StepMode,
    /// After fmi2Terminate.
    Terminated,
    /// After a model error (bad parameters, non-finite force, panic): only get, state
    /// restore, reset and free.
    Error,
}

const STATES: [ModelState; 5] = [
    ModelState::Instantiated,
    ModelState::InitializationMode,
    ModelState::StepMode,
    ModelState::Terminated,
    ModelState::Error,
];

/// Everything that `fmi2GetFMUstate` saves (all but the name and the callbacks).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saved {
    state: ModelState,
    /// Parameter and input values by value reference (outputs are derived).
    values: [f64; VR_X],
    start_time: f64,
    time: f64,
    x: f64,
    v: f64,
    /// The force held over the last step (0 before the first).
    held_force: f64,
}

const MAGIC: &[u8; 8] = b"SDOFFMU\0";
const SERIAL_VERSION: u32 = 1;
const SERIAL_LEN: usize = 8 + 4 + 1 + 8 * (VR_X + 5);

impl Saved {
    fn start() -> Self {
        let mut values = [0.0; VR_X];
        for (v, var) in values.iter_mut().zip(&VARIABLES) {
            *v = var.start;
        }
        Saved {
            state: ModelState::Instantiated,
            values,
            start_time: 0.0,
            time: 0.0,
            x: 0.0,
            v: 0.0,
            held_force: 0.0,
        }
    }

    /// Versioned bytes: `SDOFFMU\0`, u32 version (LE), the state code (u8), then the f64s
    /// (LE) of the values, start time, time, x, v and held force.
    pub fn serialize(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(SERIAL_LEN);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&SERIAL_VERSION.to_le_bytes());
        out.push(self.state as u8);
        let tail = [self.start_time, self.time, self.x, self.v, self.held_force];
        for f in self.values.iter().chain(&tail) {
            out.extend_from_slice(&f.to_le_bytes());
        }
        out
    }

    /// The inverse of [`Saved::serialize`].
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err("not a serialized SdofOscillator state (bad magic)".into());
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if version != SERIAL_VERSION {
            return Err(format!(
                "serialized state version {version}, this build reads {SERIAL_VERSION}"
            ));
        }
        if bytes.len() != SERIAL_LEN {
            return Err(format!(
                "serialized state of {} bytes, expected {SERIAL_LEN}",
                bytes.len()
            ));
        }
        let state = *STATES
            .get(bytes[12] as usize)
            .ok_or("bad model state code")?;
        let f: Vec<f64> = bytes[13..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        Ok(Saved {
            state,
            values: f[..VR_X].try_into().unwrap(),
            start_time: f[VR_X],
            time: f[VR_X + 1],
            x: f[VR_X + 2],
            v: f[VR_X + 3],
            held_force: f[VR_X + 4],
        })
    }
}

/// One FMU instance.
pub struct Instance {
    name: CString,
    callbacks: Option<Callbacks>,
    logging_on: bool,
    s: Saved,
}

impl Instance {
    /// A new instance in the instantiated state with start values. `callbacks: None` logs
    /// nothing (for tests).
    pub fn new(name: &str, callbacks: Option<Callbacks>, logging_on: bool) -> Self {
        Instance {
            name: CString::new(name.replace('\0', "")).unwrap_or_default(),
            callbacks,
            logging_on,
            s: Saved::start(),
        }
    }

    /// The current state.
    pub fn state(&self) -> ModelState {
        self.s.state
    }

    /// Current time [s].
    pub fn time(&self) -> f64 {
        self.s.time
    }

    /// Enables or disables informational log messages (errors are always logged).
    pub fn set_debug_logging(&mut self, on: bool) {
        self.logging_on = on;
    }

    /// Sends `message` to the logger, as `"%s"` and the message.
    pub fn log(&self, status: Status, message: &str) {
        if status == Status::Ok && !self.logging_on {
            return;
        }
        if let Some(logger) = self.callbacks.and_then(|c| c.logger) {
            let category: &CStr = match status {
                Status::Ok | Status::Pending => c"logEvents",
                Status::Warning => c"logStatusWarning",
                Status::Discard => c"logStatusDiscard",
                Status::Error | Status::Fatal => c"logStatusError",
            };
            let msg = CString::new(message.replace('\0', "")).unwrap_or_default();
            let env = self
                .callbacks
                .map_or(std::ptr::null_mut(), |c| c.component_environment);
            // SAFETY: the logger comes from the importer; every argument is a valid C string.
            unsafe {
                logger(
                    env,
                    self.name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_ptr(),
                )
            };
        }
    }

    /// Logs `message` as an error and returns fmi2Error.
    pub fn error(&self, message: &str) -> Status {
        self.log(Status::Error, message);
        Status::Error
    }

    /// Logs `message`, enters the error state and returns fmi2Error.
    pub fn fail(&mut self, message: &str) -> Status {
        self.s.state = ModelState::Error;
        self.error(message)
    }

    fn require(&self, function: &str, allowed: &[ModelState]) -> Result<(), Status> {
        if allowed.contains(&self.s.state) {
            Ok(())
        } else {
            Err(self.error(&format!(
                "{function} is not allowed in state {:?}",
                self.s.state
            )))
        }
    }

    fn params(&self) -> Params {
        Params {
            mass: self.s.values[VR_MASS],
            natural_frequency: self.s.values[VR_FREQUENCY],
            damping_ratio: self.s.values[VR_DAMPING],
        }
    }

    fn value(&self, vr: usize) -> f64 {
        let s = &self.s;
        if vr < VR_X {
            return s.values[vr];
        }
        let (x, v) = if matches!(
            s.state,
            ModelState::Instantiated | ModelState::InitializationMode
        ) {
            (s.values[VR_X0], s.values[VR_V0])
        } else {
            (s.x, s.v)
        };
        match vr - VR_X {
            0 => x,
            1 => v,
            2 => self.params().acceleration(x, v, s.held_force),
            3 => {
                s.values[VR_CARRIAGE_POSITION]
                    + s.values[VR_CARRIAGE_VELOCITY] * (s.time - s.start_time)
                    + x
            }
            _ => s.values[VR_CARRIAGE_VELOCITY] + v,
        }
    }

    /// `fmi2GetReal`.
    pub fn get_real(&self, vrs: &[u32], out: &mut [f64]) -> Status {
        use ModelState::*;
        if let Err(s) = self.require(
            "fmi2GetReal",
            &[InitializationMode, StepMode, Terminated, Error],
        ) {
            return s;
        }
        for (&vr, o) in vrs.iter().zip(out) {
            if vr as usize >= VARIABLES.len() {
                return self.error(&format!("fmi2GetReal: unknown value reference {vr}"));
            }
            *o = self.value(vr as usize);
        }
        Status::Ok
    }

    /// `fmi2SetReal`: parameters before the end of initialization, the force also after.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        use ModelState::*;
        for &vr in vrs {
            let Some(var) = VARIABLES.get(vr as usize) else {
                return self.error(&format!("fmi2SetReal: unknown value reference {vr}"));
            };
            let allowed: &[ModelState] = match var.causality {
                Parameter => &[Instantiated, InitializationMode],
                Input => &[Instantiated, InitializationMode, StepMode],
                Output => &[],
            };
            if !allowed.contains(&self.s.state) {
                return self.error(&format!(
                    "fmi2SetReal: `{}` ({}) cannot be set in state {:?}",
                    var.name,
                    var.causality.as_str(),
                    self.s.state
                ));
            }
        }
        for (&vr, &v) in vrs.iter().zip(values) {
            self.s.values[vr as usize] = v;
        }
        Status::Ok
    }

    /// `fmi2SetupExperiment`: the start time [s].
    pub fn setup_experiment(&mut self, start_time: f64) -> Status {
        if let Err(s) = self.require("fmi2SetupExperiment", &[ModelState::Instantiated]) {
            return s;
        }
        if !start_time.is_finite() {
            return self.error(&format!("fmi2SetupExperiment: start time {start_time}"));
        }
        self.s.start_time = start_time;
        self.s.time = start_time;
        Status::Ok
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Status {
        if let Err(s) = self.require("fmi2EnterInitializationMode", &[ModelState::Instantiated]) {
            return s;
        }
        self.s.state = ModelState::InitializationMode;
        Status::Ok
    }

    /// `fmi2ExitInitializationMode`: checks the parameters and sets x = x0, v = v0.
    pub fn exit_initialization(&mut self) -> Status {
        let f = "fmi2ExitInitializationMode";
        if let Err(s) = self.require(f, &[ModelState::InitializationMode]) {
            return s;
        }
        if let Err(m) = self.params().validate() {
            return self.fail(&format!("{f}: {m}"));
        }
        for vr in [VR_X0, VR_V0, VR_CARRIAGE_POSITION, VR_CARRIAGE_VELOCITY] {
            if !self.s.values[vr].is_finite() {
                let m = format!(
                    "{f}: {} = {} is not finite",
                    VARIABLES[vr].name, self.s.values[vr]
                );
                return self.fail(&m);
            }
        }
        self.s.x = self.s.values[VR_X0];
        self.s.v = self.s.values[VR_V0];
        self.s.held_force = 0.0;
        self.s.state = ModelState::StepMode;
        self.log(
            Status::Ok,
            &format!(
                "{f}: k = {} N/m, c = {} N s/m",
                self.params().stiffness(),
                self.params().damping()
            ),
        );
        Status::Ok
    }

    /// `fmi2DoStep`: the exact step of h [s] from the current time under the current force.
    pub fn do_step(&mut self, current: f64, h: f64) -> Status {
        let f = "fmi2DoStep";
        if let Err(s) = self.require(f, &[ModelState::StepMode]) {
            return s;
        }
        if !(h.is_finite() && h > 0.0) {
            return self.error(&format!(
                "{f}: communication step size {h} must be finite and > 0"
            ));
        }
        let tol = 1e-9 * self.s.time.abs().max(1.0);
        if !current.is_finite() || (current - self.s.time).abs() > tol {
            return self.error(&format!(
                "{f}: current communication point {current} is not the FMU's time {}",
                self.s.time
            ));
        }
        let force = self.s.values[VR_FORCE];
        if !force.is_finite() {
            return self.fail(&format!("{f}: input force = {force} N is not finite"));
        }
        (self.s.x, self.s.v) = self.params().step(self.s.x, self.s.v, force, h);
        self.s.held_force = force;
        self.s.time = current + h;
        Status::Ok
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.require("fmi2Terminate", &[ModelState::StepMode]) {
            return s;
        }
        self.s.state = ModelState::Terminated;
        Status::Ok
    }

    /// `fmi2Reset`: back to the instantiated state with start values.
    pub fn reset(&mut self) -> Status {
        self.s = Saved::start();
        Status::Ok
    }

    /// `fmi2GetFMUstate`.
    pub fn save(&self) -> Saved {
        self.s
    }

    /// `fmi2SetFMUstate`.
    pub fn restore(&mut self, saved: &Saved) {
        self.s = *saved;
    }
}
