//! The same scene run twice gives bit-identical states.
mod common;

in_both_dims! {
    #[test]
    fn same_scene_twice_is_bit_identical() {
        let run = || {
            let mut app = rained_box(11);
            app.run_until(0.05);
            state_bits(&app)
        };
        let (a, b) = (run(), run());
        assert_eq!(a.len(), 500 * 2 * DIM);
        assert!(a == b, "runs differ");
        // the scene moved, so the comparison compares something
        let start = state_bits(&rained_box(11));
        assert!(a != start);
    }

    #[test]
    fn one_and_two_threads_give_bit_identical_states() {
        // 4 000 grains in a box 4 times as wide, landing, solved by the active set as the
        // presets are: enough contacts that the solver sweeps its strips on both threads (the
        // impulse criterion sweeps in memory order, on one)
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut app = rained_box_of(5, 4000, 4.0);
                app.resources.params.solver.displacement_tol = Some(3e-8);
                app.run_until(0.03);
                (state_bits(&app), app.resources.stats.solve.contacts)
            })
        };
        let ((one, contacts), (two, _)) = (run(1), run(2));
        assert!(contacts >= talus::solver::PARALLEL_CONTACTS, "{contacts} contacts");
        assert!(one == two, "1 and 2 threads differ");
    }
}
