//! Command-line flags shared by the example binaries.

use std::path::PathBuf;

use bvp_core::{Scheme, SolverOptions};
use continuation::ContinuityOptions;

use crate::pipeline::RunSettings;

/// Flags of `rolling-disk` and `rolling-ball`.
#[derive(Clone, Debug)]
pub struct Args {
    /// Scenario name (binary-specific; the first is the default).
    pub scenario: String,
    /// How the start solution is reached (binary-specific; the first is
    /// the default).
    pub start: String,
    /// Output directory; default `out/<scenario>/`.
    pub out: PathBuf,
    /// Relative tolerance; default the paper's for the scenario.
    pub rtol: Option<f64>,
    /// Collocation scheme: `--order 4` or `--order 6` (Lobatto IIIA with 3
    /// or 4 points; order 6 is the default).
    pub scheme: Scheme,
    /// No progress lines.
    pub quiet: bool,
    /// Number of steps of the scenario's last continuation round; default
    /// the paper's (see [`schedule`]).
    pub steps: Option<usize>,
    /// Accept every converged solve, as the paper's algorithms are written
    /// (`--no-continuity-checks`); default false.
    pub unchecked: bool,
}

/// The paper's steplength schedule σ_max cut or extended to `steps` steps,
/// an extension repeating its last steplength.
pub fn schedule(paper: &[f64], steps: Option<usize>) -> Vec<f64> {
    let Some(steps) = steps else {
        return paper.to_vec();
    };
    let last = paper.last().copied().unwrap_or(1.0);
    (0..steps)
        .map(|j| paper.get(j).copied().unwrap_or(last))
        .collect()
}

/// Errors in the command line.
#[derive(Debug, thiserror::Error)]
pub enum ArgsError {
    /// Unknown flag or scenario.
    #[error("{0}\n{1}")]
    Usage(String, String),
}

/// Parses `std::env::args()`; `scenarios` and `starts` list the valid
/// scenario and start names, the first of each being the default.
pub fn parse(binary: &str, scenarios: &[&str], starts: &[&str]) -> Result<Args, ArgsError> {
    parse_from(binary, scenarios, starts, std::env::args().skip(1))
}

fn usage(binary: &str, scenarios: &[&str], starts: &[&str]) -> String {
    format!(
        "usage: {binary} [--scenario {}] [--start {}] [--out DIR] [--rtol TOL] [--order 4|6] [--steps N] [--no-continuity-checks] [--quiet]",
        scenarios.join("|"),
        starts.join("|")
    )
}

/// Parses the given arguments (without the program name).
pub fn parse_from(
    binary: &str,
    scenarios: &[&str],
    starts: &[&str],
    args: impl Iterator<Item = String>,
) -> Result<Args, ArgsError> {
    let fail = |msg: String| ArgsError::Usage(msg, usage(binary, scenarios, starts));
    let mut scenario = scenarios.first().map(|s| s.to_string()).unwrap_or_default();
    let mut start = starts.first().map(|s| s.to_string()).unwrap_or_default();
    let (mut out, mut rtol, mut scheme, mut quiet) = (None, None, Scheme::Order6, false);
    let mut steps = None;
    let mut unchecked = false;
    let mut args = args.peekable();
    while let Some(flag) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| fail(format!("{name} needs a value")))
        };
        match flag.as_str() {
            "--scenario" => {
                let v = value("--scenario")?;
                if !scenarios.contains(&v.as_str()) {
                    return Err(fail(format!("unknown scenario {v}")));
                }
                scenario = v;
            }
            "--start" => {
                let v = value("--start")?;
                if !starts.contains(&v.as_str()) {
                    return Err(fail(format!("unknown start {v}")));
                }
                start = v;
            }
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--rtol" => {
                let v = value("--rtol")?;
                let t: f64 = v
                    .parse()
                    .map_err(|_| fail(format!("--rtol {v} is not a number")))?;
                if !(t.is_finite() && t > 0.0) {
                    return Err(fail(format!("--rtol {v} must be positive")));
                }
                rtol = Some(t);
            }
            "--order" => {
                scheme = match value("--order")?.as_str() {
                    "4" => Scheme::Order4,
                    "6" => Scheme::Order6,
                    other => return Err(fail(format!("--order {other}: 4 or 6"))),
                }
            }
            "--steps" => {
                let v = value("--steps")?;
                match v.parse::<usize>() {
                    Ok(n) if n > 0 => steps = Some(n),
                    _ => return Err(fail(format!("--steps {v} must be a positive integer"))),
                }
            }
            "--quiet" => quiet = true,
            "--no-continuity-checks" => unchecked = true,
            "--help" | "-h" => return Err(fail(String::new())),
            other => return Err(fail(format!("unknown flag {other}"))),
        }
    }
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&scenario));
    Ok(Args {
        scenario,
        start,
        out,
        rtol,
        scheme,
        quiet,
        steps,
        unchecked,
    })
}

impl Args {
    /// The run settings of these flags, with the solver's `options`.
    pub fn settings(&self, options: SolverOptions, masses: usize) -> RunSettings {
        RunSettings {
            solver: options,
            continuity: if self.unchecked {
                ContinuityOptions::off()
            } else {
                ContinuityOptions::default()
            },
            masses,
            quiet: self.quiet,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(v: &[&str]) -> impl Iterator<Item = String> {
        v.iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .into_iter()
    }

    #[test]
    fn defaults_and_flags() {
        let a =
            parse_from("x", &["a", "b"], &["p", "q"], args(&[])).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (
                a.scenario.as_str(),
                a.start.as_str(),
                a.out,
                a.rtol,
                a.scheme,
                a.quiet
            ),
            (
                "a",
                "p",
                PathBuf::from("out/a"),
                None,
                Scheme::Order6,
                false
            )
        );
        let a = parse_from(
            "x",
            &["a", "b"],
            &["p", "q"],
            args(&[
                "--scenario",
                "b",
                "--start",
                "q",
                "--rtol",
                "1e-7",
                "--order",
                "4",
                "--steps",
                "7",
                "--quiet",
                "--no-continuity-checks",
            ]),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (
                a.scenario.as_str(),
                a.start.as_str(),
                a.rtol,
                a.scheme,
                a.quiet
            ),
            ("b", "q", Some(1e-7), Scheme::Order4, true)
        );
        assert_eq!(a.out, PathBuf::from("out/b"));
        assert_eq!(a.steps, Some(7));
        assert!(a.unchecked);
    }

    #[test]
    fn schedule_cuts_or_extends_the_paper_s() {
        let paper = [40.0, 5.0, 1.0];
        assert_eq!(schedule(&paper, None), paper.to_vec());
        assert_eq!(schedule(&paper, Some(2)), vec![40.0, 5.0]);
        assert_eq!(schedule(&paper, Some(5)), vec![40.0, 5.0, 1.0, 1.0, 1.0]);
    }

    #[test]
    fn bad_input_is_an_error() {
        for bad in [
            &["--scenario", "c"][..],
            &["--start", "r"],
            &["--rtol", "x"],
            &["--rtol", "-1"],
            &["--order", "5"],
            &["--steps", "0"],
            &["--steps", "x"],
            &["--what"],
            &["--out"],
        ] {
            assert!(
                parse_from("x", &["a"], &["p"], args(bad)).is_err(),
                "{bad:?}"
            );
        }
    }
}
