//! Periodic orbits of Rössler's system x' = −y − z, y' = x + a y,
//! z' = b + z (x − c), b = 2, c = 4, followed in λ = a: the inner
//! equilibrium and its Hopf point, the branch of cycles born there
//! (started from the Hopf normal form) through its first period doubling,
//! the switch there onto the period-2 cycles and their own period
//! doubling, with the figures, the branch files and a summary. The logic
//! of the `periodic-orbits` binary.
//!
//! The equilibria are x± = (c ± √(c² − 4ab))/2, y = −x/a, z = x/a. On the
//! inner one, x−, the characteristic polynomial of f_x is
//! μ³ + p1 μ² + p2 μ + p3 with p1 = c − a − x, p2 = 1 + x/a + a (x − c),
//! p3 = c − 2x, so its Hopf points are the roots of p1 p2 = p3 (p2 > 0)
//! with ω² = p2 ([`Rossler::hopf_condition`]): an independent check of
//! the located point. This is the family in which Rössler's period-doubling
//! cascade is usually drawn (a from the Hopf point near 0.125 to the
//! accumulation near 0.386).

use std::path::Path;
use std::time::Instant;

use bvp_core::{solve, AutoDiff, Evaluated, Scalar, Scheme, Solution, SolverOptions};
use continuation::{
    Branch, BranchPoint, ContinuationError, Direction, PredictorCorrectorOptions, StopReason,
};
use periodic::{
    eigenvalues, period_doubled, CycleBifurcationKind, Equilibria, EquilibriumBranch,
    EquilibriumContinuation, Floquet, OrbitBranch, OrbitContinuation, PeriodicError, PeriodicOrbit,
    VectorField,
};
use serde::Serialize;

use crate::output::{OutDir, OutputError};
use crate::plots::{
    line_chart, styled_chart, Marker, MarkerShape, PlotError, Series, StyledSeries,
};
use crate::say;

/// The binary's name.
pub const BINARY: &str = "periodic-orbits";

/// Rössler's system with λ = a.
#[derive(Clone, Copy, Debug)]
pub struct Rossler {
    /// b.
    pub b: f64,
    /// c.
    pub c: f64,
}

impl VectorField for Rossler {
    fn dim(&self) -> usize {
        3
    }

    fn eval<D: Scalar>(&self, x: &[D], a: D, f: &mut [D]) -> Evaluated {
        f[0] = -x[1] - x[2];
        f[1] = x[0] + x[1] * a;
        f[2] = x[2] * (x[0] - self.c) + self.b;
        Ok(())
    }
}

impl Rossler {
    /// The inner equilibrium x = (c − √(c² − 4ab))/2, y = −x/a, z = x/a,
    /// if a ≠ 0 and c² ≥ 4ab.
    pub fn inner_equilibrium(&self, a: f64) -> Option<[f64; 3]> {
        let d = self.c * self.c - 4.0 * a * self.b;
        (d >= 0.0 && a != 0.0).then(|| {
            let x = 0.5 * (self.c - d.sqrt());
            [x, -x / a, x / a]
        })
    }

    /// The Routh–Hurwitz Hopf condition on the inner equilibrium,
    /// p1 p2 − p3, and p2 (= ω² at a root), or None where x− does not
    /// exist.
    pub fn hopf_condition(&self, a: f64) -> Option<(f64, f64)> {
        let [x, _, _] = self.inner_equilibrium(a)?;
        let p1 = self.c - a - x;
        let p2 = 1.0 + x / a + a * (x - self.c);
        let p3 = self.c - 2.0 * x;
        Some((p1 * p2 - p3, p2))
    }
}

