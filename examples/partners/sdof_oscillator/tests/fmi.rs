//! The FMU through its exported `fmi2*` functions (the rlib): exactness against the
//! closed-form damped response (Chopra, Dynamics of Structures, eq. 2.2.4), static deflection,
//! step-size independence, carriage outputs, FMU state and misuse.

use std::f64::consts::PI;
use std::ffi::{c_char, CString};
use std::ptr::{null, null_mut};

use sdof_oscillator::fmi2::{Callbacks, Component, FmuState, Status, CO_SIMULATION};
use sdof_oscillator::instance::{ModelState, GUID};
use sdof_oscillator::*;

const MASS: u32 = 0;
const FREQ: u32 = 1;
const ZETA: u32 = 2;
const X0: u32 = 3;
const V0: u32 = 4;
const CPOS: u32 = 5;
const CVEL: u32 = 6;
const FORCE: u32 = 7;
const OUT: [u32; 5] = [8, 9, 10, 11, 12]; // x, v, a, position, velocity

const CALLBACKS: Callbacks = Callbacks {
    logger: None,
    allocate_memory: None,
    free_memory: None,
    step_finished: None,
    component_environment: null_mut(),
};

struct Fmu {
    c: Component,
    t: f64,
}

impl Fmu {
    fn instantiate(guid: &str, kind: i32) -> Component {
        let g = CString::new(guid).unwrap();
        unsafe { fmi2Instantiate(c"test".as_ptr(), kind, g.as_ptr(), null(), &CALLBACKS, 0, 0) }
    }

    /// Instantiated only.
    fn bare() -> Self {
        let c = Self::instantiate(GUID, CO_SIMULATION);
        assert!(!c.is_null());
        Fmu { c, t: 0.0 }
    }

    /// Initialized at `t0` with the given parameters.
    fn new(params: &[(u32, f64)], t0: f64) -> Self {
        let mut f = Self::bare();
        assert_eq!(f.init(params, t0), Status::Ok);
        f
    }

    fn init(&mut self, params: &[(u32, f64)], t0: f64) -> Status {
        unsafe {
            assert_eq!(fmi2SetupExperiment(self.c, 0, 0.0, t0, 0, 0.0), Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(self.c), Status::Ok);
            for &(vr, v) in params {
                assert_eq!(self.set(vr, v), Status::Ok);
            }
            self.t = t0;
            fmi2ExitInitializationMode(self.c)
        }
    }

