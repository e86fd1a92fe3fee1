//! Reading structure meshes from STL (ASCII and binary) and OBJ files (physics §3).
//!
//! The scenario's `shape = { kind = "mesh", file = "hull.stl", scale = 1.0 }` (interfaces.md)
//! names such a file; its vertices are in the structure's body frame.

use std::fs;
use std::io::{BufReader, Cursor};
use std::path::Path;

use nalgebra::Point3;

use super::triangle_mesh::{MeshError, TriangleMesh};

/// Reads a triangle mesh from `path`, multiplies its coordinates by `scale` and validates it
/// with [`TriangleMesh::new`] (merging duplicate vertices, so the facets of an STL file become
/// a connected surface).
///
/// The format follows the extension, case-insensitive: `.stl` (ASCII or binary; a binary
/// file whose 80-byte header happens to start with `solid ` is recognised by its size) or
/// `.obj` (faces triangulated as fans, all objects and groups merged into one mesh; points,
/// lines, normals, texture coordinates and materials ignored).
///
/// Errors: `scale` not finite and positive ([`MeshError::InvalidValue`]); another
/// extension ([`MeshError::InvalidValue`], naming it and the path); the file cannot be
/// opened or read ([`MeshError::Io`]); malformed content ([`MeshError::Parse`], with the
/// line where it can be found); no triangles ([`MeshError::Empty`] with the path); and the
/// validation errors of [`TriangleMesh::new`]. For an STL file, facet k has vertices
/// 3k, 3k + 1, 3k + 2 and is triangle k in those errors; for an OBJ file, vertex indices
/// are the file's (0-based, all objects together) and triangles are numbered in file order
/// after triangulation.
pub fn load_mesh(path: &Path, scale: f64) -> Result<TriangleMesh, MeshError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(MeshError::InvalidValue(format!(
            "mesh scale must be finite and positive, got {scale} (for {})",
            path.display()
        )));
    }
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (vertices, triangles) = match extension.as_deref() {
        Some("stl") => read_stl(path)?,
        Some("obj") => read_obj(path)?,
        other => {
            let what = match other {
                Some(e) => format!("extension \".{e}\""),
                None => "no extension".to_string(),
            };
            return Err(MeshError::InvalidValue(format!(
                "mesh file {} has {what}; supported formats are .stl and .obj",
                path.display()
            )));
        }
    };
    if triangles.is_empty() {
        return Err(MeshError::Empty {
            path: Some(path.to_path_buf()),
        });
    }
    let vertices = vertices
        .into_iter()
        .map(|p| Point3::from(p.coords * scale))
        .collect();
    TriangleMesh::new(vertices, triangles)
}

type RawMesh = (Vec<Point3<f64>>, Vec<[u32; 3]>);

fn io_error(path: &Path, e: &std::io::Error) -> MeshError {
    MeshError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, MeshError> {
    fs::read(path).map_err(|e| io_error(path, &e))
}

fn read_stl(path: &Path) -> Result<RawMesh, MeshError> {
    let mut bytes = read_bytes(path)?;
    if bytes.is_empty() {
        return Err(MeshError::Empty {
            path: Some(path.to_path_buf()),
        });
    }
    // stl_io wants "solid " with a space; some exporters write a bare "solid" line.
    if !bytes.starts_with(b"solid ")
        && (bytes.starts_with(b"solid\n") || bytes.starts_with(b"solid\r\n"))
    {
        bytes.insert(5, b' ');
    }
    let starts_solid = bytes.starts_with(b"solid ");
    // A binary file is 84 bytes plus 50 per facet, the count at bytes 80..84. stl_io takes a
    // file starting with "solid " for ASCII; some exporters write that into binary headers.
    let binary_size = bytes.len() >= 84 && {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        84 + 50 * count == bytes.len() as u64
    };
    let ascii = starts_solid && (!binary_size || looks_like_ascii_stl(&bytes));
    if starts_solid && !ascii {
        // The header is free text: blank it so that stl_io reads the file as binary.
        bytes[..5].copy_from_slice(b"SOLID");
    }
    let parse_error = |e: std::io::Error| {
        let (line, message) = if ascii {
            locate_ascii_stl_error(&bytes).map_or((None, e.to_string()), |(l, m)| (Some(l), m))
        } else {
            (None, format!("binary STL: {e}"))
        };
        MeshError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        }
    };
    let mut cursor = Cursor::new(&bytes[..]);
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(parse_error)?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    let mut failure = None;
    for facet in reader {
        match facet {
            Ok(t) => {
                let base = vertices.len() as u32;
                for v in &t.vertices {
                    vertices.push(Point3::new(
                        f64::from(v[0]),
                        f64::from(v[1]),
                        f64::from(v[2]),
                    ));
                }
                triangles.push([base, base + 1, base + 2]);
            }
            Err(e) => {
                failure = Some(e);
                break;
            }
        }
    }
    if let Some(e) = failure {
        return Err(parse_error(e));
    }
    Ok((vertices, triangles))
}

/// Whether the text after the first line looks like ASCII STL (a `facet` or `endsolid`
/// keyword comes first).
fn looks_like_ascii_stl(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(&bytes[..bytes.len().min(1024)]);
    text.lines()
        .skip(1)
        .flat_map(str::split_whitespace)
        .next()
        .is_some_and(|w| w == "facet" || w == "endsolid")
}