/// What a run computes.
#[derive(Clone, Debug)]
pub struct Settings {
    /// Relative tolerance of every solve.
    pub rtol: f64,
    /// Collocation scheme.
    pub scheme: Scheme,
    /// Where the equilibrium is started.
    pub a_min: f64,
    /// The upper bound of a.
    pub a_max: f64,
    /// The amplitude ε = |z| of the normal form's first cycle.
    pub hopf_amplitude: f64,
    /// Most steps of each branch of cycles.
    pub max_steps: usize,
    /// No progress lines.
    pub quiet: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            scheme: Scheme::Order6,
            a_min: 0.05,
            a_max: 0.385,
            hopf_amplitude: 0.05,
            max_steps: 200,
            quiet: false,
        }
    }
}

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A solve failed.
    #[error(transparent)]
    Solve(#[from] bvp_core::SolveError),
    /// A continuation failed.
    #[error(transparent)]
    Continuation(#[from] ContinuationError),
    /// The periodic-orbit layer failed.
    #[error(transparent)]
    Periodic(#[from] PeriodicError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Data could not be encoded.
    #[error("encoding JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A step of the run found nothing where it should have.
    #[error("{0}")]
    Missing(String),
}

/// A complex number as JSON.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Eigenvalue {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// The Hopf point of the inner equilibrium and its normal form.
#[derive(Clone, Debug, Serialize)]
pub struct HopfReport {
    /// a of the located point.
    pub a: f64,
    /// The equilibrium there.
    pub x: Vec<f64>,
    /// The eigenvalues of f_x there.
    pub eigenvalues: Vec<Eigenvalue>,
    /// ω, from the normal form.
    pub omega: f64,
    /// The first Lyapunov coefficient l1 (with ⟨q, q⟩ = 1).
    pub first_lyapunov: f64,
    /// d Re μ / da along the equilibria.
    pub eigenvalue_derivative: f64,
    /// Hopf points located on the inner equilibrium from a_min to a_max.
    pub located: usize,
}

/// The first cycle, from the normal form.
#[derive(Clone, Debug, Serialize)]
pub struct StartReport {
    /// ε = |z|.
    pub amplitude: f64,
    /// a the normal form puts that cycle at.
    pub a: f64,
    /// Its period 2π/ω.
    pub period_guess: f64,
    /// The solved orbit's period.
    pub period: f64,
    /// The solved orbit's largest distance from the equilibrium, in x.
    pub x_amplitude: f64,
    /// The normal form's 2ε|q_x|.
    pub x_amplitude_guess: f64,
}

/// A located period doubling.
#[derive(Clone, Debug, Serialize)]
pub struct PeriodDoubling {
    /// The branch it is on.
    pub branch: String,
    /// a.
    pub a: f64,
    /// The real multiplier nearest −1.
    pub flip: f64,
    /// The orbit's period.
    pub period: f64,
    /// The orbit's point at s = 0.
    pub x0: Vec<f64>,
}

/// A followed branch (of cycles or of equilibria).
#[derive(Clone, Debug, Serialize)]
pub struct BranchReport {
    /// Its name (and file name stem).
    pub name: String,
    /// Regular points.
    pub points: usize,
    /// Points that are stable.
    pub stable_points: usize,
    /// Each (a, a') between neighbouring points whose stability differs.
    pub stability_changes: Vec<(f64, f64)>,
    /// The range of a covered.
    pub a_range: (f64, f64),
    /// Why the run ended.
    pub stop: String,
    /// Whether it ended as configured.
    pub finished: bool,
}

/// What a run found.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// b.
    pub b: f64,
    /// c.
    pub c: f64,
    /// The relative tolerance.
    pub rtol: f64,
    /// The collocation order.
    pub order: u32,
    /// The Hopf point.
    pub hopf: HopfReport,
    /// The first cycle.
    pub start: StartReport,
    /// The branches: the equilibrium and the cycles.
    pub branches: Vec<BranchReport>,
    /// The period doublings, in the order found.
    pub period_doublings: Vec<PeriodDoubling>,
    /// Wall time, seconds.
    pub seconds: f64,
    /// Set when a branch run stopped before its bound.
    pub stopped_early: Option<String>,
}

/// The largest x over an orbit's nodes (or the equilibrium's x).
fn max_x(solution: &Solution) -> f64 {
    (0..=solution.n_intervals())
        .map(|k| solution.node(k)[0])
        .fold(f64::NEG_INFINITY, f64::max)
}

fn steps(direction: Direction, max_steps: usize, max_step: f64) -> PredictorCorrectorOptions {
    PredictorCorrectorOptions {
        max_steps,
        initial_step: 0.1_f64.min(max_step),
        max_step,
        direction,
        ..PredictorCorrectorOptions::default()
    }
}

fn eig_json(values: &[periodic::Complex]) -> Vec<Eigenvalue> {
    values
        .iter()
        .map(|v| Eigenvalue { re: v.re, im: v.im })
        .collect()
}

/// One point's Floquet data in the JSON files.
#[derive(Serialize)]
struct FloquetRecord<'a> {
    a: f64,
    period: f64,
    max_x: f64,
    stable: bool,
    multipliers: Vec<Eigenvalue>,
    floquet: &'a Floquet,
}

