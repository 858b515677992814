//! Malformed checkpoints and branch files, bad options and bad starts give
//! typed errors that name what is wrong, never a panic or a hang; a branch
//! with located points reads back.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::common::*;
use bvp_core::Scheme;
use continuation::*;
use proptest::prelude::*;
use serde_json::Value;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("contbvp-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    dir.join(name)
}

/// A checkpoint of three Bratu steps of `algorithm` with a located λ point
/// and a monitor, as JSON text.
fn checkpoint_text(name: &str, algorithm: Algorithm) -> String {
    let p = bratu();
    let start = bratu_start(Scheme::Order6);
    let path = scratch(name);
    let cont = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .monitor("u'(0)", |s| s.node(0)[1])
        .event(Event::lambda(0.15))
        .checkpoint(&path);
    let mut stepper = cont
        .start(&start, algorithm)
        .unwrap_or_else(|e| panic!("{e}"));
    for _ in 0..3 {
        assert!(stepper.next().is_some());
    }
    assert!(
        stepper.branch().lambda_points().count() == 1,
        "the λ point is located within three steps"
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn pc_checkpoint() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| checkpoint_text("pc.json", predictor_corrector(6)))
}

fn sweep_checkpoint() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| {
        checkpoint_text(
            "sweep.json",
            sweep(vec![0.1; 6], continuation::Direction::Forward),
        )
    })
}

/// Resumes from `text` written to a file of its own.
fn resume_text(name: &str, text: &str) -> Result<usize, ContinuationError> {
    let path = scratch(name);
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{e}"));
    let p = bratu();
    let cont = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .monitor("u'(0)", |s| s.node(0)[1]);
    cont.resume(&path).map(|s| s.branch().points.len())
}

fn edited(text: &str, edit: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}"));
    edit(&mut v);
    v.to_string()
}

fn method(v: &mut Value) -> &mut Value {
    let state = &mut v["state"];
    if state.get("PredictorCorrector").is_some() {
        &mut state["PredictorCorrector"]
    } else {
        &mut state["Sweep"]
    }
}

fn expect_checkpoint_error(name: &str, text: &str, mentions: &str) {
    match resume_text(name, text) {
        Err(e @ ContinuationError::Checkpoint { .. }) => {
            let m = e.to_string();
            assert!(m.contains(name), "{name}: the message names no file: {m}");
            assert!(m.contains(mentions), "{name}: {m}");
        }
        Err(e) => panic!("{name}: not a checkpoint error: {e}"),
        Ok(n) => panic!("{name}: resumed a malformed checkpoint with {n} points"),
    }
}

#[test]
fn a_checkpoint_after_a_located_point_resumes_and_its_branch_reads_back() {
    for text in [pc_checkpoint(), sweep_checkpoint()] {
        assert!(!text.contains("NaN") && !text.contains("null,\"solution\""));
        let n = resume_text("good.json", text).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(n, 4);
        let v: Value = serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}"));
        let back = Branch::from_json(&v["branch"].to_string()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.lambda_points().count(), 1);
        assert!(back.special.iter().all(|p| p.tau.is_finite()));
    }
}

#[test]
fn malformed_checkpoints_name_the_file_and_the_field() {
    let text = pc_checkpoint();
    let drop_y = edited(text, |v| {
        if let Some(y) = v["branch"]["points"][2]["solution"]["y"].as_array_mut() {
            y.pop();
        }
    });
    expect_checkpoint_error("drop-y.json", &drop_y, "points[2].solution");
    let short_tangent = edited(text, |v| {
        if let Some(y) = method(v)["state"]["tangent"]["function"]["y"].as_array_mut() {
            y.truncate(3);
        }
    });
    expect_checkpoint_error("short-tangent.json", &short_tangent, "tangent");
    let dims = edited(text, |v| {
        for p in v["branch"]["points"].as_array_mut().into_iter().flatten() {
            p["solution"]["dims"]["n"] = Value::from(3);
        }
    });
    expect_checkpoint_error("dims.json", &dims, "points[0].solution");
    let no_points = edited(text, |v| v["branch"]["points"] = Value::Array(vec![]));
    expect_checkpoint_error("no-points.json", &no_points, "no points");
    let step = edited(text, |v| method(v)["state"]["step"] = Value::from(-0.5));
    expect_checkpoint_error("negative-step.json", &step, "state.step");
    let bounds = edited(text, |v| v["lambda_bounds"] = serde_json::json!([2.0, 1.0]));
    expect_checkpoint_error("inverted-bounds.json", &bounds, "lambda_bounds");
    let nan_bounds = edited(text, |v| {
        v["lambda_bounds"] = serde_json::json!([null, 1.0])
    });
    expect_checkpoint_error("nan-bounds.json", &nan_bounds, "expected f64");
    let version = edited(text, |v| v["version"] = Value::from(1));
    expect_checkpoint_error("version.json", &version, "version");
    let lambda = edited(text, |v| {
        v["branch"]["points"][1]["lambda"] = Value::from(7.5)
    });
    expect_checkpoint_error("lambda.json", &lambda, "points[1].lambda");
    let special = edited(text, |v| {
        v["branch"]["special"][0]["index"] = Value::from(40)
    });
    expect_checkpoint_error("special.json", &special, "special[0]");
    expect_checkpoint_error("truncated.json", &text[..text.len() / 2], "EOF");
}

