//! `DilatedDEM.fmu` loaded and stepped by a third-party importer: the crates.io `fmi` crate
//! (FMI 2.0 co-simulation). The FMU is packaged by this package's `package` binary into a
//! temporary folder, with the cdylib that cargo built for this test run (`--lib`), so the
//! packager starts no nested cargo.
//!
//! What it checks: the importer reads the modelDescription and finds the variables by name;
//! the default scenario (a 2 m pile at the origin, floes at rest in x = 2.5 .. 12.5 m) gives
//! `ice.floes` = the `floes` of `resources/default.toml` and exactly zero load while nothing
//! moves; driving the pile at +1 m/s into the floes gives a negative mean `ice.Fx`; a negative
//! step size is an error reported through the importer.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::Fmi2Error;
use fmi::traits::FmiImport;

/// Communication step [s].
const H: f64 = 0.01;

/// The cdylib built for this test run: next to the `package` binary (uplifted) or in `deps/`.
fn built_cdylib() -> Option<PathBuf> {
    let bin = Path::new(env!("CARGO_BIN_EXE_package"));
    let dir = bin.parent()?;
    let name = format!(
        "{}dilateddem_fmu{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    [dir.join(&name), dir.join("deps").join(&name)]
        .into_iter()
        .filter(|p| p.is_file())
        .max_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok())
}

/// Packages `DilatedDEM.fmu` into a fresh temporary folder (kept alive by the returned guard).
fn package_fmu() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::Builder::new()
        .prefix("dilateddem fmi-crate ") // a space on purpose
        .tempdir()
        .unwrap();
    let out = dir.path().join("DilatedDEM.fmu");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_package"));
    cmd.arg("--out").arg(&out);
    match built_cdylib() {
        Some(lib) => {
            cmd.arg("--lib").arg(lib);
        }
        // Not expected under cargo; the packager then builds the library itself.
        None => eprintln!("cdylib not found next to the package binary, packager builds it"),
    }
    let status = cmd.status().expect("run the package binary");
    assert!(status.success(), "package failed: {status}");
    assert!(out.is_file());
    (dir, out)
}

/// The `floes = N` line of the `[ice.field]` table of a scenario TOML.
fn field_floes(toml: &str) -> i32 {
    let mut in_field = false;
    for line in toml.lines() {
        let line = line.split('#').next().unwrap().trim();
        if line.starts_with('[') {
            in_field = line == "[ice.field]";
        } else if in_field {
            if let Some((k, v)) = line.split_once('=') {
                if k.trim() == "floes" {
                    return v.trim().parse().expect("floes = integer");
                }
            }
        }
    }
    panic!("no `floes` under [ice.field]");
}

struct Fmu {
    _dir: tempfile::TempDir,
    import: Fmi2Import,
    vr: HashMap<String, u32>,
}

impl Fmu {
    fn new() -> Self {
        let (dir, path) = package_fmu();
        let import: Fmi2Import = fmi::import::from_path(&path).expect("fmi crate imports the FMU");
        let md = import.model_description();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.guid, dilateddem_fmu::variables::GUID);
        let cs = md.co_simulation.as_ref().expect("a CoSimulation FMU");
        assert_eq!(cs.model_identifier, "DilatedDEM");
        let vr = md
            .get_model_variables()
            .map(|v| (v.name.clone(), v.value_reference))
            .collect();
        Self {
            _dir: dir,
            import,
            vr,
        }
    }

    fn vr(&self, name: &str) -> u32 {
        *self
            .vr
            .get(name)
            .unwrap_or_else(|| panic!("`{name}` in modelDescription"))
    }

    /// Instantiated, experiment set up at t = 0, initialized.
    fn start(&self, name: &str) -> InstanceCS {
        let mut inst = self
            .import
            .instantiate_cs(name, false, true)
            .expect("fmi2Instantiate");
        Common::setup_experiment(&mut inst, None, 0.0, None).expect("setup");
        Common::enter_initialization_mode(&mut inst).expect("enter init");
        Common::exit_initialization_mode(&mut inst).expect("exit init");
        inst
    }

    fn real(&self, inst: &mut InstanceCS, name: &str) -> f64 {
        let mut v = [0.0];
        Common::get_real(inst, &[self.vr(name)], &mut v).expect("get_real");
        v[0]
    }

    fn integer(&self, inst: &mut InstanceCS, name: &str) -> i32 {
        let mut v = [0];
        Common::get_integer(inst, &[self.vr(name)], &mut v).expect("get_integer");
        v[0]
    }

    /// Sets `structure.x` and `structure.vx`, steps H from `t`.
    fn step_driven(&self, inst: &mut InstanceCS, t: f64, x: f64, vx: f64) {
        let vrs = [self.vr("structure.x"), self.vr("structure.vx")];
        Common::set_real(inst, &vrs, &[x, vx]).expect("set_real inputs");
        inst.do_step(t, H, true)
            .unwrap_or_else(|e| panic!("doStep at t = {t}: {e}"));
    }
}

