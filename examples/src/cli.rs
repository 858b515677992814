//! Command-line flags shared by the example binaries, their bounds, the
//! help text and the exit statuses.

use std::path::PathBuf;

use bvp_core::{Scheme, SolverOptions};
use continuation::ContinuityOptions;

use crate::note;
use crate::pipeline::RunSettings;

/// Smallest relative tolerance accepted by `--rtol`: the absolute and
/// boundary tolerances are 1e-3 of it, and below 1e-13 a boundary residual
/// of O(1) quantities is rounding.
pub const RTOL_MIN: f64 = 1e-10;
/// Largest relative tolerance accepted by `--rtol`: coarser than 1 % the
/// collocation solutions are no longer accurate enough for the
/// continuation's continuity checks to mean anything.
pub const RTOL_MAX: f64 = 1e-2;
/// Largest `--steps`: every point of a branch is kept in memory and in
/// `branch.json` (about 0.3 MB each for the disk, more for the ball), and a
/// step takes seconds to minutes; the paper's longest round has 22.
pub const STEPS_MAX: usize = 1000;

/// Exit status of a run that finished (the continuation completed its
/// schedule or reached the paper's target).
pub const EXIT_OK: i32 = 0;
/// Exit status of a run that failed with an error (the outputs written so
/// far are kept; `manifest.json` lists them).
pub const EXIT_ERROR: i32 = 1;
/// Exit status of a usage error (unknown flag, bad or out-of-range value).
pub const EXIT_USAGE: i32 = 2;
/// Exit status of a run whose continuation stopped early: every output is
/// written and `summary.json`'s `failure` says why.
pub const EXIT_STOPPED_EARLY: i32 = 3;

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
    /// Locate branch points too (`--branch-points`); default false, since
    /// each step then solves a linear BVP and two determinants more.
    pub branch_points: bool,
    /// Where the continuation writes its checkpoint after every accepted
    /// point (`--checkpoint FILE`).
    pub checkpoint: Option<PathBuf>,
    /// The checkpoint to continue from instead of running the start
    /// homotopy (`--resume FILE`).
    pub resume: Option<PathBuf>,
}

impl Args {
    /// Where this run checkpoints: `--checkpoint`, else the file it resumes
    /// from, else nowhere.
    pub fn checkpoint_path(&self) -> Option<&PathBuf> {
        self.checkpoint.as_ref().or(self.resume.as_ref())
    }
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

/// What a binary accepts: its name, a line saying what it does, and its
/// scenario and start names (the first of each the default).
#[derive(Clone, Copy, Debug)]
pub struct Command<'a> {
    /// Binary name.
    pub name: &'a str,
    /// One line on what it computes.
    pub about: &'a str,
    /// Valid `--scenario` values, the default first.
    pub scenarios: &'a [&'a str],
    /// Valid `--start` values, the default first.
    pub starts: &'a [&'a str],
}

/// What the command line asks for.
#[derive(Clone, Debug)]
pub enum Parsed {
    /// A run with these flags.
    Run(Args),
    /// `--help`: print this text to stdout and exit with [`EXIT_OK`].
    Help(String),
}

/// Errors in the command line: the message, then the usage line.
#[derive(Debug, thiserror::Error)]
pub enum ArgsError {
    /// Unknown flag or scenario, missing or out-of-range value.
    #[error("{0}\n{1}\n(--help for the flags)")]
    Usage(String, String),
}

/// The whole of a binary's `main`: parses the flags (help to stdout with
/// exit 0, a usage error with exit 2), runs `run`, and exits 0 when it
/// finished, 3 when the continuation stopped early (its failure on stderr)
/// and 1 on an error.
pub fn run_binary<E: std::fmt::Display>(
    command: &Command<'_>,
    run: impl FnOnce(&Args) -> Result<Option<String>, E>,
) -> ! {
    let name = command.name;
    let args = match parse(command) {
        Ok(Parsed::Run(args)) => args,
        Ok(Parsed::Help(text)) => {
            let _ = std::io::Write::write_all(&mut std::io::stdout(), text.as_bytes());
            std::process::exit(EXIT_OK);
        }
        Err(e) => {
            note(&format!("{name}: {e}"));
            std::process::exit(EXIT_USAGE);
        }
    };
    let code = match run(&args) {
        Ok(None) => EXIT_OK,
        Ok(Some(failure)) => {
            note(&format!(
                "{name}: the continuation stopped early: {failure} (outputs in {})",
                args.out.display()
            ));
            EXIT_STOPPED_EARLY
        }
        Err(e) => {
            note(&format!("{name}: {e}"));
            EXIT_ERROR
        }
    };
    std::process::exit(code);
}

/// Parses `std::env::args()`.
pub fn parse(command: &Command<'_>) -> Result<Parsed, ArgsError> {
    parse_from(command, std::env::args().skip(1))
}

