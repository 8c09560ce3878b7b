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
        Scenario::parse(&text(duration), Path::new("resume.toml")).unwrap()
    }

    /// The file of [`scenario`].
    fn text(duration: f64) -> String {
        format!(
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
        )
    }

    #[test]
    fn a_resumed_run_ends_as_the_uninterrupted_one() {
        let dir = std::env::temp_dir().join(format!("talus-resume-{}d-{}", talus::DIM, std::process::id()));
        let (whole, parts) = (dir.join("whole"), dir.join("parts"));
        let expected = talus::output::run(&scenario(0.18), &whole, &[], &mut []).unwrap();
        let first = talus::output::run(&scenario(0.09), &parts, &[], &mut []).unwrap();
        assert_ne!(first.end.state_hash, expected.end.state_hash);
        // a row after the checkpoint torn by a kill, dropped on resuming
        let mut series_file = std::fs::OpenOptions::new().append(true).open(parts.join("series.csv")).unwrap();
        std::io::Write::write_all(&mut series_file, b"0.095,1e-9,12").unwrap();
        let resumed = talus::output::resume(&scenario(0.18), &parts, &[], &mut []).unwrap();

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
    fn extra_output_times_are_met_at_their_step_and_change_nothing() {
        let dir = std::env::temp_dir().join(format!("talus-extra-{}d-{}", talus::DIM, std::process::id()));
        let plain = talus::output::run(&scenario(0.07), &dir.join("plain"), &[], &mut []).unwrap();
        let mut seen = Vec::new();
        // 0.045 s falls inside an interval, 0.06 s ends one, 1 s is past the end (0.07 s,
        // which closes a shorter last interval)
        let extra = [0.045, 0.06, 1.0];
        let mut recording = talus::output::Snapshots(|s: talus::output::RunStatus, x: &talus::snapshot::Snapshot| {
            if !s.settling {
                seen.push((s.interval, s.extra, s.last, x.time));
            }
        });
        let with = talus::output::run(&scenario(0.07), &dir.join("extra"), &extra, &mut [&mut recording]).unwrap();
        assert_eq!(with.end.state_hash, plain.end.state_hash);
        let series = |d: &Path| std::fs::read_to_string(d.join("series.csv")).unwrap();
        assert_eq!(series(&dir.join("extra")), series(&dir.join("plain")));
        let expected = [
            (Some(0), false, false, 0.0),
            (Some(1), false, false, 0.03),
            (None, true, false, 0.045),
            (Some(2), true, false, 0.06),
            (Some(3), false, true, 0.07),
        ];
        assert_eq!(seen.len(), expected.len(), "{seen:?}");
        for (got, want) in seen.iter().zip(expected) {
            assert_eq!((got.0, got.1, got.2), (want.0, want.1, want.2), "{seen:?}");
            assert!((got.3 - want.3).abs() < 1e-12, "{seen:?}");
        }
        std::fs::remove_dir_all(dir).ok();
    }

    #[test]
    fn a_missing_checkpoint_is_named() {
        let dir = std::env::temp_dir().join("talus-resume-nothing-here");
        let error = talus::output::resume(&scenario(0.1), &dir, &[], &mut []).unwrap_err().to_string();
        assert!(error.contains("checkpoint.bin"), "{error}");
    }

    /// `talus run` of [`scenario`] into `out`, sent `signal` once `ready` holds of the run
    /// folder; returns its exit code.
    fn interrupted_run(out: &Path, signal: &str, ready: impl Fn(&Path) -> bool) -> Option<i32> {
        let file = out.with_extension("toml");
        std::fs::write(&file, text(0.18)).unwrap();
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_talus"))
            .args(["run", "--no-render", "--out"])
            .arg(out)
            .arg(&file)
            .stderr(std::process::Stdio::null())
            .stdout(std::process::Stdio::null())
            .spawn()
            .unwrap();
        while !ready(out) {
            assert!(child.try_wait().unwrap().is_none(), "the run ended before the signal");
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let sent = std::process::Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        child.wait().unwrap().code()
    }

    #[test]
    fn a_signal_stops_a_run_with_its_checkpoint_and_resume_ends_it_as_never_stopped() {
        let dir = std::env::temp_dir()
            .join(format!("talus-signal-{}d-{}", talus::DIM, std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let expected = talus::output::run(&scenario(0.18), &dir.join("whole"), &[], &mut []).unwrap();
        // the run folder's scenario.toml is written once the signals are handled, before
        // the deposit settles; a series row once the lift has begun
        let settling = |out: &Path| out.join("scenario.toml").is_file();
        let lifting = |out: &Path| {
            std::fs::read_to_string(out.join("series.csv")).is_ok_and(|s| s.lines().count() > 2)
        };
        for (name, signal, code, ready) in [
            ("settling", "-INT", 130, &settling as &dyn Fn(&Path) -> bool),
            ("lifting", "-TERM", 143, &lifting),
        ] {
            let out = dir.join(name);
            assert_eq!(interrupted_run(&out, signal, ready), Some(code), "{name}");
            let summary: serde_json::Value =
                serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
            assert_eq!(summary["status"], "interrupted", "{name}");
            // stopped while settling: no settling summary yet
            assert_eq!(summary["settle"].is_null(), name == "settling", "{name}");
            let resumed = std::process::Command::new(env!("CARGO_BIN_EXE_talus"))
                .args(["run", "--no-render", "--resume"])
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .status()
                .unwrap();
            assert!(resumed.success(), "{name}");
            let summary: serde_json::Value =
                serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
            assert_eq!(summary["status"], "completed", "{name}");
            assert_eq!(summary["final"]["state_hash"], expected.end.state_hash.as_str(), "{name}");
        }
        std::fs::remove_dir_all(dir).ok();
    }
}