    fn set(&self, vr: u32, v: f64) -> Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &v) }
    }

    fn get<const N: usize>(&self, vrs: [u32; N]) -> [f64; N] {
        let mut out = [0.0; N];
        assert_eq!(
            unsafe { fmi2GetReal(self.c, vrs.as_ptr(), N, out.as_mut_ptr()) },
            Status::Ok
        );
        out
    }

    fn step(&mut self, h: f64) -> Status {
        let s = unsafe { fmi2DoStep(self.c, self.t, h, 1) };
        if s == Status::Ok {
            self.t += h;
        }
        s
    }

    fn state(&self) -> ModelState {
        unsafe { instance_state(self.c) }.unwrap()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

fn omega(f: f64) -> f64 {
    2.0 * PI * f
}

/// Free vibration from x0 at rest: x0 e^{−ζωt} (cos ω_d t + ζ/√(1−ζ²) sin ω_d t) and its rate
/// −x0 ω/√(1−ζ²) e^{−ζωt} sin ω_d t (Chopra, eq. 2.2.4 with u̇(0) = 0).
fn free(x0: f64, f: f64, z: f64, t: f64) -> (f64, f64) {
    let w = omega(f);
    let r = (1.0 - z * z).sqrt();
    let wd = w * r;
    let e = (-z * w * t).exp();
    let x = x0 * e * ((wd * t).cos() + z / r * (wd * t).sin());
    (x, -x0 * w / r * e * (wd * t).sin())
}

#[test]
fn free_vibration_matches_the_closed_form_at_any_step_size() {
    let (x0, f) = (0.5, 0.33);
    for z in [0.0, 0.02, 0.3] {
        for h in [0.001, 0.0137, 0.1, 0.5, 1.0, 3.7] {
            let mut fmu = Fmu::new(&[(X0, x0), (ZETA, z)], 0.0);
            for n in 1..=200 {
                assert_eq!(fmu.step(h), Status::Ok);
                let [x, v] = fmu.get([OUT[0], OUT[1]]);
                let (xr, vr) = free(x0, f, z, n as f64 * h);
                assert!(
                    (x - xr).abs() <= 1e-12 * x0,
                    "ζ={z} h={h} n={n}: {x} vs {xr}"
                );
                assert!((v - vr).abs() <= 1e-12 * x0 * omega(f), "ζ={z} h={h} n={n}");
            }
        }
    }
}

#[test]
fn critically_damped_and_overdamped_free_response() {
    let (x0, f) = (0.5, 0.33);
    let w = omega(f);
    for h in [0.01, 0.7] {
        let mut crit = Fmu::new(&[(X0, x0), (ZETA, 1.0)], 0.0);
        let z = 2.5;
        let mut over = Fmu::new(&[(X0, x0), (ZETA, z)], 0.0);
        let (s1, s2) = (
            -w * (z - (z * z - 1.0_f64).sqrt()),
            -w * (z + (z * z - 1.0_f64).sqrt()),
        );
        for n in 1..=100 {
            let t = n as f64 * h;
            crit.step(h);
            over.step(h);
            let xc = x0 * (1.0 + w * t) * (-w * t).exp();
            // x = A e^{s1 t} + B e^{s2 t}, A + B = x0, s1 A + s2 B = 0
            let xo = x0 * (s2 * (s1 * t).exp() - s1 * (s2 * t).exp()) / (s2 - s1);
            assert!(
                (crit.get([OUT[0]])[0] - xc).abs() <= 1e-12 * x0,
                "critical h={h} n={n}"
            );
            assert!(
                (over.get([OUT[0]])[0] - xo).abs() <= 1e-12 * x0,
                "overdamped h={h} n={n}"
            );
        }
    }
}

#[test]
fn constant_force_gives_the_static_deflection() {
    let (m, f, force) = (2.0e6, 0.5, 3.0e5);
    let k = m * omega(f).powi(2);
    let mut fmu = Fmu::new(&[(MASS, m), (FREQ, f), (ZETA, 0.05)], 0.0);
    fmu.set(FORCE, force);
    for _ in 0..400 {
        fmu.step(0.5); // 200 s: e^{−ζωt} ≈ 2e−14
    }
    let [x, v, a] = fmu.get([OUT[0], OUT[1], OUT[2]]);
    assert!(
        (x - force / k).abs() <= 1e-9 * force / k,
        "{x} vs {}",
        force / k
    );
    assert!(v.abs() <= 1e-9 * force / k * omega(f), "{v}");
    assert!(a.abs() <= 1e-9 * force / m, "{a}");
}

#[test]
fn one_big_step_equals_a_hundred_small_ones() {
    let p = [(X0, 0.1), (V0, -0.05), (ZETA, 0.02), (CVEL, 0.4)];
    let mut big = Fmu::new(&p, 0.0);
    let mut small = Fmu::new(&p, 0.0);
    for fmu in [&mut big, &mut small] {
        fmu.set(FORCE, 2.0e5);
    }
    big.step(10.0);
    for _ in 0..100 {
        small.step(0.1);
    }
    let (b, s) = (big.get(OUT), small.get(OUT));
    for i in 0..5 {
        assert!(
            (b[i] - s[i]).abs() <= 1e-9 * b[i].abs(),
            "output {i}: {} vs {}",
            b[i],
            s[i]
        );
    }
}

#[test]
fn acceleration_is_that_of_the_end_of_the_step_under_its_force() {
    let (m, f, z, force) = (1.0e6, 0.33, 0.02, 1.0e5);
    let mut fmu = Fmu::new(&[(X0, 0.2)], 0.0);
    let [_, _, a0] = fmu.get([OUT[0], OUT[1], OUT[2]]);
    assert_eq!(
        a0,
        -omega(f).powi(2) * 0.2,
        "zero force before the first step"
    );
    fmu.set(FORCE, force);
    fmu.step(0.37);
    fmu.set(FORCE, -5.0e5); // the next step's force: not seen before that step
    let [x, v, a] = fmu.get([OUT[0], OUT[1], OUT[2]]);
    let (k, c) = (m * omega(f).powi(2), 2.0 * z * m * omega(f));
    assert!((a - (force - c * v - k * x) / m).abs() <= 1e-12 * a.abs());
}

#[test]
fn carriage_position_and_velocity() {
    let (cp, cv, t0) = (5.0, -0.3, 2.0);
    let mut fmu = Fmu::new(&[(X0, 0.01), (CPOS, cp), (CVEL, cv)], t0);
    let [x, v, _, pos, vel] = fmu.get(OUT);
    assert_eq!((x, v, pos, vel), (0.01, 0.0, cp + 0.01, cv));
    for _ in 0..7 {
        fmu.step(0.3);
    }
    let [x, v, _, pos, vel] = fmu.get(OUT);
    assert!((pos - (cp + cv * (fmu.t - t0) + x)).abs() <= 1e-12 * cp);
    assert_eq!(vel, cv + v);
    let mut t = 0.0;
    unsafe { fmi2GetRealStatus(fmu.c, fmi2::LAST_SUCCESSFUL_TIME, &mut t) };
    assert!((t - (t0 + 2.1)).abs() < 1e-12);
}

fn run(fmu: &mut Fmu, n: usize) -> Vec<[u64; 5]> {
    (0..n)
        .map(|i| {
            fmu.set(FORCE, 1.0e5 * (i as f64).sin());
            assert_eq!(fmu.step(0.05 + 0.01 * i as f64), Status::Ok);
            fmu.get(OUT).map(f64::to_bits)
        })
        .collect()
}

#[test]
fn fmu_state_and_serialization_continue_bit_for_bit() {
    let mut a = Fmu::new(&[(X0, 0.3), (V0, 0.1), (CVEL, 0.5), (CPOS, 1.0)], 0.5);
    run(&mut a, 10);
    let mut state: FmuState = null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(a.c, &mut state), Status::Ok);
        let mut size = 0;
        assert_eq!(
            fmi2SerializedFMUstateSize(a.c, state, &mut size),
            Status::Ok
        );
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(a.c, state, bytes.as_mut_ptr(), size),
            Status::Ok
        );
        assert_eq!(
            &bytes[..8].iter().map(|&b| b as u8).collect::<Vec<_>>(),
            b"SDOFFMU\0"
        );
        let t = a.t;
        let first = run(&mut a, 20);
        assert_eq!(fmi2SetFMUstate(a.c, state), Status::Ok);
        a.t = t;
        assert_eq!(run(&mut a, 20), first, "set state");

        let mut b = Fmu::bare();
        let mut sb: FmuState = null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), size, &mut sb),
            Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(b.c, sb), Status::Ok);
        assert_eq!(fmi2FreeFMUstate(b.c, &mut sb), Status::Ok);
        assert!(sb.is_null());
        b.t = t;
        assert_eq!(run(&mut b, 20), first, "deserialized state");
        assert_eq!(fmi2FreeFMUstate(a.c, &mut state), Status::Ok);

        // A bad buffer is an error, not a crash.
        bytes[0] = b'X' as c_char;
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), size, &mut sb),
            Status::Error
        );
        assert_eq!(
            fmi2DeSerializeFMUstate(b.c, bytes.as_ptr(), 3, &mut sb),
            Status::Error
        );
        assert_eq!(
            fmi2SerializeFMUstate(a.c, null_mut(), bytes.as_mut_ptr(), size),
            Status::Error
        );
    }
}

