//! `solver.overlap_tol`: a converged step leaves no contact's end-of-step gap more than
//! `overlap_tol` below what Signorini asks (`g + dt u_n >= 0` on top of the overlap the step
//! started with), whatever the sweeps' own stopping rule let through.
mod common;

in_both_dims! {

    /// The largest violation of Signorini (m) the last step left, `-dt (u_n + bias)`, or
    /// `None` if the step did not converge.
    fn violation(app: &App) -> Option<f64> {
        let res = &app.resources;
        res.stats.solve.converged.then(|| {
            res.contacts
                .iter()
                .map(|c| -res.params.dt * (c.relative_velocity(&res.bodies.vel).dot(c.n) + c.bias))
                .fold(0.0, f64::max)
        })
    }

    /// The largest violation over 40 steps of a column of 30 touching grains thrown onto the
    /// floor at 0.1 m/s, with `params`' stopping rule and `overlap_tol`.
    fn column_violation(mut params: Params, overlap_tol: f64) -> f64 {
        let r = 3e-4;
        params.solver.overlap_tol = Some(overlap_tol);
        let mut app = app_with(0.4, params);
        add_floor(&mut app);
        for level in 0..30 {
            app.spawn_grain(GrainSpec {
                velocity: -0.1 * UP,
                ..grain_at((2 * level + 1) as f64 * r * UP, r)
            });
        }
        let mut worst = 0.0f64;
        for _ in 0..40 {
            app.step();
            worst = worst.max(violation(&app).expect("every step converges"));
        }
        worst
    }

    /// Both stopping rules, loose enough that they stop early on a column.
    fn loose_rules() -> [Params; 2] {
        let mut impulse = Params::default();
        impulse.solver.tol = 0.3;
        let mut displacement = Params::default();
        displacement.solver.displacement_tol = Some(3e-5);
        [impulse, displacement]
    }

    #[test]
    fn a_converged_step_overlaps_by_at_most_overlap_tol() {
        let tol = 3e-7;
        for params in loose_rules() {
            let worst = column_violation(params, tol);
            assert!(worst <= tol, "violation {worst:e} m > overlap_tol {tol:e} m");
        }
    }

    #[test]
    fn without_overlap_tol_the_loose_rules_overlap_more() {
        // the control of the test above: it could fail
        for params in loose_rules() {
            let worst = column_violation(params, 1.0);
            assert!(worst > 3e-6, "violation {worst:e} m");
        }
    }
}