#[derive(Serialize)]
struct BifurcationRecord {
    kind: CycleBifurcationKind,
    a: f64,
    period: f64,
    flip: Option<f64>,
    multipliers: Vec<Eigenvalue>,
}

#[derive(Serialize)]
struct FloquetFile<'a> {
    branch: &'a str,
    points: Vec<FloquetRecord<'a>>,
    bifurcations: Vec<BifurcationRecord>,
}

fn floquet_json(name: &str, b: &OrbitBranch) -> Result<Vec<u8>, serde_json::Error> {
    let points = b
        .branch
        .points
        .iter()
        .zip(&b.floquet)
        .map(|(p, f)| FloquetRecord {
            a: p.lambda,
            period: p.solution.params()[0],
            max_x: max_x(&p.solution),
            stable: f.is_stable(),
            multipliers: eig_json(&f.multipliers),
            floquet: f,
        })
        .collect();
    let bifurcations = b
        .bifurcations
        .iter()
        .map(|x| BifurcationRecord {
            kind: x.kind,
            a: x.point.lambda,
            period: x.point.solution.params()[0],
            flip: x.floquet.flip_multiplier(),
            multipliers: eig_json(&x.floquet.multipliers),
        })
        .collect();
    serde_json::to_vec_pretty(&FloquetFile {
        branch: name,
        points,
        bifurcations,
    })
}

fn branch_report(
    name: &str,
    branch: &Branch,
    stable: impl Iterator<Item = bool>,
    stop: &StopReason,
    bound: f64,
) -> BranchReport {
    let a = branch.points.iter().map(|p| p.lambda);
    let lo = a.clone().fold(f64::INFINITY, f64::min);
    let hi = a.fold(f64::NEG_INFINITY, f64::max);
    let stable: Vec<bool> = stable.collect();
    let stability_changes = branch
        .points
        .windows(2)
        .zip(stable.windows(2))
        .filter(|(_, s)| s[0] != s[1])
        .map(|(p, _)| (p[0].lambda, p[1].lambda))
        .collect();
    BranchReport {
        name: name.to_string(),
        points: branch.points.len(),
        stable_points: stable.iter().filter(|s| **s).count(),
        stability_changes,
        a_range: (lo, hi),
        stop: stop.to_string(),
        finished: matches!(stop, StopReason::Bound { lambda } if *lambda == bound)
            || stop.is_success(),
    }
}

fn period_doublings(name: &str, b: &OrbitBranch) -> Vec<PeriodDoubling> {
    b.bifurcations
        .iter()
        .filter(|x| x.kind == CycleBifurcationKind::PeriodDoubling)
        .map(|x| PeriodDoubling {
            branch: name.to_string(),
            a: x.point.lambda,
            flip: x.floquet.flip_multiplier().unwrap_or(f64::NAN),
            period: x.point.solution.params()[0],
            x0: x.point.solution.node(0)[..3].to_vec(),
        })
        .collect()
}

/// Pieces of a branch where stability is constant, as (stable, points).
fn stability_pieces(
    points: &[BranchPoint],
    stable: impl Iterator<Item = bool>,
) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut pieces: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    for (p, s) in points.iter().zip(stable) {
        let at = (p.lambda, max_x(&p.solution));
        match pieces.last_mut() {
            Some((last, pts)) if *last == s => pts.push(at),
            Some((_, pts)) => {
                // Share the point so that the curve is unbroken.
                let prev = pts.last().copied();
                pieces.push((s, prev.into_iter().chain([at]).collect()));
            }
            None => pieces.push((s, vec![at])),
        }
    }
    pieces
}

/// The orbit of `b` nearest `a`, sampled in (x, y).
fn orbit_xy(b: &OrbitBranch, a: f64) -> Option<(f64, Vec<(f64, f64)>)> {
    let p: &BranchPoint = b
        .branch
        .points
        .iter()
        .min_by(|p, q| (p.lambda - a).abs().total_cmp(&(q.lambda - a).abs()))?;
    let pts = (0..=400)
        .map(|k| {
            let x = p.solution.eval(k as f64 / 400.0);
            (x[0], x[1])
        })
        .collect();
    Some((p.lambda, pts))
}

