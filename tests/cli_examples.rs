//! Every example scenario runs end to end through `dilateddem run` (shortened with
//! `--duration`) and writes the results folder of interfaces.md.

use std::path::Path;
use std::process::Command;

#[test]
fn every_example_runs_with_the_cli() {
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut scenarios: Vec<_> = std::fs::read_dir(&examples)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenarios.sort();
    assert!(scenarios.len() >= 3, "examples: {scenarios:?}");
    for scenario in scenarios {
        let out = std::env::temp_dir().join(format!(
            "dilateddem-example-{}",
            scenario.file_stem().unwrap().to_string_lossy()
        ));
        let _ = std::fs::remove_dir_all(&out);
        let status = Command::new(env!("CARGO_BIN_EXE_dilateddem"))
            .args([
                "run",
                scenario.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--duration",
                "0.1",
                "--quiet",
            ])
            .status()
            .unwrap();
        assert!(status.success(), "{} failed: {status}", scenario.display());
        let loads = std::fs::read_to_string(out.join("loads.csv")).unwrap();
        let header = loads.lines().next().unwrap();
        assert!(
            header.starts_with("time,") && header.ends_with(".Mz"),
            "{}: header {header}",
            scenario.display()
        );
        assert!(
            loads.lines().count() >= 5,
            "{}: {} rows",
            scenario.display(),
            loads.lines().count()
        );
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        assert_eq!(summary["complete"], serde_json::Value::Bool(true));
        for key in [
            "floes",
            "time_step",
            "steps",
            "wall_seconds",
            "element_steps_per_second",
            "real_time_factor",
            "structures",
        ] {
            assert!(
                summary.get(key).is_some(),
                "{}: summary lacks {key}",
                scenario.display()
            );
        }
        assert!(out.join("floes.csv").exists());
    }
}

#[test]
fn every_bad_scenario_exits_with_code_2_and_names_the_file_and_the_problem() {
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bad");
    let mut checked = 0;
    for entry in std::fs::read_dir(&bad).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let expect = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{} states no message", path.display()));
        let output = Command::new(env!("CARGO_BIN_EXE_dilateddem"))
            .args(["check", path.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(
            output.status.code(),
            Some(2),
            "{}: exit {:?}, stderr {stderr}",
            path.display(),
            output.status.code()
        );
        assert!(
            stderr.contains(expect.trim()),
            "{}: stderr lacks `{expect}`: {stderr}",
            path.display()
        );
        let name = path.file_name().unwrap().to_string_lossy();
        assert!(
            stderr.contains(name.as_ref()) || stderr.contains(".stl") || stderr.contains(".json"),
            "{}: stderr does not name the file: {stderr}",
            path.display()
        );
        checked += 1;
    }
    assert!(checked >= 11, "only {checked} bad scenarios");
}
