//! Rolling resistance (`model.md` section 3): `|m_r| <= mu_r r_eff (r_n - r_c)`.
//!
//! A grain free to rotate on an incline of angle alpha, with friction enough not to slip: at
//! rest the contact force `m g sin(alpha)` at the lever `r` needs the moment
//! `r m g sin(alpha)`, and the bound is `mu_r r m g cos(alpha)` (r_eff = r against a wall), so
//! the grain stays at rest exactly for `tan(alpha) <= mu_r`. Above, it rolls without slipping
//! with the moment at its bound: `(m + J / r^2) a = m g (sin(alpha) - mu_r cos(alpha))`.
mod common;

in_both_dims! {
    const MU: f64 = 1.0;
    const MU_R: f64 = 0.3;
    const R: f64 = 3e-4;
    const STEPS: usize = 2_000;

    /// The mass model of the shape the test names (a disc in 2D, a sphere in 3D) and its
    /// `1 / (1 + J / (m r^2))`.
    fn own_shape() -> (talus::MassModel, f64) {
        if DIM == 2 {
            (talus::MassModel::Disc, 2.0 / 3.0)
        } else {
            (talus::MassModel::Sphere, 5.0 / 7.0)
        }
    }

    /// A free grain on the incline `alpha` with rolling resistance `mu_r`, solved by sweeps or,
    /// with `active_set`, by the active set of the displacement rule.
    fn incline(alpha: f64, mu_r: f64, active_set: bool) -> (App, talus::hecs::Entity) {
        let mut params = Params {
            gravity: incline_gravity(alpha),
            mass_model: own_shape().0,
            ..Params::default()
        };
        params.solver.tol = 1e-12;
        if active_set {
            params.solver.displacement_tol = Some(1e-12 * params.dt);
        }
        let mut app = app_with(MU, params);
        app.resources.materials.set_rolling_resistance(0, 0, mu_r);
        add_floor(&mut app);
        let e = app.spawn_grain(grain_at(R * UP, R));
        (app, e)
    }

    /// The grain's acceleration along the incline over `STEPS` steps, and its angular speed
    /// times its radius at the end.
    fn run(alpha: f64, mu_r: f64, active_set: bool) -> (f64, f64) {
        let (mut app, e) = incline(alpha, mu_r, active_set);
        down_the_incline(&mut app, e, R, STEPS)
    }

    fn assert_rests(active_set: bool) {
        let alpha = (0.98 * MU_R).atan();
        let (mut app, e) = incline(alpha, MU_R, active_set);
        for _ in 0..STEPS {
            app.step();
        }
        let (_, v) = first_grain(&app);
        let w = app.world.get::<&talus::AngularVelocity>(e).unwrap().0;
        assert!(v.length() < 1e-12, "v = {v}");
        assert!(talus::math::ang_norm2(w).sqrt() * R < 1e-12, "w = {w:?}");
    }

    #[test]
    fn grain_rests_below_rolling_threshold() {
        assert_rests(false);
    }

    #[test]
    fn grain_rests_below_rolling_threshold_with_the_active_set() {
        assert_rests(true);
    }

    #[test]
    fn grain_rolls_above_rolling_threshold() {
        let alpha = (1.02 * MU_R).atan();
        let factor = own_shape().1;
        let (a, spin) = run(alpha, MU_R, false);
        let expected = factor * G * (alpha.sin() - MU_R * alpha.cos());
        assert!(relative(a, expected) < 1e-6, "a = {a}, expected {expected}");
        let v = a * STEPS as f64 * Params::default().dt;
        assert!(relative(spin, v) < 1e-6, "slipping: w r = {spin}, v = {v}");
    }

    #[test]
    fn without_rolling_resistance_grain_rolls_freely() {
        let alpha = (0.98 * MU_R).atan();
        let factor = own_shape().1;
        let (a, _) = run(alpha, 0.0, false);
        let expected = factor * G * alpha.sin();
        assert!(relative(a, expected) < 1e-6, "a = {a}, expected {expected}");
    }

    #[test]
    fn contact_bounds_with_effective_radius() {
        let r_top = 2e-4;
        let (mut app, bottom) = incline(0.0, MU_R, false);
        let floor = app.world.iter().find(|e| e.get::<&talus::Wall>().is_some()).unwrap().entity();
        let top = app.spawn_grain(grain_at((2.0 * R + r_top) * UP, r_top));
        app.step();
        let wall = contact_between(&app, floor, bottom).expect("a grain-wall contact");
        assert_eq!(wall.mu_r_eff, MU_R * R);
        let pair = contact_between(&app, bottom, top).expect("a grain-grain contact");
        assert_eq!(pair.mu_r_eff, MU_R * (R * r_top / (R + r_top)));
    }
}

/// The scenario's `default_rolling_resistance` and a `[[friction]]` entry's `mu_r` fill the
/// material table; without them every pair has none.
#[test]
fn scenario_sets_rolling_resistance_per_pair() {
    use std::path::Path;
    use talus2d::scenario::Scenario;
    let text = |extra: &str| {
        format!(
            "dim = 2\nduration = 0.01\ndt = 1e-4\noutput_interval = 0.005\n\
             default_friction = 0.4\n{extra}\n\
             [[material]]\nname = \"sand\"\ndensity = 2650.0\n\
             [[material]]\nname = \"steel\"\ndensity = 7800.0\n\
             [[friction]]\nbetween = [\"sand\", \"steel\"]\nmu = 0.3\nmu_r = 0.05\n"
        )
    };
    let table = |extra: &str| {
        Scenario::parse(&text(extra), Path::new("s.toml"))
            .unwrap()
            .materials()
            .unwrap()
    };
    let none = table("");
    assert_eq!(none.rolling_resistance(0, 0), 0.0);
    assert_eq!(none.rolling_resistance(1, 0), 0.05);
    let some = table("default_rolling_resistance = 0.1");
    assert_eq!(some.rolling_resistance(0, 0), 0.1);
    assert_eq!(some.rolling_resistance(1, 1), 0.1);
    assert_eq!(some.rolling_resistance(0, 1), 0.05);
    assert_eq!(some.friction(0, 1), 0.3);
}
