//! Two grains colliding head-on without gravity: momentum is conserved, the impact is
//! perfectly inelastic (they leave together) and they never overlap.
mod common;

in_both_dims! {
    #[test]
    fn head_on_pair_conserves_momentum_without_overlap() {
        let params = Params { gravity: Vector::ZERO, ..Params::default() };
        let mut app = app_with(0.4, params);
        let (r1, r2) = (3e-4, 1.5e-4);
        let a = app.spawn_grain(GrainSpec {
            velocity: 0.2 * Vector::X,
            ..grain_at(-(r1 + 2e-4) * Vector::X, r1)
        });
        let b = app.spawn_grain(GrainSpec {
            velocity: -0.5 * Vector::X,
            ..grain_at((r2 + 2e-4) * Vector::X, r2)
        });
        let momentum = |app: &App| {
            let p = |e| {
                let g = app.world.get::<&talus::Grain>(e).unwrap().mass;
                g * app.world.get::<&talus::Velocity>(e).unwrap().0
            };
            p(a) + p(b)
        };
        let p0 = momentum(&app);
        for _ in 0..100 {
            app.step();
            assert!((momentum(&app) - p0).length() < 1e-12 * p0.length());
            assert!(max_overlap(&app) < 1e-9 * r2, "overlap {}", max_overlap(&app));
        }
        let va = app.world.get::<&talus::Velocity>(a).unwrap().0;
        let vb = app.world.get::<&talus::Velocity>(b).unwrap().0;
        assert!((va - vb).length() < 1e-9, "they separate: {va} {vb}");
    }
}
