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
}