/// The whole run into `out`: returns what it found (and writes it there).
pub fn run(out: &Path, settings: &Settings) -> Result<Report, Error> {
    let started = Instant::now();
    let dir = OutDir::prepare(out, BINARY)?;
    let quiet = settings.quiet;
    let field = Rossler { b: 2.0, c: 4.0 };
    let options = SolverOptions::with_tolerance(settings.scheme, settings.rtol);
    let (a_min, a_max) = (settings.a_min, settings.a_max);

    // 1. The inner equilibrium from a_min up to the bound, with its Hopf
    // points.
    let equilibria = AutoDiff::new(Equilibria::new(field));
    let x0 = field
        .inner_equilibrium(a_min)
        .ok_or_else(|| Error::Missing(format!("no inner equilibrium at a = {a_min}")))?;
    let start = solve(
        &equilibria,
        a_min,
        equilibria.inner().initial_guess(&x0)?,
        &options,
    )?;
    let inner = EquilibriumContinuation::new(&equilibria, options.clone())
        .quiet(quiet)
        .lambda_bounds(0.0, a_max)
        .steps(steps(Direction::IncreasingLambda, 400, 0.02))
        .run(&start)?;
    dir.write_with("equilibria.json", |p| inner.branch.write_json(p))?;
    let first_hopf = inner.hopf.first().ok_or_else(|| {
        Error::Missing(format!(
            "no Hopf point on the inner equilibrium for {a_min} ≤ a ≤ {a_max} ({})",
            inner.stop
        ))
    })?;
    let nf = &first_hopf.normal_form;
    let hopf = HopfReport {
        a: nf.lambda,
        x: nf.x0.clone(),
        eigenvalues: eig_json(&eigenvalues(&field, &nf.x0, nf.lambda)?),
        omega: nf.omega,
        first_lyapunov: nf.first_lyapunov,
        eigenvalue_derivative: nf.eigenvalue_derivative,
        located: inner.hopf.len(),
    };

    // 2. The cycles born there, from the normal form's first-order cycle,
    // followed away from the Hopf point up to the bound.
    let epsilon = settings.hopf_amplitude;
    let (a1, guess) = nf.orbit_guess(epsilon, 20);
    let problem = AutoDiff::new(PeriodicOrbit::new(&field, &guess)?);
    let first = solve(
        &problem,
        a1,
        problem.inner().initial_guess(&guess)?,
        &options,
    )?;
    let x_amplitude = (0..=first.n_intervals())
        .map(|k| (first.node(k)[0] - nf.x0[0]).abs())
        .fold(0.0, f64::max);
    let start_report = StartReport {
        amplitude: epsilon,
        a: a1,
        period_guess: guess.period,
        period: first.params()[0],
        x_amplitude,
        x_amplitude_guess: 2.0 * epsilon * nf.q[0].norm(),
    };
    let away = if a1 >= nf.lambda {
        Direction::IncreasingLambda
    } else {
        Direction::DecreasingLambda
    };
    let p1 = OrbitContinuation::new(&problem, options.clone())
        .quiet(quiet)
        .lambda_bounds(0.0, a_max)
        .steps(steps(away, settings.max_steps, 0.05))
        .run(&first)?;
    let pd1 = p1
        .bifurcations
        .iter()
        .find(|b| b.kind == CycleBifurcationKind::PeriodDoubling)
        .ok_or_else(|| {
            Error::Missing(format!(
                "no period doubling on the period-1 branch up to a = {a_max} ({})",
                p1.stop
            ))
        })?;

    // 3. The switch onto the period-2 cycles at the first doubling.
    let doubled_guess = period_doubled(&pd1.point.solution)?;
    let doubled = AutoDiff::new(PeriodicOrbit::new(&field, &doubled_guess)?);
    let p2 = OrbitContinuation::new(&doubled, options.clone())
        .quiet(quiet)
        .lambda_bounds(0.0, a_max)
        .steps(steps(Direction::Forward, settings.max_steps, 0.05))
        .switch_at_period_doubling(pd1)?;

    // 4. Outputs.
    let named: [(&str, &OrbitBranch); 2] = [("period-1", &p1), ("period-2", &p2)];
    let mut branches = vec![branch_report(
        "equilibrium",
        &inner.branch,
        inner.stability(),
        &inner.stop,
        a_max,
    )];
    let mut pds = Vec::new();
    for (name, b) in named {
        dir.write_with(&format!("{name}.json"), |p| b.branch.write_json(p))?;
        dir.write(&format!("{name}-floquet.json"), &floquet_json(name, b)?)?;
        branches.push(branch_report(
            name,
            &b.branch,
            b.stability(),
            &b.stop,
            a_max,
        ));
        pds.extend(period_doublings(name, b));
    }
    draw_diagram(&dir, &inner, &named, &hopf, settings)?;
    draw_orbits(&dir, &p1, &p2, settings)?;

    let stopped_early = branches
        .iter()
        .filter(|b| !b.finished)
        .map(|b| format!("{}: {}", b.name, b.stop))
        .reduce(|a, b| format!("{a}; {b}"));
    let report = Report {
        b: field.b,
        c: field.c,
        rtol: settings.rtol,
        order: match settings.scheme {
            Scheme::Order4 => 4,
            _ => 6,
        },
        hopf,
        start: start_report,
        branches,
        period_doublings: pds,
        seconds: started.elapsed().as_secs_f64(),
        stopped_early,
    };
    dir.write("summary.json", &serde_json::to_vec_pretty(&report)?)?;
    dir.write("summary.md", summary_markdown(&report).as_bytes())?;
    for line in table(&report) {
        say(&line);
    }
    dir.finish()?;
    Ok(report)
}