#[test]
fn two_instances_are_independent() {
    let mut a = Fmu::new(&[(X0, 0.3)], 0.0);
    let mut b = Fmu::new(&[(X0, -1.0), (ZETA, 0.5)], 0.0);
    let mut solo = Fmu::new(&[(X0, 0.3)], 0.0);
    let (ra, _) = (run(&mut a, 30), run(&mut b, 30));
    assert_eq!(ra, run(&mut solo, 30));
}

#[test]
fn reset_returns_to_start_values() {
    let mut fmu = Fmu::new(&[(X0, 0.3), (MASS, 5.0)], 1.0);
    run(&mut fmu, 5);
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, Status::Ok);
    assert_eq!(fmu.state(), ModelState::Instantiated);
    assert_eq!(fmu.init(&[], 0.0), Status::Ok);
    assert_eq!(
        fmu.get([MASS, X0, FORCE, OUT[0], OUT[3]]),
        [1.0e6, 0.0, 0.0, 0.0, 0.0]
    );
}

#[test]
fn misuse_returns_errors() {
    assert!(Fmu::instantiate("{00000000-0000-0000-0000-000000000000}", CO_SIMULATION).is_null());
    assert!(Fmu::instantiate(GUID, 0).is_null(), "model exchange");
    unsafe {
        assert_eq!(fmi2DoStep(null_mut(), 0.0, 0.1, 1), Status::Error);
        fmi2FreeInstance(null_mut());
    }

    let mut fmu = Fmu::bare();
    assert_eq!(fmu.step(0.1), Status::Error, "doStep before initialization");
    let mut out = 0.0;
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &8, 1, &mut out) },
        Status::Error,
        "get before init"
    );
    assert_eq!(
        unsafe { fmi2ExitInitializationMode(fmu.c) },
        Status::Error,
        "wrong state"
    );
    assert_eq!(fmu.init(&[], 0.0), Status::Ok);
    assert_eq!(
        fmu.set(MASS, 2.0),
        Status::Error,
        "parameter after initialization"
    );
    assert_eq!(fmu.set(OUT[0], 2.0), Status::Error, "output");
    assert_eq!(fmu.set(99, 2.0), Status::Error, "unknown value reference");
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, &99, 1, &mut out) },
        Status::Error
    );
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, null(), 1, &mut out) },
        Status::Error
    );
    assert_eq!(fmu.step(-0.1), Status::Error);
    assert_eq!(fmu.step(0.0), Status::Error);
    assert_eq!(fmu.step(f64::INFINITY), Status::Error);
    assert_eq!(
        unsafe { fmi2DoStep(fmu.c, 5.0, 0.1, 1) },
        Status::Error,
        "wrong time"
    );
    let mut i = 0;
    assert_eq!(
        unsafe { fmi2GetInteger(fmu.c, &0, 1, &mut i) },
        Status::Error
    );
    assert_eq!(
        unsafe { fmi2GetInteger(fmu.c, null(), 0, null_mut()) },
        Status::Ok
    );
    unsafe {
        assert_eq!(fmi2CancelStep(fmu.c), Status::Error);
        assert_eq!(
            fmi2SetRealInputDerivatives(fmu.c, &7, 1, &1, &0.0),
            Status::Error
        );
        assert_eq!(
            fmi2GetRealOutputDerivatives(fmu.c, &8, 1, &1, &mut out),
            Status::Error
        );
        let d = 1.0;
        let r = fmi2GetDirectionalDerivative(fmu.c, &8, 1, &7, 1, &d, &mut out);
        assert_eq!(r, Status::Error);
    }
    assert_eq!(
        fmu.state(),
        ModelState::StepMode,
        "misuse leaves the instance usable"
    );
    assert_eq!(fmu.step(0.1), Status::Ok);

    // A non-finite force: fmi2Error and the error state; a saved state or reset recovers.
    let mut saved: FmuState = null_mut();
    unsafe { fmi2GetFMUstate(fmu.c, &mut saved) };
    fmu.set(FORCE, f64::NAN);
    assert_eq!(fmu.step(0.1), Status::Error);
    assert_eq!(fmu.state(), ModelState::Error);
    assert_eq!(fmu.step(0.1), Status::Error);
    unsafe {
        assert_eq!(fmi2SetFMUstate(fmu.c, saved), Status::Ok);
        fmi2FreeFMUstate(fmu.c, &mut saved);
    }
    fmu.set(FORCE, 1.0);
    assert_eq!(fmu.step(0.1), Status::Ok);
    assert_eq!(unsafe { fmi2Terminate(fmu.c) }, Status::Ok);
    assert_eq!(fmu.step(0.1), Status::Error, "after terminate");

    // Bad parameters fail initialization.
    for (vr, v) in [
        (MASS, 0.0),
        (FREQ, -1.0),
        (ZETA, -0.1),
        (X0, f64::NAN),
        (CVEL, f64::INFINITY),
    ] {
        let mut fmu = Fmu::bare();
        assert_eq!(fmu.init(&[(vr, v)], 0.0), Status::Error, "vr {vr} = {v}");
        assert_eq!(fmu.state(), ModelState::Error);
        assert_eq!(unsafe { fmi2Reset(fmu.c) }, Status::Ok);
        assert_eq!(fmu.init(&[], 0.0), Status::Ok, "usable after reset");
    }
}
