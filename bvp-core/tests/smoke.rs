use bvp_core::*;
use num_dual::DualNum;

struct Bratu;
impl AdFunctions for Bratu {
    fn dims(&self) -> Dims {
        Dims { n: 2, n_params: 0 }
    }
    fn interval(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn ode<D: DualNum<Primitive = f64> + Copy>(
        &self,
        _s: D,
        y: &[D],
        _p: &[D],
        lambda: D,
        f: &mut [D],
    ) {
        f[0] = y[1];
        f[1] = -lambda * y[0].exp();
    }
    fn bc<D: DualNum<Primitive = f64> + Copy>(
        &self,
        ya: &[D],
        yb: &[D],
        _p: &[D],
        _l: D,
        g: &mut [D],
    ) {
        g[0] = ya[0];
        g[1] = yb[0];
    }
}

#[test]
fn bratu_smoke() {
    let p = AutoDiff::new(Bratu);
    for scheme in [Scheme::Lobatto3, Scheme::Lobatto4] {
        let opts = SolverOptions::with_tolerance(scheme, 1e-8);
        let zero = |_s: f64, y: &mut [f64]| {
            y[0] = 0.0;
            y[1] = 0.0;
        };
        let sol = solve(
            &p,
            1.0,
            InitialGuess::Function {
                mesh: uniform_mesh(0.0, 1.0, 10),
                y: &zero,
                params: vec![],
            },
            &opts,
        );
        match sol {
            Ok(s) => println!(
                "{scheme:?}: u'(0) = {:.12} N = {} err {:.3e} hist {:?}",
                s.y[1],
                s.n_intervals(),
                s.max_error,
                s.stats.mesh_history
            ),
            Err(e) => panic!("{e}"),
        }
    }
}