/// A curve of the diagram: label, palette index, dashed, points.
type Piece = (String, usize, bool, Vec<(f64, f64)>);

/// The curves of one branch by stability (unstable dashed), labelled once.
fn push_pieces(
    pieces: &mut Vec<Piece>,
    base: &str,
    color: usize,
    points: &[BranchPoint],
    stable: impl Iterator<Item = bool>,
) {
    for (s, pts) in stability_pieces(points, stable) {
        let label = format!("{base}, {}", if s { "stable" } else { "unstable" });
        let label = if pieces.iter().any(|p| p.0 == label) {
            String::new()
        } else {
            label
        };
        pieces.push((label, color, !s, pts));
    }
}

fn draw_diagram(
    dir: &OutDir,
    inner: &EquilibriumBranch,
    named: &[(&str, &OrbitBranch)],
    hopf: &HopfReport,
    settings: &Settings,
) -> Result<(), Error> {
    let mut pieces: Vec<Piece> = Vec::new();
    push_pieces(
        &mut pieces,
        "equilibrium",
        7,
        &inner.branch.points,
        inner.stability(),
    );
    for (k, (name, b)) in named.iter().enumerate() {
        let base = format!("{name} cycles");
        push_pieces(&mut pieces, &base, k, &b.branch.points, b.stability());
    }
    let series: Vec<StyledSeries<'_>> = pieces
        .iter()
        .map(|(label, color, dashed, points)| StyledSeries {
            label,
            points,
            color: *color,
            dashed: *dashed,
        })
        .collect();
    let labels: Vec<String> = named
        .iter()
        .map(|(name, _)| format!("period doubling of the {name} cycles"))
        .collect();
    let mut markers = vec![Marker {
        label: "Hopf point",
        at: (hopf.a, hopf.x[0]),
        shape: MarkerShape::Triangle,
        color: 4,
    }];
    for (k, ((_, b), label)) in named.iter().zip(&labels).enumerate() {
        for x in &b.bifurcations {
            markers.push(Marker {
                label: match x.kind {
                    CycleBifurcationKind::PeriodDoubling => label,
                    CycleBifurcationKind::Fold => "fold of cycles",
                    CycleBifurcationKind::NeimarkSacker => "Neimark-Sacker point",
                },
                at: (x.point.lambda, max_x(&x.point.solution)),
                shape: MarkerShape::Circle,
                color: 2 + k,
            });
        }
    }
    let title = format!(
        "Rössler b = 2, c = 4: max x against a, up to a = {}",
        settings.a_max
    );
    dir.draw::<Error>("bifurcation.png", |p| {
        styled_chart(p, &title, ("a", "max x over the orbit"), &series, &markers)
            .map_err(Error::from)
    })
}

fn draw_orbits(
    dir: &OutDir,
    p1: &OrbitBranch,
    p2: &OrbitBranch,
    settings: &Settings,
) -> Result<(), Error> {
    let mut curves: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for a in [0.15, 0.25, 0.33] {
        if let Some((at, pts)) = orbit_xy(p1, a) {
            curves.push((format!("period 1, a = {at:.3}"), pts));
        }
    }
    if let Some((at, pts)) = orbit_xy(p2, settings.a_max) {
        curves.push((format!("period 2, a = {at:.3}"), pts));
    }
    let series: Vec<Series<'_>> = curves
        .iter()
        .map(|(label, points)| Series { label, points })
        .collect();
    dir.draw::<Error>("orbits.png", |p| {
        line_chart(
            p,
            "Rössler b = 2, c = 4: orbits in the (x, y) projection",
            ("x", "y"),
            &series,
            &[],
            true,
        )
        .map_err(Error::from)
    })
}

