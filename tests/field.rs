//! Ice fields (physics §2): the Voronoi generator's statistics and guarantees, and the field
//! file (interfaces.md "Ice field file (JSON)").

use std::path::PathBuf;

use dilateddem::field::{generate, FieldError, FieldReport, IceField, Thickness, VoronoiParams};
use dilateddem::geometry::floe_prism_core;

/// The manual's example: 200 floes in 50 m × 50 m, h = 0.5 m, c = 0.8.
fn manual(seed: u64) -> VoronoiParams {
    VoronoiParams {
        region: [[-25.0, -25.0], [25.0, 25.0]],
        floes: 200,
        thickness: Thickness::Value(0.5),
        concentration: 0.8,
        regularity: 0.0,
        seed,
        dilation_radius: 0.05,
    }
}

fn region_area(p: &VoronoiParams) -> f64 {
    let [a, b] = p.region;
    ((b[0] - a[0]) * (b[1] - a[1])).abs()
}

fn area(polygon: &[[f64; 2]]) -> f64 {
    let n = polygon.len();
    0.5 * (0..n)
        .map(|i| {
            let (p, q) = (polygon[i], polygon[(i + 1) % n]);
            p[0] * q[1] - p[1] * q[0]
        })
        .sum::<f64>()
}

fn generated(p: &VoronoiParams) -> (IceField, FieldReport) {
    generate(p).unwrap_or_else(|e| panic!("{p:?}: {e}"))
}

/// Every floe is accepted by the solver's builder, CCW and convex, inside the region, at rest,
/// and the report agrees with the field.
fn check_field(p: &VoronoiParams, field: &IceField, report: &FieldReport) {
    let r = p.dilation_radius;
    assert_eq!(field.dilation_radius.to_bits(), r.to_bits());
    assert_eq!(report.floes, field.floes.len());
    assert_eq!(
        report.floes + report.removed.len(),
        p.floes,
        "{:?}",
        report.removed
    );
    let [a, b] = p.region;
    let (lo, hi) = (
        [a[0].min(b[0]), a[1].min(b[1])],
        [a[0].max(b[0]), a[1].max(b[1])],
    );
    let mut total = 0.0;
    for (i, floe) in field.floes.iter().enumerate() {
        floe_prism_core(&floe.polygon, floe.thickness, r)
            .unwrap_or_else(|e| panic!("floe {i} {:?} rejected: {e}", floe.polygon));
        let n = floe.polygon.len();
        assert!(n >= 3);
        for k in 0..n {
            let (a, b, c) = (
                floe.polygon[k],
                floe.polygon[(k + 1) % n],
                floe.polygon[(k + 2) % n],
            );
            let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
            assert!(turn > 0.0, "floe {i} not strictly convex CCW at vertex {k}");
            assert!(a[0] >= lo[0] && a[0] <= hi[0] && a[1] >= lo[1] && a[1] <= hi[1]);
        }
        assert!(floe.thickness > 2.0 * r);
        assert_eq!(floe.z, None);
        assert_eq!(floe.velocity, [0.0; 3]);
        assert_eq!(floe.angular_velocity, [0.0; 3]);
        total += area(&floe.polygon);
    }
    let c = total / region_area(p);
    assert!(
        (c - report.concentration).abs() <= 1e-9,
        "{c} vs {}",
        report.concentration
    );
    let mean = total / field.floes.len() as f64;
    assert!((mean - report.mean_area).abs() <= 1e-9 * mean);
}

#[test]
fn manual_example_statistics() {
    for regularity in [0.0, 0.5, 1.0] {
        let p = VoronoiParams {
            regularity,
            ..manual(1)
        };
        let (field, report) = generated(&p);
        check_field(&p, &field, &report);
        println!(
            "regularity {regularity}: {} floes, c = {:.6}, mean area {:.4} m², removed {:?}",
            report.floes, report.concentration, report.mean_area, report.removed
        );
        assert!(
            report.floes >= 195 && report.floes <= 200,
            "{}",
            report.floes
        );
        assert!((report.concentration - 0.8).abs() <= 0.008);
        let nominal = 0.8 * region_area(&p) / 200.0;
        assert!(
            (report.mean_area - nominal).abs() <= 0.05 * nominal,
            "mean area {} vs {nominal}",
            report.mean_area
        );
    }
}