#[test]
fn a_sweep_checkpoint_with_a_bad_schedule_is_refused() {
    let text = sweep_checkpoint();
    let empty = edited(text, |v| {
        method(v)["options"]["step_schedule"] = Value::Array(vec![])
    });
    expect_checkpoint_error("empty-schedule.json", &empty, "step_schedule");
    let negative = edited(text, |v| {
        method(v)["options"]["step_schedule"][4] = Value::from(-1.0)
    });
    expect_checkpoint_error("negative-schedule.json", &negative, "step_schedule");
}

#[test]
fn bad_bounds_are_refused_at_the_start() {
    let p = bratu();
    let start = bratu_start(Scheme::Order6);
    for (lo, hi) in [(f64::NAN, 1.0), (0.0, f64::NAN), (2.0, 1.0), (1.0, 1.0)] {
        let r = Continuation::new(&p, options(Scheme::Order6))
            .quiet(true)
            .lambda_bounds(lo, hi)
            .run(&start, predictor_corrector(3));
        assert!(
            matches!(
                r,
                Err(ContinuationError::InvalidOption {
                    name: "lambda_bounds",
                    ..
                })
            ),
            "[{lo}, {hi}]: {r:?}"
        );
    }
    let r = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .continuity(ContinuityOptions {
            max_angle_degrees: f64::NAN,
            ..ContinuityOptions::default()
        })
        .run(&start, predictor_corrector(3));
    assert!(matches!(r, Err(ContinuationError::InvalidOption { .. })));
    let refused = |location: LocationOptions, name: &str, value: f64| {
        let r = Continuation::new(&p, options(Scheme::Order6))
            .quiet(true)
            .location(location)
            .run(&start, predictor_corrector(3));
        assert!(
            matches!(&r, Err(ContinuationError::InvalidOption { name: n, .. }) if *n == name),
            "{name} = {value}: {r:?}"
        );
    };
    for factor in [0.5, f64::NAN, f64::INFINITY] {
        let location = LocationOptions {
            bracket_tolerance_factor: factor,
            ..LocationOptions::default()
        };
        refused(location, "location.bracket_tolerance_factor", factor);
    }
    for factor in [0.0, -1e-3, 2.0, f64::NAN] {
        let location = LocationOptions {
            refinement_factor: factor,
            ..LocationOptions::default()
        };
        refused(location, "location.refinement_factor", factor);
    }
}

#[test]
fn a_branch_file_with_a_bad_field_is_refused_with_its_path() {
    let v: Value = serde_json::from_str(pc_checkpoint()).unwrap_or_else(|e| panic!("{e}"));
    let mut branch = v["branch"].clone();
    branch["points"][1]["solution"]["mesh"][3] = Value::from(-1.0);
    let path = scratch("branch.json");
    std::fs::write(&path, branch.to_string()).unwrap_or_else(|e| panic!("{e}"));
    match Branch::read_json(&path) {
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.contains("branch.json") && m.contains("points[1].solution"),
                "{m}"
            );
        }
        Ok(_) => panic!("a non-monotone mesh was accepted"),
    }
}

