//! The elastica binary end to end: its branch points at λ = k², the first
//! buckled branch on √λ·π = 2K(m), the branch files it writes read back
//! and validated, and the diagram a PNG.

use crate::common::*;
use continuation::Branch;

const ELASTICA: &str = env!("CARGO_BIN_EXE_elastica");

#[test]
fn elastica_runs_end_to_end() {
    let dir = scratch("elastica");
    let out = dir.join("out");
    let r = run(
        ELASTICA,
        &["--out", out.to_str().unwrap_or("out"), "--quiet"],
    );
    assert_eq!(r.code, Some(0), "{}", r.describe());
    let summary = json(&out.join("summary.json"));
    let points = summary["branch_points"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    assert_eq!(points.len(), 3, "{summary}");
    for p in &points {
        let k = p["k"].as_f64().unwrap_or(f64::NAN);
        let lambda = p["lambda"].as_f64().unwrap_or(f64::NAN);
        assert!((lambda - k * k).abs() < 1e-8 * k * k, "{p}");
    }
    let switched = summary["switched"].as_array().cloned().unwrap_or_default();
    assert_eq!(switched.len(), 6, "{summary}");
    for s in &switched {
        assert_eq!(s["end_lambda"].as_f64(), Some(12.0), "{s}");
        if s["k"].as_u64() == Some(1) {
            let e = s["max_elliptic_error"].as_f64().unwrap_or(f64::NAN);
            assert!(e < 1e-8, "{s}");
        }
    }
    let trivial = Branch::read_json(&out.join("trivial.json")).unwrap_or_else(|e| panic!("{e}"));
    let located: Vec<f64> = trivial.bifurcations().map(|p| p.lambda).collect();
    assert_eq!(located.len(), 3);
    assert!(trivial.bifurcations().all(|p| p.null_direction.is_some()));
    for k in 1..=3 {
        for side in ["forward", "backward"] {
            let name = format!("buckled-k{k}-{side}.json");
            let b = Branch::read_json(&out.join(&name)).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(b.points.len() > 10, "{name}: {} points", b.points.len());
        }
    }
    let png = std::fs::read(out.join("diagram.png")).unwrap_or_default();
    assert!(png.len() > 10_000 && png.starts_with(&[0x89, b'P', b'N', b'G']));
    let bad = run(ELASTICA, &["--bogus"]);
    assert_eq!(bad.code, Some(2), "{}", bad.describe());
    let _ = std::fs::remove_dir_all(&dir);
}