#[test]
fn concentration_is_reached() {
    for c in [0.3, 0.6, 0.8, 0.95, 1.0] {
        for seed in [1, 2, 3] {
            let p = VoronoiParams {
                concentration: c,
                ..manual(seed)
            };
            let (field, report) = generated(&p);
            check_field(&p, &field, &report);
            println!(
                "c {c} seed {seed}: achieved {:.6}, {} floes, mean area {:.4}",
                report.concentration, report.floes, report.mean_area
            );
            assert!(
                (report.concentration - c).abs() <= 0.01 * c,
                "target {c}, achieved {}",
                report.concentration
            );
        }
    }
}

#[test]
fn every_floe_is_accepted_by_the_solver() {
    let cases = [
        // Large radius relative to the floes: some cells must be cleaned or dropped.
        VoronoiParams {
            floes: 400,
            dilation_radius: 0.2,
            concentration: 0.5,
            ..manual(7)
        },
        // Many small floes.
        VoronoiParams {
            floes: 3000,
            concentration: 0.9,
            ..manual(11)
        },
        // No dilation.
        VoronoiParams {
            dilation_radius: 0.0,
            concentration: 1.0,
            ..manual(5)
        },
        // Thickness distributions.
        VoronoiParams {
            thickness: Thickness::Uniform { min: 0.3, max: 1.2 },
            regularity: 0.3,
            ..manual(9)
        },
        VoronoiParams {
            thickness: Thickness::Normal {
                mean: 0.2,
                std: 0.2,
            },
            ..manual(10)
        },
        // A small, elongated region and a handful of floes.
        VoronoiParams {
            region: [[3.0, 1.0], [-2.0, 0.0]],
            floes: 3,
            concentration: 0.7,
            ..manual(4)
        },
        VoronoiParams {
            floes: 1,
            ..manual(4)
        },
        VoronoiParams {
            floes: 2,
            ..manual(4)
        },
    ];
    for p in &cases {
        let (field, report) = generated(p);
        check_field(p, &field, &report);
        assert!(!field.floes.is_empty());
        println!(
            "{} floes requested, {} kept, c {:.5} (target {}), removed: {}",
            p.floes,
            report.floes,
            report.concentration,
            p.concentration,
            report.removed.len()
        );
        if report.removed.len() < p.floes / 20 {
            assert!((report.concentration - p.concentration).abs() <= 0.01 * p.concentration);
        }
    }
}

#[test]
fn thickness_distributions() {
    let (field, _) = generated(&VoronoiParams {
        thickness: Thickness::Uniform { min: 0.3, max: 1.2 },
        ..manual(3)
    });
    let h: Vec<f64> = field.floes.iter().map(|f| f.thickness).collect();
    assert!(h.iter().all(|&h| (0.3..=1.2).contains(&h)));
    let mean = h.iter().sum::<f64>() / h.len() as f64;
    assert!((mean - 0.75).abs() < 0.06, "{mean}");

    let (field, _) = generated(&VoronoiParams {
        thickness: Thickness::Normal {
            mean: 1.0,
            std: 0.2,
        },
        ..manual(3)
    });
    let h: Vec<f64> = field.floes.iter().map(|f| f.thickness).collect();
    let mean = h.iter().sum::<f64>() / h.len() as f64;
    let std = (h.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / h.len() as f64).sqrt();
    assert!(
        (mean - 1.0).abs() < 0.04 && (std - 0.2).abs() < 0.04,
        "{mean} {std}"
    );

    // Truncated to more than 2r + 1e-3.
    let (field, _) = generated(&VoronoiParams {
        thickness: Thickness::Normal {
            mean: 0.12,
            std: 0.3,
        },
        ..manual(3)
    });
    assert!(field.floes.iter().all(|f| f.thickness > 0.1 + 1e-3));
}

