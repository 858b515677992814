//! One progress line per accepted point on stderr.

use std::io::Write;
use std::time::Instant;

/// Progress reporter; silent in quiet mode.
pub(crate) struct Progress {
    pub quiet: bool,
    pub start: Instant,
    /// Seconds already spent before a resume.
    pub offset: f64,
}

impl Progress {
    pub fn elapsed(&self) -> f64 {
        self.offset + self.start.elapsed().as_secs_f64()
    }

    #[allow(clippy::too_many_arguments)]
    pub fn point(
        &self,
        algorithm: &str,
        step: usize,
        steps: usize,
        lambda: f64,
        sigma: f64,
        iterations: usize,
        mesh: usize,
    ) {
        if !self.quiet {
            // A closed stderr (a pipe into `head`) must not stop the run.
            let _ = writeln!(
                std::io::stderr(),
                "[{algorithm}] step {step}/{steps}  λ = {lambda:.10e}  σ = {sigma:.4e}  iterations {iterations}  mesh {mesh}  elapsed {:.2} s",
                self.elapsed()
            );
        }
    }

    pub fn note(&self, algorithm: &str, message: &str) {
        if !self.quiet {
            let _ = writeln!(std::io::stderr(), "[{algorithm}] {message}");
        }
    }
}
