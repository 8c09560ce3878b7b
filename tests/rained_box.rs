//! 500 grains rained into a box and left: the kinetic energy decays to rest and stays there
//! (the removal of overlap injects no energy), and no overlap exceeds 1e-3 r_min.
mod common;

in_both_dims! {
    #[test]
    fn rained_grains_come_to_rest_without_overlap() {
        let r_min = 1.5e-4;
        let mut app = rained_box(7);
        let (mut peak, mut worst_overlap) = (0.0f64, 0.0f64);
        let mut energy = Vec::new();
        while app.resources.clock.time < 0.8 {
            app.step();
            let stats = app.resources.stats;
            peak = peak.max(stats.kinetic_energy);
            worst_overlap = worst_overlap.max(stats.max_overlap);
            energy.push(stats.kinetic_energy);
        }
        // the last 0.3 s: at rest (below 1e-5 of the peak, speeds below 0.3 % of the fall's)
        // and never gaining energy (spheres without rolling resistance may still creep)
        let tail = &energy[energy.len() - 3000..];
        let tail_max = tail.iter().copied().fold(0.0, f64::max);
        assert!(tail_max < 1e-5 * peak, "still moving: {tail_max:e} J of a peak {peak:e} J");
        assert!(tail_max <= tail[0] * (1.0 + 1e-3), "energy injected: {tail_max:e} J > {:e} J", tail[0]);
        assert!(worst_overlap < 1e-3 * r_min, "overlap during the run {worst_overlap:e} m");
        assert!(max_overlap(&app) < 1e-3 * r_min, "final overlap {:e} m", max_overlap(&app));
    }
}