fn coefficient_of_variation(field: &IceField) -> f64 {
    let a: Vec<f64> = field.floes.iter().map(|f| area(&f.polygon)).collect();
    let mean = a.iter().sum::<f64>() / a.len() as f64;
    (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / a.len() as f64).sqrt() / mean
}

#[test]
fn regularity_makes_sizes_uniform() {
    for seed in [1, 2] {
        let cv = |regularity| {
            coefficient_of_variation(
                &generated(&VoronoiParams {
                    regularity,
                    ..manual(seed)
                })
                .0,
            )
        };
        let (random, half, regular) = (cv(0.0), cv(0.5), cv(1.0));
        println!("seed {seed}: CV of areas {random:.4} (0), {half:.4} (0.5), {regular:.4} (1)");
        assert!(regular < 0.5 * random, "{regular} vs {random}");
        assert!(half < random);
    }
}

fn bits(field: &IceField) -> Vec<u64> {
    let mut out = vec![field.dilation_radius.to_bits()];
    for f in &field.floes {
        out.extend(f.polygon.iter().flatten().map(|v| v.to_bits()));
        out.push(f.thickness.to_bits());
        out.push(f.z.map_or(u64::MAX, f64::to_bits));
        out.extend(
            f.velocity
                .iter()
                .chain(&f.angular_velocity)
                .map(|v| v.to_bits()),
        );
    }
    out
}

#[test]
fn same_seed_same_field_different_seed_different() {
    let p = VoronoiParams {
        regularity: 0.4,
        thickness: Thickness::Normal {
            mean: 0.6,
            std: 0.1,
        },
        ..manual(42)
    };
    let (a, ra) = generated(&p);
    let (b, rb) = generated(&p);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(ra, rb);
    let (c, _) = generated(&VoronoiParams { seed: 43, ..p });
    assert_ne!(bits(&a), bits(&c));
}

fn parameter_error(p: VoronoiParams) -> String {
    match generate(&p) {
        Err(FieldError::Parameters(m)) => m,
        other => panic!("{p:?}: expected a parameter error, got {other:?}"),
    }
}

#[test]
fn bad_parameters_name_the_key() {
    let cases: Vec<(VoronoiParams, &str)> = vec![
        (
            VoronoiParams {
                region: [[0.0, 0.0], [0.0, 5.0]],
                ..manual(1)
            },
            "ice.field.region",
        ),
        (
            VoronoiParams {
                region: [[0.0, 0.0], [f64::NAN, 5.0]],
                ..manual(1)
            },
            "ice.field.region",
        ),
        (
            VoronoiParams {
                region: [[0.0, 0.0], [f64::INFINITY, 5.0]],
                ..manual(1)
            },
            "ice.field.region",
        ),
        (
            VoronoiParams {
                floes: 0,
                ..manual(1)
            },
            "ice.field.floes",
        ),
        (
            VoronoiParams {
                concentration: 0.0,
                ..manual(1)
            },
            "ice.field.concentration",
        ),
        (
            VoronoiParams {
                concentration: 1.01,
                ..manual(1)
            },
            "ice.field.concentration",
        ),
        (
            VoronoiParams {
                concentration: f64::NAN,
                ..manual(1)
            },
            "ice.field.concentration",
        ),
        (
            VoronoiParams {
                regularity: -0.1,
                ..manual(1)
            },
            "ice.field.regularity",
        ),
        (
            VoronoiParams {
                regularity: 1.5,
                ..manual(1)
            },
            "ice.field.regularity",
        ),
        (
            VoronoiParams {
                dilation_radius: -0.01,
                ..manual(1)
            },
            "ice.dilation_radius",
        ),
        (
            VoronoiParams {
                dilation_radius: f64::NAN,
                ..manual(1)
            },
            "ice.dilation_radius",
        ),
        (
            VoronoiParams {
                thickness: Thickness::Value(0.1),
                ..manual(1)
            },
            "ice.field.thickness",
        ),
        (
            VoronoiParams {
                thickness: Thickness::Value(f64::NAN),
                ..manual(1)
            },
            "ice.field.thickness",
        ),
        (
            VoronoiParams {
                thickness: Thickness::Uniform {
                    min: 0.05,
                    max: 1.0,
                },
                ..manual(1)
            },
            "ice.field.thickness",
        ),
        (
            VoronoiParams {
                thickness: Thickness::Uniform { min: 1.0, max: 0.5 },
                ..manual(1)
            },
            "ice.field.thickness",
        ),
        (
            VoronoiParams {
                thickness: Thickness::Normal {
                    mean: 0.5,
                    std: -1.0,
                },
                ..manual(1)
            },
            "ice.field.thickness",
        ),
        // Cells far too small for the radius.
        (
            VoronoiParams {
                region: [[0.0, 0.0], [1.0, 1.0]],
                floes: 100,
                thickness: Thickness::Value(0.5),
                dilation_radius: 0.2,
                ..manual(1)
            },
            "ice.field.floes",
        ),
    ];
    for (p, key) in cases {
        let m = parameter_error(p);
        assert!(m.starts_with(key), "message {m:?} does not name {key}");
    }
}

