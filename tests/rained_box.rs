//! 250 grains rained into a box and left: the kinetic energy decays to rest and stays there,
//! and no overlap exceeds 1e-3 r_min; residual overlap is pushed out at a bounded speed, down
//! to the slop, and leaves no kinetic energy behind.
mod common;

in_both_dims! {
    #[test]
    fn rained_grains_come_to_rest_without_overlap() {
        let r_min = 1.5e-4;
        let mut app = rained_box_of(7, 250, 1.0);
        let (mut peak, mut worst_overlap) = (0.0f64, 0.0f64);
        let mut energy = Vec::new();
        while app.resources.clock.time < 0.8 {
            app.step();
            let stats = app.resources.stats;
            peak = peak.max(stats.kinetic_energy);
            worst_overlap = worst_overlap.max(stats.solve.max_overlap);
            energy.push(stats.kinetic_energy);
        }
        // the whole last 0.3 s at rest: below 1e-4 of the peak, i.e. speeds below 1 % of the
        // fall's
        let tail = &energy[energy.len() - 3000..];
        let tail_max = tail.iter().copied().fold(0.0, f64::max);
        assert!(tail_max < 1e-4 * peak, "still moving: {tail_max:e} J of a peak {peak:e} J");
        assert!(worst_overlap < 1e-3 * r_min, "overlap during the run {worst_overlap:e} m");
        assert!(max_overlap(&app) < 1e-3 * r_min, "final overlap {:e} m", max_overlap(&app));
    }

    #[test]
    fn a_settled_deposit_stays_at_rest_with_the_presets_solver() {
        // the active set at the paper presets' 3e-8 m, pushing out at 1 mm/s: model.md section
        // 8 asks at most 1e-5 m/s of a pile at rest, and no grain drifting
        let r_min = 1.5e-4;
        let mut app = rained_box_of(7, 250, 1.0);
        app.resources.params.solver.displacement_tol = Some(3e-8);
        app.resources.params.solver.max_push_speed = 1e-3;
        if DIM == 3 {
            // spheres without rolling resistance roll on (model.md section 8); the paper 3D
            // presets' value
            app.resources.materials.set_rolling_resistance(0, 0, 0.7);
        }
        while app.resources.clock.time < 0.8 {
            app.step();
        }
        let start = grain_positions(&app);
        // the speeds of the centres: in 3D a sphere may keep a spin about its contact normal,
        // which nothing in the model resists (model.md section 3), and nothing moves with it
        let (mut mv2, mut mass) = (0.0, 0.0);
        while app.resources.clock.time < 1.3 {
            app.step();
            for (g, v) in app.world.query::<(&talus::Grain, &talus::Velocity)>().iter() {
                mv2 += g.mass * v.0.length_squared();
                mass += g.mass;
            }
        }
        let rms_speed = (mv2 / mass).sqrt();
        let drift = start
            .iter()
            .zip(grain_positions(&app))
            .map(|((_, a), (_, b))| a.distance(b))
            .fold(0.0, f64::max);
        assert!(rms_speed <= 1e-5, "root-mean-square speed {rms_speed:e} m/s at rest");
        assert!(drift <= 1e-2 * r_min, "a grain drifted {:e} r_min in 0.5 s", drift / r_min);
    }

    #[test]
    fn overlap_is_pushed_out_at_bounded_speed_and_leaves_no_energy() {
        let r = 3e-4;
        let params = Params { gravity: Vector::ZERO, ..Params::default() };
        let step = params.solver.max_push_speed * params.dt;
        let mut app = app_with(0.4, params);
        add_floor(&mut app);
        let overlap = 3e-3 * r;
        // the push-out leaves the slop, half the overlap tolerance (1e-3 r_min by default)
        let slop = 0.5e-3 * r;
        app.spawn_grain(grain_at((r - overlap) * UP, r));
        let mut last = first_grain(&app).0;
        for _ in 0..200 {
            app.step();
            let (x, v) = first_grain(&app);
            assert!(x.distance(last) <= step * (1.0 + 1e-9), "pushed {:e} m in a step", x.distance(last));
            assert!(v.length() < 1e-15, "the push-out left a velocity {v}");
            last = x;
        }
        let left = r - last.dot(UP);
        assert!((left - slop).abs() < 1e-12 * r, "overlap left: {left:e} m, not the slop {slop:e} m");
    }
}
