//! A grain against a wall made of parts (a polyline, a triangle mesh, a compound) has a
//! contact for each part it touches: in a 90° V notch made as one such wall, under 100 g, it
//! rests on both flanks, each frictionless contact carrying `m g dt / (2 cos 45°)`; parts that meet it at
//! one point (a shared vertex or edge) give one contact, so that a grain sliding over the
//! joint of two flat parts keeps its speed.
mod common;

in_both_dims! {
    use talus::math::{IDENTITY, pose};
    use talus::math::parry::shape::SharedShape;

    const R: f64 = 3e-4;
    /// Half the length of a flank, and half the notch's length along y in 3D (m).
    const L: f64 = 5e-3;

    /// A point of the vertical plane of x and up (y = `y` in 3D).
    fn p(x: f64, y: f64, up: f64) -> Vector {
        if DIM == 2 { Vector::from_slice(&[x, up]) } else { Vector::from_slice(&[x, y, up]) }
    }

    /// The notch's flanks at +-45° meeting along the origin, as one wall of each kind the
    /// dimension has: a polyline (2D) or a triangle mesh (3D), and a compound of its parts.
    fn notches() -> Vec<(&'static str, SharedShape)> {
        let (a, o, b) = (p(-L, 0.0, L), p(0.0, 0.0, 0.0), p(L, 0.0, L));
        let whole = pose(Vector::ZERO, IDENTITY);
        if DIM == 2 {
            let parts = vec![(whole, SharedShape::segment(a, o)), (whole, SharedShape::segment(o, b))];
            vec![
                ("polyline", SharedShape::polyline(vec![a, o, b], None)),
                ("compound", SharedShape::compound(parts)),
            ]
        } else {
            // each flank two triangles split along a diagonal, on which the grain touches it
            let v = vec![p(-L, -L, L), p(0.0, -L, 0.0), p(L, -L, L), p(-L, L, L), p(0.0, L, 0.0), p(L, L, L)];
            let triangles = [[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]];
            let parts = triangles
                .iter()
                .map(|t: &[usize; 3]| (whole, SharedShape::triangle(v[t[0]], v[t[1]], v[t[2]])))
                .collect();
            let indices = triangles.iter().map(|t| t.map(|k| k as u32)).collect();
            vec![
                ("mesh", SharedShape::trimesh(v, indices).unwrap()),
                ("compound", SharedShape::compound(parts)),
            ]
        }
    }

    #[test]
    fn a_grain_in_a_notch_rests_on_both_flanks() {
        for (kind, shape) in notches() {
            let g = 100.0 * G;
            let mut params = Params { gravity: -g * UP, ..Params::default() };
            params.solver.tol = 1e-12;
            let dt = params.dt;
            // frictionless: with friction the flanks' loads are not unique
            let mut app = app_with(0.0, params);
            app.spawn_wall(WallShape::Shape(shape), 0, Vector::ZERO, IDENTITY);
            // touching both flanks, just above them
            let start = (R * 2f64.sqrt() + 1e-9) * UP;
            app.spawn_grain(grain_at(start, R));
            let steps = (1.0 / dt).round() as usize;
            for _ in 0..steps {
                app.step();
            }
            let (x, _) = first_grain(&app);
            assert!(x.distance(start) < 1e-3 * R, "{kind}: the grain left the notch: {x}");
            let overlap = max_overlap(&app);
            assert!(overlap < 1e-3 * R, "{kind}: overlap {overlap}");
            let mass = app.world.query::<&talus::Grain>().iter().next().unwrap().mass;
            let expected = mass * g * dt / (2.0 * std::f64::consts::FRAC_PI_4.cos());
            let loads: Vec<f64> = app
                .resources
                .contacts
                .iter()
                .map(|c| c.impulse.r_n)
                .filter(|&r_n| r_n > 0.0)
                .collect();
            assert_eq!(loads.len(), 2, "{kind}: {loads:?}");
            for r_n in loads {
                assert!((r_n - expected).abs() < 1e-6 * expected, "{kind}: {r_n}, expected {expected}");
            }
        }
    }

    #[test]
    fn a_grain_slides_over_a_joint_of_two_flat_parts_at_its_speed() {
        // two flat parts meeting along x = 0, in one wall of each kind
        let (a, o, b) = (p(-L, 0.0, 0.0), p(0.0, 0.0, 0.0), p(L, 0.0, 0.0));
        let whole = pose(Vector::ZERO, IDENTITY);
        let floors = if DIM == 2 {
            vec![
                SharedShape::polyline(vec![a, o, b], None),
                SharedShape::compound(vec![(whole, SharedShape::segment(a, o)), (whole, SharedShape::segment(o, b))]),
            ]
        } else {
            let v = vec![p(-L, -L, 0.0), p(0.0, -L, 0.0), p(L, -L, 0.0), p(-L, L, 0.0), p(0.0, L, 0.0), p(L, L, 0.0)];
            vec![SharedShape::trimesh(v, vec![[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4]]).unwrap()]
        };
        for floor in floors {
            let mut params = Params::default();
            params.solver.tol = 1e-12;
            let dt = params.dt;
            let mut app = app_with(0.0, params);
            app.spawn_wall(WallShape::Shape(floor), 0, Vector::ZERO, IDENTITY);
            let speed = 0.05;
            let mut spec = grain_at(p(-2.0 * R, 0.0, R), R);
            spec.velocity = speed * Vector::X;
            app.spawn_locked_grain(spec);
            // across the joint and 2 radii beyond it
            let steps = (4.0 * R / speed / dt).round() as usize;
            let mut highest: f64 = 0.0;
            for _ in 0..steps {
                app.step();
                let (x, v) = first_grain(&app);
                highest = highest.max((x.dot(UP) - R).abs());
                assert!((v - speed * Vector::X).length() < 1e-9, "at x = {}: v = {v}", x.x);
            }
            let (x, _) = first_grain(&app);
            assert!(x.x > 1.5 * R, "the grain did not cross the joint: {x}");
            assert!(highest < 1e-9, "a bump of {highest} m");
        }
    }
}
