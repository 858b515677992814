//! Periodic orbits of Rössler's system (b = 2, c = 4, λ = a): the inner
//! equilibrium and its Hopf point, the period-1 cycles started there from
//! the Hopf normal form and followed through their first period doubling,
//! the switch onto the period-2 cycles and their period doubling; see
//! [`contbvp_examples::periodic_orbits`].
//!
//! Outputs in `--out DIR` (default `out/periodic/`), each written
//! atomically and listed in `DIR/manifest.json`: `bifurcation.png`,
//! `orbits.png`, `summary.md`, `summary.json`, the branch files
//! (`equilibria.json`, `period-1.json`, `period-2.json`) and their Floquet data (`*-floquet.json`). Flags
//! `--out`, `--rtol` (default 1e-8), `--order` (default 6), `--steps`
//! (most steps of each branch of cycles, default 200) and `--quiet`; the
//! other shared flags are refused. Exit status 0 finished, 1 error, 2
//! usage error, 3 a branch stopped before its bound.
//!
//! `cargo run --release -p contbvp-examples --bin periodic-orbits`

use contbvp_examples::cli::{
    parse, Command, Parsed, EXIT_ERROR, EXIT_OK, EXIT_STOPPED_EARLY, EXIT_USAGE,
};
use contbvp_examples::note;
use contbvp_examples::periodic_orbits::{run, Settings, BINARY};

const COMMAND: Command<'static> = Command {
    name: BINARY,
    about: "Rössler's periodic orbits (b = 2, c = 4, λ = a): the equilibrium and its Hopf point, the period-1 cycles from the Hopf normal form through their period doubling, the switch onto the period-2 cycles (--start, --checkpoint, --resume, --no-continuity-checks and --branch-points are not used by this binary)",
    scenarios: &["periodic"],
    starts: &["hopf"],
};

fn main() {
    let args = match parse(&COMMAND) {
        Ok(Parsed::Run(args)) => args,
        Ok(Parsed::Help(text)) => {
            let _ = std::io::Write::write_all(&mut std::io::stdout(), text.as_bytes());
            std::process::exit(EXIT_OK);
        }
        Err(e) => {
            note(&format!("{BINARY}: {e}"));
            std::process::exit(EXIT_USAGE);
        }
    };
    if args.checkpoint.is_some() || args.resume.is_some() || args.unchecked || args.branch_points {
        note(&format!(
            "{BINARY}: --checkpoint, --resume, --no-continuity-checks and --branch-points are not supported by this binary"
        ));
        std::process::exit(EXIT_USAGE);
    }
    let defaults = Settings::default();
    let settings = Settings {
        rtol: args.rtol.unwrap_or(defaults.rtol),
        scheme: args.scheme,
        max_steps: args.steps.unwrap_or(defaults.max_steps),
        quiet: args.quiet,
        ..defaults
    };
    let code = match run(&args.out, &settings) {
        Ok(report) => match report.stopped_early {
            None => EXIT_OK,
            Some(why) => {
                note(&format!(
                    "{BINARY}: a branch stopped before its bound: {why} (outputs in {})",
                    args.out.display()
                ));
                EXIT_STOPPED_EARLY
            }
        },
        Err(e) => {
            note(&format!(
                "{BINARY}: {e} (outputs so far in {})",
                args.out.display()
            ));
            EXIT_ERROR
        }
    };
    std::process::exit(code);
}