#[test]
fn a_monitor_without_a_value_is_written_as_null_and_read_back() {
    let p = bratu();
    let start = bratu_start(Scheme::Order6);
    let r = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .monitor("none", |_| f64::NAN)
        .run(&start, predictor_corrector(2))
        .unwrap_or_else(|e| panic!("{e}"));
    let text = r.branch.to_json().unwrap_or_else(|e| panic!("{e}"));
    assert!(!text.contains("NaN"));
    let back = Branch::from_json(&text).unwrap_or_else(|e| panic!("{e}"));
    assert!(back.points.iter().all(|p| p.monitors[0].is_nan()));
}

/// One mutation of a JSON document: a number replaced by null, a string, a
/// huge or negative value; an array truncated, emptied or reordered.
#[derive(Clone, Debug)]
enum Mutation {
    Null,
    Text,
    Number(f64),
    Truncate,
    Empty,
    Reverse,
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        Just(Mutation::Null),
        Just(Mutation::Text),
        prop_oneof![Just(-1.0), Just(0.0), Just(1e300), Just(3.5)].prop_map(Mutation::Number),
        Just(Mutation::Truncate),
        Just(Mutation::Empty),
        Just(Mutation::Reverse),
    ]
}

/// Applies `m` to the `k`-th node (depth-first, wrapping) of `v`.
fn mutate(v: &mut Value, k: usize, m: &Mutation) {
    fn count(v: &Value) -> usize {
        1 + match v {
            Value::Array(a) => a.iter().map(count).sum(),
            Value::Object(o) => o.values().map(count).sum(),
            _ => 0,
        }
    }
    fn visit(v: &mut Value, k: &mut usize, m: &Mutation) -> bool {
        if *k == 0 {
            match (m, &mut *v) {
                (Mutation::Null, _) => *v = Value::Null,
                (Mutation::Text, _) => *v = Value::from("x"),
                (Mutation::Number(x), _) => *v = Value::from(*x),
                (Mutation::Truncate, Value::Array(a)) => a.truncate(a.len() / 2),
                (Mutation::Empty, Value::Array(a)) => a.clear(),
                (Mutation::Reverse, Value::Array(a)) => a.reverse(),
                (_, other) => *other = Value::from(-7),
            }
            return true;
        }
        *k -= 1;
        match v {
            Value::Array(a) => a.iter_mut().any(|x| visit(x, k, m)),
            Value::Object(o) => o.values_mut().any(|x| visit(x, k, m)),
            _ => false,
        }
    }
    let mut k = k % count(v);
    visit(v, &mut k, m);
}

fn mutated(text: &str, k: usize, m: &Mutation) -> String {
    edited(text, |v| mutate(v, k, m))
}

fn resume_mutated(name: &Path, text: &str) -> Result<(), String> {
    std::fs::write(name, text).map_err(|e| e.to_string())?;
    let p = bratu();
    let cont = Continuation::new(&p, options(Scheme::Order6))
        .quiet(true)
        .monitor("u'(0)", |s| s.node(0)[1]);
    match cont.resume(name) {
        // A mutation that leaves a valid run (a changed option within its
        // range, a changed diagnostic) must also step.
        Ok(mut stepper) => {
            stepper.next();
            Ok(())
        }
        Err(e) => {
            let m = e.to_string();
            if m.is_empty() {
                Err("an empty message".into())
            } else {
                Ok(())
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Any single mutation of a checkpoint gives a typed error or a run
    /// that steps: never a panic.
    #[test]
    fn mutated_checkpoints_never_panic(k in 0usize..100_000, m in mutation(), sweep in any::<bool>()) {
        let text = if sweep { sweep_checkpoint() } else { pc_checkpoint() };
        let name = scratch(&format!("mutated-{k}.json"));
        prop_assert!(resume_mutated(&name, &mutated(text, k, &m)).is_ok());
        let _ = std::fs::remove_file(&name);
    }

    /// Any single mutation of a branch file gives a typed error or a
    /// branch that validates and evaluates.
    #[test]
    fn mutated_branch_files_never_panic(k in 0usize..100_000, m in mutation()) {
        let v: Value = serde_json::from_str(pc_checkpoint()).unwrap_or_else(|e| panic!("{e}"));
        let text = mutated(&v["branch"].to_string(), k, &m);
        if let Ok(b) = Branch::from_json(&text) {
            for p in b.all_points() {
                let y = p.solution.eval(0.5);
                prop_assert!(y.iter().all(|x| x.is_finite()));
            }
            prop_assert!(b.to_json().is_ok());
        }
    }
}