fn temp_path(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dilateddem-field-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn field_file_round_trip_is_exact() {
    let (mut field, _) = generated(&VoronoiParams {
        thickness: Thickness::Normal {
            mean: 0.7,
            std: 0.15,
        },
        regularity: 0.25,
        ..manual(8)
    });
    // Awkward values too: an initial state, tiny and huge numbers, -0.
    field.floes[0].z = Some(-0.123_456_789_012_345_68);
    field.floes[0].velocity = [1.0 / 3.0, -0.0, 1e-300];
    field.floes[1].angular_velocity = [std::f64::consts::PI, 5e-324, -1.7976931348623157e308];
    let path = temp_path("round_trip.json");
    field.write(&path).unwrap();
    let back = IceField::read(&path).unwrap();
    assert_eq!(back, field);
    assert_eq!(bits(&back), bits(&field));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\n  \"floes\": ["), "not pretty JSON");
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn the_interfaces_example_reads() {
    let path = temp_path("example.json");
    std::fs::write(
        &path,
        r#"{
  "dilation_radius": 0.05,
  "floes": [
    {
      "polygon": [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [0.0, 2.0]],
      "thickness": 0.5,
      "z": null,
      "velocity": [0.0, 0.0, 0.0],
      "angular_velocity": [0.0, 0.0, 0.0]
    },
    { "polygon": [[5.0, 0.0], [6.0, 0.0], [5.5, 1.0]], "thickness": 0.4, "z": -0.01 }
  ]
}"#,
    )
    .unwrap();
    let field = IceField::read(&path).unwrap();
    assert_eq!(field.floes.len(), 2);
    assert_eq!(field.floes[1].z, Some(-0.01));
    assert_eq!(field.floes[1].velocity, [0.0; 3]);
    std::fs::remove_file(&path).unwrap();
}

/// Writes `text` as a field file and returns the error message of reading it.
fn read_error(name: &str, text: &str) -> String {
    let path = temp_path(name);
    std::fs::write(&path, text).unwrap();
    let result = IceField::read(&path);
    std::fs::remove_file(&path).unwrap();
    match result {
        Err(e @ FieldError::Invalid { .. }) => {
            let m = e.to_string();
            assert!(
                m.starts_with(&path.display().to_string()),
                "{m:?} does not name the path"
            );
            assert!(m.contains(name));
            m
        }
        other => panic!("{name}: expected an invalid-file error, got {other:?}"),
    }
}

const FLOE0: &str = r#"{ "polygon": [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0]], "thickness": 0.5 }"#;