fn intervals(changes: &[(f64, f64)]) -> String {
    if changes.is_empty() {
        return "none".into();
    }
    changes
        .iter()
        .map(|(a, b)| format!("[{a:.6}, {b:.6}]"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn table(r: &Report) -> Vec<String> {
    let h = &r.hopf;
    let s = &r.start;
    let mut lines = vec![
        format!(
            "Hopf point: a = {:.10}, ω = {:.8}, l1 = {:.6e}, dRe μ/da = {:.6}",
            h.a, h.omega, h.first_lyapunov, h.eigenvalue_derivative
        ),
        format!(
            "first cycle (ε = {}): a = {:.8}, period {:.8} (2π/ω = {:.8}), x amplitude {:.6} (normal form {:.6})",
            s.amplitude, s.a, s.period, s.period_guess, s.x_amplitude, s.x_amplitude_guess
        ),
        format!(
            "{:<12} {:>7} {:>7} {:>9} {:>9}  stop",
            "branch", "points", "stable", "a from", "a to"
        ),
    ];
    for b in &r.branches {
        lines.push(format!(
            "{:<12} {:>7} {:>7} {:>9.4} {:>9.4}  {}; stability changes in {}",
            b.name,
            b.points,
            b.stable_points,
            b.a_range.0,
            b.a_range.1,
            b.stop,
            intervals(&b.stability_changes)
        ));
    }
    for p in &r.period_doublings {
        lines.push(format!(
            "period doubling on {}: a = {:.10}, flip multiplier {:.10}, period {:.8}",
            p.branch, p.a, p.flip, p.period
        ));
    }
    lines.push(format!("wall time {:.1} s", r.seconds));
    lines
}

fn summary_markdown(r: &Report) -> String {
    let h = &r.hopf;
    let st = &r.start;
    let mut s = format!(
        "# Rössler b = {}, c = {}, λ = a: periodic orbits\n\n\
         rtol {:e}, Lobatto IIIA order {}; wall time {:.1} s.\n\n\
         ## The Hopf point\n\n\
         Located on the inner equilibrium ({} Hopf point(s) up to the bound):\n\n\
         - a = {:.12}\n\
         - x = ({:.10}, {:.10}, {:.10})\n\
         - eigenvalues: {}\n\
         - ω = {:.10}, l1 = {:.8e}, dRe μ/da = {:.8}\n\n\
         The first cycle, from the normal form at ε = {}: a = {:.10}, \
         period {:.10} (2π/ω = {:.10}), x amplitude {:.8} (normal form {:.8}).\n\n\
         ## Branches\n\n\
         | branch | points | stable | a from | a to | stability changes in | stop |\n|---|---|---|---|---|---|---|\n",
        r.b,
        r.c,
        r.rtol,
        r.order,
        r.seconds,
        h.located,
        h.a,
        h.x[0],
        h.x[1],
        h.x[2],
        h.eigenvalues
            .iter()
            .map(|v| format!("{:.3e} {:+.10}i", v.re, v.im))
            .collect::<Vec<_>>()
            .join(", "),
        h.omega,
        h.first_lyapunov,
        h.eigenvalue_derivative,
        st.amplitude,
        st.a,
        st.period,
        st.period_guess,
        st.x_amplitude,
        st.x_amplitude_guess,
    );
    for b in &r.branches {
        s.push_str(&format!(
            "| {} | {} | {} | {:.6} | {:.6} | {} | {} |\n",
            b.name,
            b.points,
            b.stable_points,
            b.a_range.0,
            b.a_range.1,
            intervals(&b.stability_changes),
            b.stop
        ));
    }
    s.push_str(
        "\n## Period doublings\n\n| branch | a | flip multiplier | period |\n|---|---|---|---|\n",
    );
    for p in &r.period_doublings {
        s.push_str(&format!(
            "| {} | {:.10} | {:.10} | {:.8} |\n",
            p.branch, p.a, p.flip, p.period
        ));
    }
    if let Some(e) = &r.stopped_early {
        s.push_str(&format!("\nStopped early: {e}.\n"));
    }
    s
}