#[test]
fn fmi_crate_imports_and_steps_the_fmu() {
    let fmu = Fmu::new();
    let default_toml =
        std::fs::read_to_string(fmu.import.resource_path().join("default.toml")).unwrap();
    let floes = field_floes(&default_toml);
    assert_eq!(floes, 30, "the default scenario has 30 floes");

    // At rest: no load at all over 1 s.
    let mut still = fmu.start("still");
    assert_eq!(fmu.integer(&mut still, "ice.floes"), floes);
    let mut t = 0.0;
    for n in 0..100 {
        still.do_step(t, H, true).expect("doStep");
        t = (n + 1) as f64 * H;
        for f in ["ice.Fx", "ice.Fy", "ice.Fz", "ice.Mx", "ice.My", "ice.Mz"] {
            assert_eq!(fmu.real(&mut still, f), 0.0, "{f} at t = {t}");
        }
        assert_eq!(fmu.integer(&mut still, "ice.contacts"), 0);
        assert_eq!(fmu.integer(&mut still, "ice.floes"), floes);
    }
    Common::terminate(&mut still).expect("terminate");

    // Driven at +1 m/s from x = 0: the pile (radius 1 m) reaches the first floes
    // (x >= 2.5 m) after about 1.5 s; 3 s in all.
    let mut driven = fmu.start("driven");
    let mut fx = Vec::new();
    let mut max_contacts = 0;
    for n in 0..300 {
        let t = n as f64 * H;
        fmu.step_driven(&mut driven, t, t, 1.0);
        let f = fmu.real(&mut driven, "ice.Fx");
        assert!(f.is_finite(), "ice.Fx at t = {t}: {f}");
        fx.push(f);
        max_contacts = max_contacts.max(fmu.integer(&mut driven, "ice.contacts"));
        assert_eq!(fmu.integer(&mut driven, "ice.floes"), floes);
    }
    let first_load = fx
        .iter()
        .position(|&f| f != 0.0)
        .expect("the pile meets ice");
    let mean = fx.iter().sum::<f64>() / fx.len() as f64;
    let min = fx.iter().cloned().fold(f64::INFINITY, f64::min);
    eprintln!(
        "first load at step {first_load} (t = {:.2} s), mean Fx {mean:.4e} N, min {min:.4e} N, \
         max contacts {max_contacts}",
        (first_load + 1) as f64 * H
    );
    assert!(
        first_load >= 100,
        "no contact before the pile can reach the floes"
    );
    assert!(max_contacts > 0);
    assert!(mean < 0.0, "the ice pushes back (-x) on a pile moving +x");

    // Misuse through the importer: a negative step is an error, not a crash.
    let t_end = 300.0 * H;
    let err = driven.do_step(t_end, -H, true).unwrap_err();
    assert!(matches!(err, Fmi2Error::Error), "negative step: {err:?}");
    Common::terminate(&mut driven).expect("terminate");
}
