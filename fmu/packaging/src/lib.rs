//! `fmu-packaging`: writes an FMI 2.0 FMU archive (a zip with deflated entries) for the FMUs
//! of this workspace (`DilatedDEM.fmu`, `SdofOscillator.fmu`).
//!
//! The archive holds `modelDescription.xml`, `binaries/linux64/<modelIdentifier>.so` (a copy
//! with its debug info removed by `strip --strip-debug` when the `strip` command exists),
//! `resources/` (the files of an optional folder, recursively, in name order) and
//! `documentation/index.html`. Entry times are fixed (2020-01-01) so that the archive depends
//! only on its contents.
//!
//! [`run_cli`] is the whole `package` binary of an FMU crate: it parses
//! `[--out FILE.fmu] [--lib path/to/lib.so]` and, without `--lib`, runs
//! `cargo build --release -p <package> --lib` ([`build_library`]).

use std::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// Boxed error of this crate.
pub type Result<T> = std::result::Result<T, Box<dyn Error>>;

/// Where the model description comes from.
#[derive(Clone, Copy, Debug)]
pub enum ModelDescription<'a> {
    /// A `modelDescription.xml` file.
    Path(&'a Path),
    /// Its contents (e.g. generated).
    Bytes(&'a [u8]),
}

/// What goes into one FMU archive.
#[derive(Clone, Copy, Debug)]
pub struct Fmu<'a> {
    /// `modelIdentifier` of the co-simulation interface: the `.so` is packaged under this name.
    pub model_identifier: &'a str,
    /// The model description.
    pub model_description: ModelDescription<'a>,
    /// The built shared library (`lib<name>.so`).
    pub library: &'a Path,
    /// A folder copied to `resources/`, if any.
    pub resources: Option<&'a Path>,
    /// `documentation/index.html`.
    pub documentation_html: &'a str,
}

/// The workspace root (two levels above this crate).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `cargo build --release -p <package> --lib` in the workspace and returns
/// `$CARGO_TARGET_DIR` (default `<workspace>/target`)`/release/lib<lib_name>.so`.
pub fn build_library(package: &str, lib_name: &str) -> Result<PathBuf> {
    let workspace = workspace_root();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let status = Command::new(cargo)
        .args(["build", "--release", "-p", package, "--lib"])
        .current_dir(&workspace)
        .status()?;
    if !status.success() {
        return Err(format!("cargo build --release -p {package} --lib failed").into());
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace.join("target"));
    Ok(target.join("release").join(format!("lib{lib_name}.so")))
}

/// The library's bytes, with debug info stripped by `strip --strip-debug` on a temporary copy
/// when `strip` exists; otherwise the unstripped bytes (and a note on stdout).
pub fn stripped_library(library: &Path) -> Result<Vec<u8>> {
    let original = std::fs::read(library).map_err(|e| format!("{}: {e}", library.display()))?;
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let copy =
        std::env::temp_dir().join(format!("fmu-packaging-{}-{nanos}.so", std::process::id()));
    std::fs::write(&copy, &original)?;
    let stripped = match Command::new("strip")
        .arg("--strip-debug")
        .arg(&copy)
        .output()
    {
        Ok(o) if o.status.success() => Some(std::fs::read(&copy)?),
        Ok(o) => {
            println!(
                "note: `strip --strip-debug` failed ({}: {}); packaging the library unstripped",
                o.status,
                String::from_utf8_lossy(&o.stderr).trim()
            );
            None
        }
        Err(_) => {
            println!("note: no `strip` command; packaging the library unstripped");
            None
        }
    };
    let _ = std::fs::remove_file(&copy);
    Ok(stripped.unwrap_or(original))
}

fn add_dir(entries: &mut Vec<(String, Vec<u8>)>, dir: &Path, prefix: &str) -> Result<()> {
    let mut items: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .collect::<std::result::Result<_, _>>()?;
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

/// The archive's entries (name, bytes) in archive order.
pub fn entries(fmu: &Fmu) -> Result<Vec<(String, Vec<u8>)>> {
    let md = match fmu.model_description {
        ModelDescription::Path(p) => {
            std::fs::read(p).map_err(|e| format!("{}: {e}", p.display()))?
        }
        ModelDescription::Bytes(b) => b.to_vec(),
    };
    let mut entries = vec![
        ("modelDescription.xml".to_string(), md),
        (
            format!("binaries/linux64/{}.so", fmu.model_identifier),
            stripped_library(fmu.library)?,
        ),
    ];
    if let Some(dir) = fmu.resources {
        add_dir(&mut entries, dir, "resources")?;
    }
    entries.push((
        "documentation/index.html".to_string(),
        fmu.documentation_html.as_bytes().to_vec(),
    ));
    Ok(entries)
}

/// Writes the FMU archive to `out`; returns its entries' names and (uncompressed) sizes.
pub fn write_fmu(out: &Path, fmu: &Fmu) -> Result<Vec<(String, usize)>> {
    let entries = entries(fmu)?;
    let file = std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = ZipWriter::new(std::io::BufWriter::new(file));
    let time = DateTime::from_date_and_time(2020, 1, 1, 0, 0, 0)?;
    for (name, data) in &entries {
        let mode = if name.ends_with(".so") { 0o755 } else { 0o644 };
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .last_modified_time(time)
            .unix_permissions(mode);
        zip.start_file(name.as_str(), options)?;
        zip.write_all(data)?;
    }
    zip.finish()?.flush()?;
    Ok(entries.into_iter().map(|(n, d)| (n, d.len())).collect())
}

/// The `package` binary of an FMU crate: `[--out <default_out>] [--lib path]`. Without
/// `--lib` it builds `package` (library `lib_name`) with [`build_library`]. `fmu.library` is
/// replaced by the library found.
pub fn run_cli(package: &str, lib_name: &str, default_out: &str, fmu: Fmu) -> Result<()> {
    let mut out = PathBuf::from(default_out);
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
        None => build_library(package, lib_name)?,
    };
    let list = write_fmu(
        &out,
        &Fmu {
            library: &lib,
            ..fmu
        },
    )?;
    println!("wrote {} ({} entries)", out.display(), list.len());
    for (n, len) in &list {
        println!("  {n} ({len} bytes)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_readable_archive() {
        let dir = std::env::temp_dir().join(format!("fmu-packaging-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("res/sub")).unwrap();
        std::fs::write(dir.join("res/sub/b.txt"), "b").unwrap();
        std::fs::write(dir.join("res/a.txt"), "a").unwrap();
        std::fs::write(dir.join("libx.so"), b"not really a library").unwrap();
        let out = dir.join("X.fmu");
        let list = write_fmu(
            &out,
            &Fmu {
                model_identifier: "X",
                model_description: ModelDescription::Bytes(b"<fmiModelDescription/>"),
                library: &dir.join("libx.so"),
                resources: Some(&dir.join("res")),
                documentation_html: "<html></html>",
            },
        )
        .unwrap();
        let names: Vec<_> = list.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                "binaries/linux64/X.so",
                "resources/a.txt",
                "resources/sub/b.txt",
                "documentation/index.html"
            ]
        );
        let bytes = std::fs::read(&out).unwrap();
        assert_eq!(&bytes[..4], b"PK\x03\x04");
        // Deflated entries: compression method 8 in the first local header.
        assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), 8);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