/// Where an ASCII STL file first departs from the grammar stl_io reads:
/// `solid …` then (`facet normal x y z`, `outer loop`, 3 × `vertex x y z`, `endloop`,
/// `endfacet`)* then `endsolid`, numbers finite. Returns the 1-based line and what is wrong;
/// `None` when no such line is found.
fn locate_ascii_stl_error(bytes: &[u8]) -> Option<(usize, String)> {
    let text = String::from_utf8_lossy(bytes);
    let expected = [
        "facet normal x y z",
        "outer loop",
        "vertex x y z",
        "vertex x y z",
        "vertex x y z",
        "endloop",
        "endfacet",
    ];
    let numbers_ok = |tokens: &[&str]| -> Result<(), String> {
        for t in tokens {
            match t.parse::<f32>() {
                Ok(x) if x.is_finite() => {}
                Ok(x) => return Err(format!("non-finite number {x} (\"{t}\")")),
                Err(_) => return Err(format!("\"{t}\" is not a number")),
            }
        }
        Ok(())
    };
    let mut state = 0usize; // index into `expected`
    let mut facet = 0usize;
    let mut last_line = 0;
    for (n, line) in text.lines().enumerate() {
        let number = n + 1;
        last_line = number;
        let tokens: Vec<&str> = line.split_whitespace().collect();
        if number == 1 {
            if !line.starts_with("solid ") {
                return Some((number, "ASCII STL must start with \"solid \"".to_string()));
            }
            continue;
        }
        if tokens.is_empty() {
            continue;
        }
        let problem = match state {
            0 if tokens[0] == "endsolid" => return None,
            0 => {
                if tokens.len() == 5 && tokens[0] == "facet" && tokens[1] == "normal" {
                    numbers_ok(&tokens[2..]).err()
                } else {
                    Some(format!(
                        "expected \"facet normal x y z\" or \"endsolid\", found \"{}\"",
                        line.trim()
                    ))
                }
            }
            2..=4 => {
                if tokens.len() == 4 && tokens[0] == "vertex" {
                    numbers_ok(&tokens[1..]).err()
                } else {
                    Some(format!(
                        "expected \"vertex x y z\", found \"{}\"",
                        line.trim()
                    ))
                }
            }
            _ => {
                let want: Vec<&str> = expected[state].split(' ').collect();
                (tokens != want).then(|| {
                    format!(
                        "expected \"{}\", found \"{}\"",
                        expected[state],
                        line.trim()
                    )
                })
            }
        };
        if let Some(p) = problem {
            return Some((number, format!("facet {facet}: {p}")));
        }
        state += 1;
        if state == expected.len() {
            state = 0;
            facet += 1;
        }
    }
    Some((
        last_line.max(1),
        format!("facet {facet}: unexpected end of file (missing \"endsolid\"?)"),
    ))
}

fn read_obj(path: &Path) -> Result<RawMesh, MeshError> {
    let bytes = read_bytes(path)?;
    // The update keeps this compiling should another crate enable tobj's optional
    // `merging` or `reordering` features (which add fields, off by default).
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    // Materials are not needed: a missing .mtl is no error (tobj records it and goes on).
    let loaded = tobj::load_obj_buf(&mut BufReader::new(&bytes[..]), &options, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    });
    let (models, _materials) = match loaded {
        Ok(x) => x,
        Err(e) => {
            let (line, message) = locate_obj_error(&bytes)
                .map_or((None, e.to_string()), |(l, m)| {
                    (Some(l), format!("{e}: {m}"))
                });
            return Err(MeshError::Parse {
                path: path.to_path_buf(),
                line,
                message,
            });
        }
    };
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let base = vertices.len() as u32;
        for p in mesh.positions.chunks_exact(3) {
            vertices.push(Point3::new(
                f64::from(p[0]),
                f64::from(p[1]),
                f64::from(p[2]),
            ));
        }
        for t in mesh.indices.chunks_exact(3) {
            triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    Ok((vertices, triangles))
}

/// The first line of an OBJ file with an obviously malformed `v` or `f` statement (too few or
/// non-numeric coordinates; fewer than 3 corners; a vertex index that is zero or refers past
/// the vertices defined so far). `None` when none is found.
fn locate_obj_error(bytes: &[u8]) -> Option<(usize, String)> {
    let text = String::from_utf8_lossy(bytes);
    let mut defined: i64 = 0;
    for (n, line) in text.lines().enumerate() {
        let number = n + 1;
        let mut tokens = line.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let coords: Vec<&str> = tokens.collect();
                if coords.len() < 3 || coords[..3].iter().any(|c| c.parse::<f64>().is_err()) {
                    return Some((
                        number,
                        format!("vertex needs 3 numbers, found \"{}\"", line.trim()),
                    ));
                }
                defined += 1;
            }
            Some("f") => {
                let corners: Vec<&str> = tokens.collect();
                if corners.len() < 3 {
                    return Some((
                        number,
                        format!("face needs at least 3 corners, found \"{}\"", line.trim()),
                    ));
                }
                for c in corners {
                    let index = c.split('/').next().and_then(|i| i.parse::<i64>().ok());
                    let resolved = match index {
                        Some(i) if i > 0 => i,
                        Some(i) if i < 0 => defined + 1 + i,
                        _ => 0,
                    };
                    if resolved < 1 || resolved > defined {
                        return Some((
                            number,
                            format!(
                                "face corner \"{c}\" does not refer to one of the {defined} \
                                 vertices defined so far"
                            ),
                        ));
                    }
                }
            }
            _ => {}
        }
    }
    None
}
