//! A grain dropped on the floor: impacts are perfectly inelastic (e = 0), so its normal
//! velocity is zero after the impact step and it stays on the floor without overlap.
mod common;

in_both_dims! {
    #[test]
    fn dropped_grain_stops_in_the_impact_step() {
        let r = 3e-4;
        let mut app = app_with(0.4, Params::default());
        add_floor(&mut app);
        app.spawn_grain(grain_at((r + 1e-3) * UP, r));
        let mut impact_speed = None;
        for _ in 0..5_000 {
            let (_, v_before) = first_grain(&app);
            app.step();
            let (x, v) = first_grain(&app);
            let gap = x.dot(UP) - r;
            assert!(gap > -1e-12 * r, "overlap {gap}");
            if impact_speed.is_none() && gap < 1e-12 * r {
                impact_speed = Some(-v_before.dot(UP));
                assert!(v.dot(UP).abs() < 1e-12, "after impact v_n = {}", v.dot(UP));
            }
            if impact_speed.is_some() {
                assert!(v.length() < 1e-12, "rebound or drift: v = {v}");
            }
        }
        let speed = impact_speed.expect("the grain reached the floor");
        // a free fall from 1 mm ends at about sqrt(2 g h) = 0.14 m/s; the scheme slows the
        // grain over the last step before the touch, so only require a real impact
        assert!(speed > 1e-3, "impact speed {speed}");
    }
}