fn usage(c: &Command<'_>) -> String {
    format!(
        "usage: {} [--scenario {}] [--start {}] [--out DIR] [--rtol TOL] [--order 4|6] [--steps N] [--checkpoint FILE] [--resume FILE] [--no-continuity-checks] [--branch-points] [--quiet] [--help]",
        c.name,
        c.scenarios.join("|"),
        c.starts.join("|")
    )
}

/// `text` broken into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> String {
    wrap_words(text.split_whitespace().map(str::to_string), width)
}

/// The usage line broken between its flags, never inside a `[--flag
/// VALUE]`.
fn wrap_usage(usage: &str, width: usize) -> String {
    let words = usage.split(" [").enumerate().map(|(k, w)| {
        if k == 0 {
            w.to_string()
        } else {
            format!("[{w}")
        }
    });
    wrap_words(words, width)
}

fn wrap_words(words: impl Iterator<Item = String>, width: usize) -> String {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in words {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines.join("\n")
}

/// The `--help` text.
pub fn help(c: &Command<'_>) -> String {
    let default = |names: &[&str]| names.first().copied().unwrap_or("").to_string();
    format!(
        "{about}

{usage}

  --scenario NAME        {scenarios} (default {scenario})
  --start NAME           how the start solution is reached: {starts} (default {start})
  --out DIR              output directory, created if missing (default out/<scenario>);
                         checked to be writable before anything is computed. Each file
                         is written atomically and listed in DIR/manifest.json as it is;
                         a new run into DIR first removes the files the previous run's
                         manifest lists, and no others
  --rtol TOL             relative tolerance of every BVP solve, {rtol_min:e} <= TOL <= {rtol_max:e}
                         (default the paper's for the scenario)
  --order 4|6            Lobatto IIIA collocation of order 4 or 6 (default 6)
  --steps N              steps of the last continuation round, 1 <= N <= {steps_max}
                         (default the paper's σ_max schedule; more steps repeat its last σ_max)
  --checkpoint FILE      write the continuation's state to FILE after every accepted point,
                         and the run's flags to FILE.run.json (a scenario with two rounds
                         also writes the first round's to FILE-<round> beside it)
  --resume FILE          skip the start homotopy and continue the run checkpointed in FILE,
                         which must have been started with the same flags (--out,
                         --checkpoint and --quiet may differ); the branch is the one an
                         uninterrupted run gives, bit for bit. Keeps checkpointing to FILE
                         unless --checkpoint names another file
  --no-continuity-checks accept every converged solve, as the paper's algorithms are written
  --branch-points        locate branch points (sign changes of det[H_x; t^T] on meshes that
                         resolve the linearization) as well as turning points
  --quiet                no progress lines
  -h, --help             this text

exit status: {ok} the run finished (schedule completed or the paper's target reached);
{error} an error (message on stderr, outputs so far kept); {usage_code} a usage error;
{early} the continuation stopped early (all outputs written, summary.json's \"failure\" says why)
",
        about = wrap(&format!("{}: {}", c.name, c.about), 80),
        usage = wrap_usage(&usage(c), 80),
        scenarios = c.scenarios.join(", "),
        scenario = default(c.scenarios),
        starts = c.starts.join(", "),
        start = default(c.starts),
        rtol_min = RTOL_MIN,
        rtol_max = RTOL_MAX,
        steps_max = STEPS_MAX,
        ok = EXIT_OK,
        error = EXIT_ERROR,
        usage_code = EXIT_USAGE,
        early = EXIT_STOPPED_EARLY,
    )
}

/// Parses the given arguments (without the program name).
pub fn parse_from(
    c: &Command<'_>,
    args: impl Iterator<Item = String>,
) -> Result<Parsed, ArgsError> {
    let fail = |msg: String| ArgsError::Usage(msg, usage(c));
    let mut scenario = c
        .scenarios
        .first()
        .map(|s| s.to_string())
        .unwrap_or_default();
    let mut start = c.starts.first().map(|s| s.to_string()).unwrap_or_default();
    let (mut out, mut rtol, mut scheme, mut quiet) = (None, None, Scheme::Order6, false);
    let mut steps = None;
    let mut unchecked = false;
    let mut branch_points = false;
    let (mut checkpoint, mut resume) = (None, None);
    let mut args = args.peekable();
    while let Some(flag) = args.next() {
        // A value is the next argument, unless that is missing, empty or
        // another flag (`--out --quiet` is a forgotten value, not a
        // directory called "--quiet"; write `./--quiet` for that).
        let mut value = |name: &str| match args.next() {
            Some(v) if !v.is_empty() && !v.starts_with("--") => Ok(v),
            _ => Err(fail(format!("{name} needs a value"))),
        };
        match flag.as_str() {
            "--scenario" => {
                let v = value("--scenario")?;
                if !c.scenarios.contains(&v.as_str()) {
                    return Err(fail(format!(
                        "unknown scenario {v} (one of {})",
                        c.scenarios.join(", ")
                    )));
                }
                scenario = v;
            }
            "--start" => {
                let v = value("--start")?;
                if !c.starts.contains(&v.as_str()) {
                    return Err(fail(format!(
                        "unknown start {v} (one of {})",
                        c.starts.join(", ")
                    )));
                }
                start = v;
            }
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--checkpoint" => checkpoint = Some(PathBuf::from(value("--checkpoint")?)),
            "--resume" => resume = Some(PathBuf::from(value("--resume")?)),
            "--rtol" => {
                let v = value("--rtol")?;
                let t: f64 = v
                    .parse()
                    .map_err(|_| fail(format!("--rtol {v} is not a number")))?;
                // NaN is in no range.
                if !(RTOL_MIN..=RTOL_MAX).contains(&t) {
                    return Err(fail(format!(
                        "--rtol {v} is out of range: {RTOL_MIN:e} <= TOL <= {RTOL_MAX:e}"
                    )));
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
                match v.parse::<u64>() {
                    Ok(n) if (1..=STEPS_MAX as u64).contains(&n) => steps = Some(n as usize),
                    Ok(_) => {
                        return Err(fail(format!(
                            "--steps {v} is out of range: 1 <= N <= {STEPS_MAX}"
                        )))
                    }
                    Err(_) => {
                        return Err(fail(format!(
                            "--steps {v} is not a whole number of steps (1 to {STEPS_MAX})"
                        )))
                    }
                }
            }
            "--quiet" => quiet = true,
            "--no-continuity-checks" => unchecked = true,
            "--branch-points" => branch_points = true,
            "--help" | "-h" => return Ok(Parsed::Help(help(c))),
            other => return Err(fail(format!("unknown flag {other}"))),
        }
    }
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&scenario));
    Ok(Parsed::Run(Args {
        scenario,
        start,
        out,
        rtol,
        scheme,
        quiet,
        steps,
        unchecked,
        branch_points,
        checkpoint,
        resume,
    }))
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
            branch_points: self.branch_points,
            quiet: self.quiet,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: Command<'static> = Command {
        name: "x",
        about: "test",
        scenarios: &["a", "b"],
        starts: &["p", "q"],
    };

    fn args(v: &[&str]) -> impl Iterator<Item = String> {
        v.iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .into_iter()
    }

    fn run(v: &[&str]) -> Args {
        match parse_from(&X, args(v)) {
            Ok(Parsed::Run(a)) => a,
            Ok(Parsed::Help(_)) => panic!("{v:?}: help"),
            Err(e) => panic!("{v:?}: {e}"),
        }
    }

    #[test]
    fn defaults_and_flags() {
        let a = run(&[]);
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
        assert_eq!((a.checkpoint, a.resume), (None, None));
        let a = run(&[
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
            "--checkpoint",
            "c.json",
            "--resume",
            "r.json",
        ]);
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
        assert_eq!(a.checkpoint, Some(PathBuf::from("c.json")));
        assert_eq!(a.resume, Some(PathBuf::from("r.json")));
        assert_eq!(a.checkpoint_path(), Some(&PathBuf::from("c.json")));
        let a = run(&["--resume", "r.json"]);
        assert_eq!(a.checkpoint_path(), Some(&PathBuf::from("r.json")));
    }

    #[test]
    fn bounds_are_inclusive() {
        assert_eq!(run(&["--steps", "1"]).steps, Some(1));
        assert_eq!(
            run(&["--steps", &STEPS_MAX.to_string()]).steps,
            Some(STEPS_MAX)
        );
        assert_eq!(run(&["--rtol", "1e-10"]).rtol, Some(RTOL_MIN));
        assert_eq!(run(&["--rtol", "0.01"]).rtol, Some(RTOL_MAX));
    }

    #[test]
    fn help_is_not_an_error() {
        for h in ["--help", "-h"] {
            match parse_from(&X, args(&["--steps", "3", h])) {
                Ok(Parsed::Help(text)) => {
                    assert!(text.contains("usage: x"), "{text}");
                    assert!(text.contains(&STEPS_MAX.to_string()), "{text}");
                    assert!(text.contains("exit status"), "{text}");
                }
                other => panic!("{h}: {other:?}"),
            }
        }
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
            &["--rtol", "NaN"],
            &["--rtol", "inf"],
            &["--rtol", "1e-11"],
            &["--rtol", "0.5"],
            &["--order", "5"],
            &["--steps", "0"],
            &["--steps", "x"],
            &["--steps", "-3"],
            &["--steps", "1001"],
            &["--steps", "100000000000"],
            &["--steps", "99999999999999999999999"],
            &["--what"],
            &["--out"],
            &["--out", ""],
            &["--out", "--quiet"],
            &["--checkpoint"],
            &["--resume"],
        ] {
            assert!(parse_from(&X, args(bad)).is_err(), "{bad:?}");
        }
    }
}
