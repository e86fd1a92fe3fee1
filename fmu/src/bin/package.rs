//! Builds `DilatedDEM.fmu`: the cdylib in release, then a zip (stored entries, written with
//! std) of `modelDescription.xml`, `binaries/linux64/DilatedDEM.so`, `resources/` (the
//! contents of `modelDescription/resources/`) and `documentation/index.html`.
//!
//! ```text
//! cargo run -p dilateddem-fmu --bin package -- [--out DilatedDEM.fmu] [--lib path/to/libdilateddem_fmu.so]
//! ```
//! Without `--lib` it runs `cargo build --release -p dilateddem-fmu --lib` and takes the
//! library from `$CARGO_TARGET_DIR` (default `<workspace>/target`)`/release/`.

use std::path::{Path, PathBuf};
use std::process::Command;

const DOC: &str = r#"<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>DilatedDEM FMU</title></head>
<body>
<h1>DilatedDEM.fmu</h1>
<p>FMI 2.0 co-simulation FMU of DilatedDEM: sea-ice loads on a structure by the discrete
element method on dilated polyhedra. The first structure of the scenario is driven by the
inputs <code>structure.x/y/z</code>, <code>structure.roll/pitch/yaw</code> (z-y'-x''),
<code>structure.vx/vy/vz</code> and <code>structure.wx/wy/wz</code> (world frame, SI units);
during a step it moves from the given pose with the given velocity. Outputs are the ice
loads, mean over the last communication step (<code>ice.Fx</code> ... <code>ice.Mz</code> in
the world frame about the reference point, <code>ice.body.*</code> in the body frame),
<code>ice.peak_force</code>, <code>ice.contacts</code>, <code>ice.floes</code> and
<code>ice.broken_bonds</code> (always 0 in this version).</p>
<p>Parameter <code>scenario</code>: a scenario TOML file, absolute or relative to the
resources folder (default <code>default.toml</code>: a 2 m pile at the origin next to 30
floes). The other parameters override scenario keys only when set by the importer.
<code>output.directory</code> is accepted but nothing is written in this version.</p>
<p>Capabilities: variable communication step size (the last sub-step is shortened to land on
the communication point), get/set and serialize FMU state, several instances per process.</p>
</body></html>
"#;

fn crc32(data: &[u8]) -> u32 {
    let mut table = [0u32; 256];
    for (i, t) in table.iter_mut().enumerate() {
        let mut c = i as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xEDB8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *t = c;
    }
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc = table[((crc ^ b as u32) & 0xFF) as usize] ^ (crc >> 8);
    }
    !crc
}

/// A zip archive of stored (uncompressed) entries.
fn write_zip(entries: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    let (time, date) = (0u16, (2020 - 1980) << 9 | 1 << 5 | 1);
    for (name, data) in entries {
        let offset = out.len() as u32;
        let crc = crc32(data);
        let size = data.len() as u32;
        let n = name.as_bytes();
        let mut local = Vec::new();
        local.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        local.extend_from_slice(&20u16.to_le_bytes()); // version needed
        local.extend_from_slice(&0u16.to_le_bytes()); // flags
        local.extend_from_slice(&0u16.to_le_bytes()); // stored
        local.extend_from_slice(&time.to_le_bytes());
        local.extend_from_slice(&(date as u16).to_le_bytes());
        local.extend_from_slice(&crc.to_le_bytes());
        local.extend_from_slice(&size.to_le_bytes());
        local.extend_from_slice(&size.to_le_bytes());
        local.extend_from_slice(&(n.len() as u16).to_le_bytes());
        local.extend_from_slice(&0u16.to_le_bytes());
        local.extend_from_slice(n);
        out.extend_from_slice(&local);
        out.extend_from_slice(data);

        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&(3u16 << 8 | 20).to_le_bytes()); // made by: unix
        central.extend_from_slice(&20u16.to_le_bytes());
        central.extend_from_slice(&0u16.to_le_bytes());
        central.extend_from_slice(&0u16.to_le_bytes());
        central.extend_from_slice(&time.to_le_bytes());
        central.extend_from_slice(&(date as u16).to_le_bytes());
        central.extend_from_slice(&crc.to_le_bytes());
        central.extend_from_slice(&size.to_le_bytes());
        central.extend_from_slice(&size.to_le_bytes());
        central.extend_from_slice(&(n.len() as u16).to_le_bytes());
        central.extend_from_slice(&0u16.to_le_bytes()); // extra
        central.extend_from_slice(&0u16.to_le_bytes()); // comment
        central.extend_from_slice(&0u16.to_le_bytes()); // disk
        central.extend_from_slice(&0u16.to_le_bytes()); // internal attrs
        let mode: u32 = if name.ends_with(".so") {
            0o100755
        } else {
            0o100644
        };
        central.extend_from_slice(&(mode << 16).to_le_bytes());
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(n);
    }
    let cd_offset = out.len() as u32;
    let cd_size = central.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&(entries.len() as u16).to_le_bytes());
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out
}

fn add_dir(entries: &mut Vec<(String, Vec<u8>)>, dir: &Path, prefix: &str) -> std::io::Result<()> {
    let mut items: Vec<_> = std::fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    items.sort_by_key(|e| e.file_name());
    for e in items {
        let name = format!("{prefix}/{}", e.file_name().to_string_lossy());
        if e.file_type()?.is_dir() {
            add_dir(entries, &e.path(), &name)?;
        } else {
            entries.push((name, std::fs::read(e.path())?));
        }
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf();
    let mut out = PathBuf::from("DilatedDEM.fmu");
    let mut lib: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().ok_or("--out needs a path")?.into(),
            "--lib" => lib = Some(args.next().ok_or("--lib needs a path")?.into()),
            _ => return Err(format!("unknown argument `{a}`").into()),
        }
    }
    let lib = match lib {
        Some(l) => l,
        None => {
            let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
            let status = Command::new(cargo)
                .args(["build", "--release", "-p", "dilateddem-fmu", "--lib"])
                .current_dir(&workspace)
                .status()?;
            if !status.success() {
                return Err("cargo build --release failed".into());
            }
            let target = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| workspace.join("target"));
            target.join("release").join("libdilateddem_fmu.so")
        }
    };
    let md = workspace.join("modelDescription");
    let mut entries = vec![
        (
            "modelDescription.xml".to_string(),
            std::fs::read(md.join("modelDescription.xml"))?,
        ),
        (
            "binaries/linux64/DilatedDEM.so".to_string(),
            std::fs::read(&lib).map_err(|e| format!("{}: {e}", lib.display()))?,
        ),
    ];
    add_dir(&mut entries, &md.join("resources"), "resources")?;
    entries.push((
        "documentation/index.html".to_string(),
        DOC.as_bytes().to_vec(),
    ));
    std::fs::write(&out, write_zip(&entries))?;
    println!("wrote {} ({} entries)", out.display(), entries.len());
    for (n, d) in &entries {
        println!("  {n} ({} bytes)", d.len());
    }
    Ok(())
}
