//! Capillary bridges between wet grains (model.md section 5): the life cycle of a bridge, its
//! attraction in the solve, and a grain hanging under a fixed one by a bridge.
mod common;

in_both_dims! {
    use talus::BridgeVolume;
    use talus::hecs::Entity;

    /// Relative agreement to `tol`.
    fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
        assert!((got - want).abs() <= tol * want.abs(), "{what}: {got:e} != {want:e}");
    }

    fn velocity(app: &App, e: Entity) -> Vector {
        app.world.get::<&talus::Velocity>(e).unwrap().0
    }

    fn mass(app: &App, e: Entity) -> f64 {
        app.world.get::<&talus::Grain>(e).unwrap().mass
    }

    #[test]
    fn bridge_forms_at_touch_follows_the_law_apart_and_breaks_past_rupture() {
        let volume = 1e-12;
        let params = Params { dt: 1e-5, ..capillary_params(volume, Vector::ZERO) };
        let (dt, law) = (params.dt, params.capillary.clone());
        let mut app = app_with(0.4, params);
        let (r_a, r_b) = (3e-4, 2e-4);
        let a = app.spawn_wet_grain(grain_at(Vector::ZERO, r_a));
        let b = app.spawn_wet_grain(grain_at((r_a + r_b + 2e-5) * Vector::X, r_b));
        let (m_a, m_b) = (mass(&app, a), mass(&app, b));
        let (f0, lambda, d) = richefeu(&law, r_a, r_b, volume);
        // closing at `speed` with no net momentum, so that the inelastic impact stops them
        let drive = |app: &mut App, speed: f64| {
            set_velocity(app, a, speed * m_b / (m_a + m_b) * Vector::X);
            set_velocity(app, b, -speed * m_a / (m_a + m_b) * Vector::X);
        };

        // pushed together: no bridge until they touch (g <= 0, or pressed in the last step)
        drive(&mut app, 0.1);
        let mut pressed = false;
        for step in 0.. {
            assert!(step < 1000, "the grains never touched");
            let touching = pressed || gap_between(&app, a, b) <= 0.0;
            let start = app.resources.clock.time;
            app.step();
            let found = bridges(&app);
            if !touching {
                assert!(found.is_empty(), "a bridge before the touch, step {step}");
                pressed = contact_between(&app, a, b).is_some_and(|c| c.impulse.r_n > 0.0);
                continue;
            }
            assert_eq!(found.len(), 1, "no bridge at the touch");
            let bridge = found[0];
            assert_eq!((bridge.a, bridge.b, bridge.formed_at), (a, b, start));
            assert_eq!(bridge.volume, volume);
            assert_close(bridge.d_rupture, d, 1e-12, "rupture distance");
            let stats = app.resources.stats;
            assert_eq!((stats.bridges, stats.bridges_per_grain), (1, 1.0));
            break;
        }

        // pulled apart at a constant speed: each step the pair gets exactly r_c = f_c(g^n) dt
        let mut beyond_lambda = 0;
        let mut broken = false;
        for _ in 0..10_000 {
            drive(&mut app, -0.05);
            let g = gap_between(&app, a, b);
            let v_b = velocity(&app, b);
            app.step();
            let dv_b = velocity(&app, b) - v_b;
            if g > d {
                assert!(bridges(&app).is_empty(), "still bridged at g = {g:e} > {d:e}");
                assert_eq!(app.resources.stats.bridges, 0);
                assert_eq!(dv_b, Vector::ZERO, "attraction after the rupture");
                broken = true;
                break;
            }
            assert_eq!(bridges(&app).len(), 1, "broken early at g = {g:e} <= {d:e}");
            let r_c = -f0 * (-g.max(0.0) / lambda).exp() * dt;
            let c = contact_between(&app, a, b).expect("a bridged pair is in the contact problem");
            assert_close(c.r_c, r_c, 1e-12, &format!("r_c at g = {g:e}"));
            assert_close(c.impulse.r_n, r_c, 1e-12, &format!("r_n at g = {g:e}"));
            assert_close(m_b * dv_b.x, r_c, 1e-9, &format!("momentum change at g = {g:e}"));
            beyond_lambda += usize::from(g > lambda);
        }
        assert!(broken, "the bridge never broke");
        assert!(beyond_lambda > 50, "only {beyond_lambda} steps sampled g > lambda");
        // broken for good: apart, the pair stays dry
        for _ in 0..100 {
            drive(&mut app, -0.05);
            app.step();
            assert!(bridges(&app).is_empty());
        }
    }

    #[test]
    fn wet_grains_that_come_within_rupture_distance_but_never_touch_stay_dry() {
        let volume: f64 = 1e-12;
        let d = volume.cbrt();
        let mut app = app_with(0.4, Params { dt: 1e-5, ..capillary_params(volume, Vector::ZERO) });
        let r = 3e-4;
        let a = app.spawn_wet_grain(grain_at(Vector::ZERO, r));
        let b = app.spawn_wet_grain(grain_at((2.0 * r + 1.2 * d) * Vector::X, r));
        let mut closest = f64::INFINITY;
        for step in 0..2400 {
            // closing 1e-7 m a step down to a gap of 1e-6 m, then parting
            let u = if step < 1190 { 0.01 } else { -0.01 };
            set_velocity(&mut app, a, 0.5 * u * Vector::X);
            set_velocity(&mut app, b, -0.5 * u * Vector::X);
            closest = closest.min(gap_between(&app, a, b));
            app.step();
            assert!(bridges(&app).is_empty(), "a bridge formed at step {step}");
            for c in &app.resources.contacts {
                assert_eq!((c.r_c, c.impulse), (0.0, talus::solver::Impulse::default()));
            }
            assert_eq!(velocity(&app, a), 0.5 * u * Vector::X, "an impulse acted");
        }
        assert!(closest > 0.0 && closest < 0.02 * d, "closest gap {closest:e}");
    }

    #[test]
    fn a_wet_grain_touching_a_dry_one_forms_no_bridge() {
        let mut app = app_with(0.4, capillary_params(1e-12, Vector::ZERO));
        let r = 3e-4;
        app.spawn_wet_grain(grain_at(Vector::ZERO, r));
        app.spawn_grain(grain_at((2.0 * r - 1e-12) * Vector::X, r));
        for _ in 0..10 {
            app.step();
            assert!(bridges(&app).is_empty());
        }
    }

    #[test]
    fn water_content_is_shared_evenly_over_the_bridges() {
        let w = 0.01;
        let mut params = Params { gravity: Vector::ZERO, ..Params::default() };
        params.capillary.volume = BridgeVolume::WaterContent(w);
        let mut app = app_with(0.4, params);
        let r = 3e-4;
        // a touching row of three wet grains, and a dry grain far off
        for k in 0..3 {
            app.spawn_wet_grain(grain_at(k as f64 * (2.0 * r - 1e-12) * Vector::X, r));
        }
        let dry = app.spawn_grain(grain_at(0.01 * UP, r));
        app.step();
        let found = bridges(&app);
        assert_eq!(found.len(), 2);
        let want = w * 3.0 * mass(&app, dry) / 1000.0 / 2.0;
        for bridge in found {
            assert_close(bridge.volume, want, 1e-12, "volume");
            assert_close(bridge.d_rupture, want.cbrt(), 1e-12, "rupture distance");
        }
        let stats = app.resources.stats;
        assert_eq!((stats.bridges, stats.bridges_per_grain), (2, 1.0));
    }

    #[test]
    fn a_wet_grain_bridges_to_a_wall_only_when_asked() {
        for wall_bridges in [false, true] {
            let mut params = capillary_params(1e-12, -G * UP);
            params.capillary.wall_bridges = wall_bridges;
            let (dt, gamma) = (params.dt, params.capillary.surface_tension);
            let mut app = app_with(0.4, params);
            let floor = add_floor(&mut app);
            let r = 3e-4;
            let grain = app.spawn_wet_grain(grain_at(r * UP, r));
            let weight = mass(&app, grain) * G * dt;
            for _ in 0..10 {
                app.step();
            }
            let found = bridges(&app);
            let c = app.resources.contacts[0];
            assert_close(c.impulse.r_n, weight, 1e-9, "the floor carries the weight");
            if !wall_bridges {
                assert!(found.is_empty());
                assert_eq!(c.r_c, 0.0);
                continue;
            }
            assert_eq!(found.len(), 1);
            assert_eq!((found[0].a, found[0].b), (floor, grain));
            // the wall bridges like the grain's mirror image: F0 = 2 pi r gamma
            assert_close(c.r_c, -2.0 * std::f64::consts::PI * r * gamma * dt, 1e-12, "r_c");
            let stats = app.resources.stats;
            assert_eq!((stats.bridges, stats.bridges_per_grain), (1, 0.0));
        }
    }

    /// Radii of the anchor and the hanging grain (m), and the bridge's volume (m^3).
    const R_ANCHOR: f64 = 1.5e-4;
    const R_HUNG: f64 = 3e-4;
    const V_HUNG: f64 = 1e-12;

    /// A wet grain hanging under a fixed wet grain by the bridge formed where they touched,
    /// with the surface tension set so that `F0 = strength m g`.
    fn hanging(strength: f64, decay_exponent: f64) -> (App, Entity) {
        let mut params = capillary_params(V_HUNG, -G * UP);
        params.solver.theta = 1.0;
        params.capillary.decay_exponent = decay_exponent;
        let mut app = app_with(0.4, params);
        spawn_anchor(&mut app, Vector::ZERO, R_ANCHOR);
        let grain = app.spawn_wet_grain(grain_at(-(R_ANCHOR + R_HUNG - 1e-12) * UP, R_HUNG));
        let weight = mass(&app, grain) * G;
        app.resources.params.capillary.surface_tension =
            strength * weight / (2.0 * std::f64::consts::PI * (R_ANCHOR * R_HUNG).sqrt());
        app.step();
        assert_eq!(bridges(&app).len(), 1, "the bridge forms at the touch");
        (app, grain)
    }

    /// The hanging grain's gap under the anchor (m).
    fn hung_gap(app: &App, grain: Entity) -> f64 {
        -app.world.get::<&talus::Position>(grain).unwrap().0.dot(UP) - R_ANCHOR - R_HUNG
    }

    /// Puts the hanging grain at rest at `gap` under the anchor.
    fn release_at(app: &mut App, grain: Entity, gap: f64) {
        app.world.get::<&mut talus::Position>(grain).unwrap().0 = -(R_ANCHOR + R_HUNG + gap) * UP;
        set_velocity(app, grain, Vector::ZERO);
    }

    #[test]
    fn a_grain_hanging_by_a_bridge_balances_at_g_star() {
        // F0 = 1.5 m g: g* = lambda ln 1.5 lies inside the range; the balance is unstable
        // (the attraction weakens with the gap), so g* is pinned from both sides within 1 %
        for decay_exponent in [-0.5, 0.5] {
            let (mut app, grain) = hanging(1.5, decay_exponent);
            let law = app.resources.params.capillary.clone();
            let (f0, lambda, d) = richefeu(&law, R_ANCHOR, R_HUNG, V_HUNG);
            let g_star = lambda * (f0 / (mass(&app, grain) * G)).ln();
            assert!(0.0 < g_star && g_star < d, "g* = {g_star:e}, d_rupture = {d:e}");
            let case = format!("exponent {decay_exponent}, g* = {g_star:e}");

            release_at(&mut app, grain, g_star);
            for _ in 0..300 {
                app.step();
                let g = hung_gap(&app, grain);
                assert!((g - g_star).abs() < 1e-3 * g_star, "{case}: left g* for {g:e}");
            }
            assert!(velocity(&app, grain).length() < 1e-6, "{case}: not at rest");

            release_at(&mut app, grain, 0.99 * g_star);
            for _ in 0..5000 {
                app.step();
            }
            assert!(hung_gap(&app, grain).abs() < 1e-12, "{case}: not pulled back into contact");
            assert_eq!(bridges(&app).len(), 1, "{case}: the bridge broke");

            release_at(&mut app, grain, 1.01 * g_star);
            for _ in 0..5000 {
                app.step();
            }
            assert!(bridges(&app).is_empty(), "{case}: the grain did not fall");
            assert!(hung_gap(&app, grain) > d, "{case}: broken before d_rupture");
        }
    }

    #[test]
    fn a_bridge_weaker_than_the_weight_lets_the_grain_fall() {
        let (mut app, grain) = hanging(0.8, -0.5);
        let law = app.resources.params.capillary.clone();
        let (f0, lambda, d) = richefeu(&law, R_ANCHOR, R_HUNG, V_HUNG);
        let (m, dt) = (mass(&app, grain), app.resources.params.dt);
        let mut bridged_steps = 0;
        loop {
            assert!(bridged_steps < 10_000, "the bridge never broke");
            let (g, v) = (hung_gap(&app, grain), velocity(&app, grain));
            app.step();
            let fall = -(velocity(&app, grain) - v).dot(UP);
            if g > d {
                assert!(bridges(&app).is_empty(), "still bridged at g = {g:e} > {d:e}");
                assert_close(fall, G * dt, 1e-9, "free fall");
                break;
            }
            // under its weight less the bridge's pull at the start-of-step gap
            let pull = f0 * (-g.max(0.0) / lambda).exp();
            assert_close(fall, (G - pull / m) * dt, 1e-9, &format!("fall at g = {g:e}"));
            bridged_steps += 1;
        }
        assert!(bridged_steps > 10, "broken after {bridged_steps} steps");
    }

    #[test]
    fn a_bridge_stronger_than_the_weight_holds_the_grain_in_contact() {
        let (mut app, grain) = hanging(10.0, -0.5);
        let weight = mass(&app, grain) * G * app.resources.params.dt;
        app.step();
        for _ in 0..1000 {
            app.step();
            assert_eq!(bridges(&app).len(), 1);
            let r_n = app.resources.contacts[0].impulse.r_n;
            assert_close(r_n, -weight, 1e-9, "the bridge carries the weight in tension");
            assert!(hung_gap(&app, grain).abs() < 1e-12, "gap {:e}", hung_gap(&app, grain));
        }
        assert!(velocity(&app, grain).length() < 1e-12);
    }

    #[test]
    fn a_wet_pile_runs_bit_identically() {
        let run = || {
            let mut app = rained_box(5);
            app.make_all_wet();
            app.run_until(0.03);
            let links: Vec<u64> = bridges(&app)
                .iter()
                .flat_map(|b| [b.key(), b.volume.to_bits(), b.formed_at.to_bits()])
                .collect();
            (state_bits(&app), links)
        };
        let (a, b) = (run(), run());
        assert!(!a.1.is_empty(), "no bridge formed");
        assert!(a == b, "runs differ");
    }
}
