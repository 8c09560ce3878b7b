//! A run resumed from its checkpoint ends bit-identical to the run never interrupted: the
//! same final state, the same `series.csv`, the same final measurements. The pile is wet, so
//! that bridges and the warm start must come back too, and its enclosure is lifted away.
mod common;

in_both_dims! {
    use std::path::Path;
    use talus::scenario::Scenario;

    /// A vector of the build's dimension: `[x, up]` in 2D, `[x, y, up]` in 3D.
    fn v(x: f64, y: f64, up: f64) -> String {
        if talus::DIM == 2 { format!("[{x}, {up}]") } else { format!("[{x}, {y}, {up}]") }
    }

    /// 120 wet grains settled in an enclosure 4 mm wide, lifted at 5 cm/s from t = 0.
    fn scenario(duration: f64) -> Scenario {
        let text = format!(
            r#"
dim = {dim}
duration = {duration}
dt = 1e-4
output_interval = 0.03
gravity = {g}
default_friction = 0.4

[solver]
displacement_tol = 3e-8
max_push_speed = 1e-3

[settle]
speed = 1e-3

[domain]
min = {lo}
max = {hi}

[capillary]
volume = {{ absolute = 5e-14 }}

[[material]]
name = "sand"
density = 2650.0

[[wall]]
material = "sand"
shape = {{ kind = "box", center = {floor}, half_extents = {half} }}

[[wall]]
material = "sand"
shape = {{ kind = "cylinder", center = {mid}, radius = 0.002, height = 0.01 }}
lift = {{ velocity = {lift}, start = 0.0 }}

[[grains]]
material = "sand"
wet = true
fill = {{ kind = "deposit", base = {base}, width = 0.004, count = 120, radius = [0.00015, 0.0003] }}
"#,
            dim = talus::DIM,
            g = v(0.0, 0.0, -9.81),
            lo = v(-0.01, -0.01, -0.002),
            hi = v(0.01, 0.01, 0.1),
            floor = v(0.0, 0.0, -0.001),
            half = v(0.006, 0.006, 0.001),
            mid = v(0.0, 0.0, 0.005),
            lift = v(0.0, 0.0, 0.05),
            base = v(0.0, 0.0, 0.0),
        );
        Scenario::parse(&text, Path::new("resume.toml")).unwrap()
    }

    #[test]
    fn a_resumed_run_ends_as_the_uninterrupted_one() {
        let dir = std::env::temp_dir().join(format!("talus-resume-{}d-{}", talus::DIM, std::process::id()));
        let (whole, parts) = (dir.join("whole"), dir.join("parts"));
        let quiet = |_: talus::output::RunStatus, _: &talus::snapshot::Snapshot| {};
        let expected = talus::output::run(&scenario(0.18), &whole, quiet).unwrap();
        let first = talus::output::run(&scenario(0.09), &parts, quiet).unwrap();
        assert_ne!(first.end.state_hash, expected.end.state_hash);
        let resumed = talus::output::resume(&scenario(0.18), &parts, quiet).unwrap();

        assert_eq!(resumed.end.state_hash, expected.end.state_hash);
        let series = |d: &Path| std::fs::read_to_string(d.join("series.csv")).unwrap();
        assert_eq!(series(&parts), series(&whole));
        // as text, where NaN (an angle not measured) equals NaN
        assert_eq!(format!("{:?}", resumed.end.observables), format!("{:?}", expected.end.observables));
        assert_eq!(resumed.end.grains_lost, expected.end.grains_lost);
        assert_eq!(resumed.perf.steps, expected.perf.steps);
        assert_eq!(resumed.perf.mean_iterations, expected.perf.mean_iterations);
        assert!(resumed.end.bridges_per_grain > 0.0, "the pile has no bridges to bring back");
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn a_missing_checkpoint_is_named() {
        let dir = std::env::temp_dir().join("talus-resume-nothing-here");
        let quiet = |_: talus::output::RunStatus, _: &talus::snapshot::Snapshot| {};
        let error = talus::output::resume(&scenario(0.1), &dir, quiet).unwrap_err().to_string();
        assert!(error.contains("checkpoint.bin"), "{error}");
    }
}