#[test]
fn bad_field_files_name_path_and_key() {
    let m = read_error(
        "nan.json",
        &format!(
            "{{\n  \"dilation_radius\": 0.05,\n  \"floes\": [\n    {FLOE0},\n    {{ \"polygon\": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],\n      \"thickness\": NaN }}\n  ]\n}}\n"
        ),
    );
    println!("{m}");
    assert!(m.contains("line 6"), "{m}");

    let m = read_error(
        "missing_thickness.json",
        &format!(
            "{{\n  \"dilation_radius\": 0.05,\n  \"floes\": [\n    {FLOE0},\n    {FLOE0},\n    {{ \"polygon\": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]] }}\n  ]\n}}\n"
        ),
    );
    println!("{m}");
    assert!(
        m.contains("floes[2]") && m.contains("thickness") && m.contains("line 6"),
        "{m}"
    );

    let m = read_error(
        "negative_thickness.json",
        &format!(
            "{{\n  \"dilation_radius\": 0.05,\n  \"floes\": [\n    {FLOE0},\n    {FLOE0},\n    {FLOE0},\n    {{ \"polygon\": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], \"thickness\": -0.5 }}\n  ]\n}}\n"
        ),
    );
    println!("{m}");
    assert!(
        m.ends_with("floes[3].thickness: must be > 0, got -0.5"),
        "{m}"
    );

    let m = read_error(
        "two_points.json",
        "{ \"dilation_radius\": 0.05, \"floes\": [ { \"polygon\": [[0.0, 0.0], [1.0, 0.0]], \"thickness\": 0.5 } ] }",
    );
    println!("{m}");
    assert!(m.contains("floes[0].polygon"), "{m}");

    let m = read_error(
        "missing_polygon.json",
        &format!("{{ \"floes\": [ {FLOE0}, {{ \"thickness\": 0.5 }} ] }}"),
    );
    assert!(m.contains("floes[1]") && m.contains("polygon"), "{m}");

    let m = read_error(
        "unknown_key.json",
        &format!("{{ \"floes\": [ {FLOE0}, {{ \"polygon\": [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], \"thickness\": 0.5, \"colour\": 1 }} ] }}"),
    );
    assert!(m.contains("floes[1]") && m.contains("colour"), "{m}");

    let m = read_error(
        "negative_radius.json",
        &format!("{{ \"dilation_radius\": -1.0, \"floes\": [ {FLOE0} ] }}"),
    );
    assert!(m.contains("dilation_radius"), "{m}");

    let m = read_error(
        "infinity.json",
        &format!("{{ \"dilation_radius\": Infinity, \"floes\": [ {FLOE0} ] }}"),
    );
    assert!(m.contains("line 1"), "{m}");

    // A missing file is an I/O error naming the path.
    let missing = temp_path("does_not_exist.json");
    match IceField::read(&missing) {
        Err(e @ FieldError::Io { .. }) => assert!(e.to_string().contains("does_not_exist.json")),
        other => panic!("expected an I/O error, got {other:?}"),
    }
}

#[test]
fn writing_an_invalid_field_is_refused() {
    let (mut field, _) = generated(&manual(2));
    field.floes[5].thickness = f64::NAN;
    let path = temp_path("invalid_write.json");
    match field.write(&path) {
        Err(FieldError::Invalid { message, .. }) => {
            assert!(message.starts_with("floes[5].thickness"), "{message}")
        }
        other => panic!("expected an invalid-field error, got {other:?}"),
    }
    assert!(!path.exists());
}

#[test]
fn dropped_cells_are_reported_and_the_concentration_kept() {
    let p = VoronoiParams {
        floes: 2000,
        dilation_radius: 0.12,
        thickness: Thickness::Value(0.5),
        concentration: 0.3,
        ..manual(21)
    };
    let (field, report) = generated(&p);
    check_field(&p, &field, &report);
    println!(
        "{} of {} kept, c {:.6}, first removed: {:?}",
        report.floes,
        p.floes,
        report.concentration,
        report.removed.first()
    );
    assert!(!report.removed.is_empty());
    assert!(report
        .removed
        .iter()
        .all(|m| m.starts_with("cell ") && m.contains("dropped")));
    assert!((report.concentration - 0.3).abs() <= 0.003);
}
