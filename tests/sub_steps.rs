//! A step in which a body would travel more than `solver.max_step_travel` smallest radii is
//! done in sub-steps: their number is `ceil(v_max dt / (max_step_travel r_min))`, a free grain
//! still follows the exact parabola (the theta = 0.5 scheme is exact under constant gravity),
//! and a fast grain thrown at the floor stops there without overlap or rebound.
mod common;

in_both_dims! {
    /// The sub-steps a step of `params` takes for a grain of radius `r` at speed `v`.
    fn expected_sub_steps(params: &Params, v: f64, r: f64) -> u32 {
        (v * params.dt / (params.solver.max_step_travel * r)).ceil() as u32
    }

    #[test]
    fn a_fast_free_grain_is_sub_stepped_along_the_exact_parabola() {
        let r = 3e-4;
        let params = Params::default();
        let v0 = 10.0 * Vector::X + 2.0 * UP;
        let mut app = app_with(0.4, params.clone());
        let x0 = 0.1 * UP;
        app.spawn_grain(GrainSpec { velocity: v0, ..grain_at(x0, r) });
        let n = expected_sub_steps(&params, v0.length(), r);
        assert!(n > 5, "the grain is fast enough to need sub-steps ({n})");
        app.step();
        assert_eq!(app.resources.stats.solve.sub_steps, n);
        let (x, v) = first_grain(&app);
        let dt = params.dt;
        let exact = x0 + v0 * dt + 0.5 * params.gravity * dt * dt;
        assert!((x - exact).length() < 1e-15, "x = {x}, exact {exact}");
        assert!((v - (v0 + params.gravity * dt)).length() < 1e-12, "v = {v}");
    }

    #[test]
    fn a_slow_step_is_not_sub_stepped() {
        let r = 3e-4;
        let mut app = app_with(0.4, Params::default());
        app.spawn_grain(GrainSpec { velocity: 0.1 * Vector::X, ..grain_at(UP, r) });
        app.step();
        assert_eq!(app.resources.stats.solve.sub_steps, 1);
    }

    #[test]
    fn a_grain_thrown_at_the_floor_stops_there_within_the_step() {
        let r = 3e-4;
        let params = Params::default();
        let speed = 5.0;
        let mut app = app_with(0.4, params.clone());
        add_floor(&mut app);
        // it reaches the floor in the middle of the step
        let height = r + 0.5 * speed * params.dt;
        app.spawn_grain(GrainSpec { velocity: -speed * UP, ..grain_at(height * UP, r) });
        app.step();
        assert_eq!(app.resources.stats.solve.sub_steps, expected_sub_steps(&params, speed, r));
        for _ in 0..10 {
            let (x, v) = first_grain(&app);
            assert!(x.dot(UP) - r > -1e-12 * r, "overlap {}", r - x.dot(UP));
            assert!(v.length() < 1e-9, "rebound or drift: v = {v}");
            app.step();
        }
    }
}
