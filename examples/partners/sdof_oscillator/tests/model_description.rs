//! `modelDescription.xml` lists exactly the variables of `sdof_oscillator::instance::VARIABLES`:
//! same order, names, value references (= index), causalities, units and start values; the
//! GUID is the crate's; every output is in `<Outputs>` and `<InitialUnknowns>` with no
//! dependencies.

use sdof_oscillator::instance::{Causality, GUID, VARIABLES};

fn xml() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/modelDescription.xml"))
        .expect("modelDescription.xml")
}

fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

#[test]
fn variables_match_the_rust_table() {
    let xml = xml();
    let vars: Vec<&str> = xml.split("<ScalarVariable ").skip(1).collect();
    assert_eq!(vars.len(), VARIABLES.len(), "number of variables");
    for (i, (text, v)) in vars.iter().zip(&VARIABLES).enumerate() {
        let tag = &format!(" {}", &text[..text.find('>').unwrap()]);
        let real = &text[text.find("<Real").expect("a Real variable")..];
        let real = &real[..real.find("/>").unwrap()];
        assert_eq!(attr(tag, "name"), Some(v.name), "name of variable {i}");
        let vr = i.to_string();
        assert_eq!(attr(tag, "valueReference"), Some(vr.as_str()), "{}", v.name);
        assert_eq!(
            attr(tag, "causality"),
            Some(v.causality.as_str()),
            "{}",
            v.name
        );
        assert_eq!(attr(tag, "description"), Some(v.description), "{}", v.name);
        let unit = (!v.unit.is_empty()).then_some(v.unit);
        assert_eq!(attr(real, "unit"), unit, "unit of {}", v.name);
        let variability = match v.causality {
            Causality::Parameter => "fixed",
            _ => "continuous",
        };
        assert_eq!(attr(tag, "variability"), Some(variability), "{}", v.name);
        let start = attr(real, "start").map(|s| s.parse::<f64>().unwrap());
        if v.causality == Causality::Output {
            assert_eq!(start, None, "no start for output {}", v.name);
        } else {
            assert_eq!(start, Some(v.start), "start of {}", v.name);
        }
    }
}

#[test]
fn guid_capabilities_and_model_structure() {
    let xml = xml();
    assert!(xml.contains(&format!("guid=\"{GUID}\"")), "GUID");
    for s in [
        "fmiVersion=\"2.0\"",
        "modelIdentifier=\"SdofOscillator\"",
        "canHandleVariableCommunicationStepSize=\"true\"",
        "canGetAndSetFMUstate=\"true\"",
        "canSerializeFMUstate=\"true\"",
        "needsExecutionTool=\"false\"",
    ] {
        assert!(xml.contains(s), "{s}");
    }
    let expected: Vec<String> = (0..VARIABLES.len())
        .filter(|&i| VARIABLES[i].causality == Causality::Output)
        .map(|i| format!("<Unknown index=\"{}\" dependencies=\"\"/>", i + 1))
        .collect();
    for name in ["Outputs", "InitialUnknowns"] {
        let s = xml.find(&format!("<{name}>")).unwrap();
        let e = xml.find(&format!("</{name}>")).unwrap();
        let found: Vec<String> = xml[s..e]
            .lines()
            .map(str::trim)
            .filter(|l| l.starts_with("<Unknown"))
            .map(String::from)
            .collect();
        assert_eq!(found, expected, "{name}");
    }
}
