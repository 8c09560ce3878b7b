//! A grain on an incline (gravity tilted by alpha): with its rotation locked it sticks for
//! tan(alpha) < mu and slides with a = g (sin(alpha) - mu cos(alpha)) otherwise; free to
//! rotate it rolls without slipping with a = g sin(alpha) / (1 + J / (m r^2)) (2/3 for a
//! disc, 5/7 for a sphere) below the slip threshold and slips above it.
mod common;

in_both_dims! {
    const MU: f64 = 0.4;
    const R: f64 = 3e-4;
    const STEPS: usize = 2_000;

    /// The grain's acceleration along the incline over `STEPS` steps, and its angular speed
    /// times its radius at the end.
    fn run(alpha: f64, mu: f64, locked: bool, mass_model: talus::MassModel) -> (f64, f64) {
        let mut params = Params { gravity: incline_gravity(alpha), mass_model, ..Params::default() };
        params.solver.tol = 1e-12;
        let mut app = app_with(mu, params);
        add_floor(&mut app);
        let spec = grain_at(R * UP, R);
        let e = if locked { app.spawn_locked_grain(spec) } else { app.spawn_grain(spec) };
        down_the_incline(&mut app, e, R, STEPS)
    }

    #[test]
    fn locked_grain_sticks_below_friction_angle() {
        let alpha = 0.3f64.atan();
        let (a, _) = run(alpha, MU, true, talus::MassModel::Sphere);
        assert!(a.abs() < 1e-12, "a = {a}");
    }

    #[test]
    fn locked_grain_slides_above_friction_angle() {
        let alpha = 0.6f64.atan();
        let (a, _) = run(alpha, MU, true, talus::MassModel::Sphere);
        let expected = G * (alpha.sin() - MU * alpha.cos());
        assert!(relative(a, expected) < 1e-6, "a = {a}, expected {expected}");
    }

    /// The mass model of the shape the test names: a disc in 2D, a sphere in 3D.
    fn own_shape() -> (talus::MassModel, f64) {
        if DIM == 2 {
            (talus::MassModel::Disc, 2.0 / 3.0)
        } else {
            (talus::MassModel::Sphere, 5.0 / 7.0)
        }
    }

    #[test]
    fn free_grain_rolls_without_slipping() {
        let alpha = 0.5f64.atan();
        let (model, factor) = own_shape();
        let (a, spin) = run(alpha, MU, false, model);
        let expected = factor * G * alpha.sin();
        assert!(relative(a, expected) < 1e-6, "a = {a}, expected {expected}");
        let v = a * STEPS as f64 * Params::default().dt;
        assert!(relative(spin, v) < 1e-6, "slipping: w r = {spin}, v = {v}");
    }

    #[test]
    fn free_grain_slips_above_rolling_threshold() {
        let alpha = 0.5f64.atan();
        let (model, factor) = own_shape();
        // rolling needs mu >= (1 - factor) tan(alpha): below it the contact slides
        let mu = 0.5 * (1.0 - factor) * alpha.tan();
        let (a, spin) = run(alpha, mu, false, model);
        let expected = G * (alpha.sin() - mu * alpha.cos());
        assert!(relative(a, expected) < 1e-6, "a = {a}, expected {expected}");
        assert!(spin < a * STEPS as f64 * Params::default().dt, "no slip");
    }
}
