//! A grain resting on the floor for 10 000 steps: the normal impulse is exactly m g dt and the
//! grain does not drift.
mod common;

in_both_dims! {

    #[test]
    fn resting_grain_carries_its_weight_without_drift() {
        let r = 3e-4;
        let mut app = app_with(0.4, Params::default());
        add_floor(&mut app);
        let start = r * UP;
        app.spawn_grain(grain_at(start, r));
        let mass = app.world.query::<&talus::Grain>().iter().next().unwrap().mass;
        let dt = app.resources.params.dt;
        for _ in 0..10_000 {
            app.step();
            let contacts = &app.resources.contacts;
            assert_eq!(contacts.len(), 1);
            let r_n = contacts[0].impulse.r_n;
            assert!(((r_n - mass * G * dt) / (mass * G * dt)).abs() < 1e-9, "r_n = {r_n}");
        }
        let (x, v) = first_grain(&app);
        assert!(x.distance(start) < 1e-9 * r, "drift {}", x.distance(start));
        assert!(v.length() < 1e-12);
    }
}
