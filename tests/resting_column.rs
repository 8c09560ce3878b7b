//! A column of 10 grains at rest: the impulse at the j-th contact from the top is j m g dt.
mod common;

in_both_dims! {

    #[test]
    fn column_contact_impulses_grow_by_one_weight_per_grain() {
        let mut params = Params::default();
        params.solver.tol = 1e-12;
        column_carries_its_weights(params);
    }

    #[test]
    fn column_contact_impulses_grow_by_one_weight_per_grain_with_nncg() {
        let mut params = Params::default();
        params.solver.tol = 1e-12;
        params.solver.acceleration = talus::Acceleration::Nncg;
        column_carries_its_weights(params);
    }

    /// Ten grains stacked on the floor, stepped to rest under `params`: each contact carries
    /// the weight of the grains above it.
    fn column_carries_its_weights(params: Params) {
        let r = 3e-4;
        let mut app = app_with(0.4, params);
        add_floor(&mut app);
        let k = 10;
        for level in 0..k {
            app.spawn_grain(grain_at((2 * level + 1) as f64 * r * UP, r));
        }
        for _ in 0..200 {
            app.step();
        }
        let mass = app.world.query::<&talus::Grain>().iter().next().unwrap().mass;
        let weight = mass * G * app.resources.params.dt;
        let bodies = &app.resources.bodies;
        let mut found = 0;
        for c in &app.resources.contacts {
            // contact below grain `below_top` grains from the top carries all those grains
            let lower = c.i as usize;
            let grains_above = if lower >= bodies.grains { k } else { k - 1 - lower };
            let expected = grains_above as f64 * weight;
            assert!(
                ((c.impulse.r_n - expected) / expected).abs() < 1e-9,
                "contact {}-{}: {} vs {}", c.i, c.j, c.impulse.r_n, expected
            );
            found += 1;
        }
        assert_eq!(found, k);
    }
}
