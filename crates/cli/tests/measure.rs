//! `talus measure` measures a run folder's snapshots again and finds what the run measured.

mod common;

use std::path::Path;

use common::{HEAP_2D, run_data, setup};
use serde_json::Value;
use talus_cli::measure::{CSV, JSON, SCENARIO, measure_run};

fn json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// Equal to 1e-12 relative, NaN (`null` in JSON) equal to NaN.
fn same(a: f64, b: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// The rows of a CSV file by column name.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn measure_finds_the_final_observables_and_the_series_of_the_run() {
    // Dry, and wet with bridges.
    let wet = HEAP_2D.replace(
        "material = \"sand\"\nfill",
        "material = \"sand\"\nwet = true\nfill",
    );
    assert_ne!(wet, HEAP_2D);
    for (name, scenario) in [("measure-dry", HEAP_2D), ("measure-wet", wet.as_str())] {
        let (out, file) = setup(name, scenario);
        run_data(&file, &out);
        assert_eq!(
            std::fs::read_to_string(out.join(SCENARIO)).unwrap(),
            scenario
        );
        let measured = measure_run(&out).expect("measure");
        assert_eq!(
            (measured.csv.clone(), measured.json.clone()),
            (out.join(CSV), out.join(JSON))
        );

        let summary = json(&out.join("summary.json"));
        let again = json(&measured.json);
        let run = summary["final"]["observables"].as_object().unwrap();
        let found = again["final"].as_object().unwrap();
        assert_eq!(run.len(), found.len());
        for (key, value) in run {
            let (a, b) = (number(value), number(&found[key]));
            assert!(
                same(a, b),
                "{name}: {key}: {a} measured by the run, {b} again"
            );
        }
        for key in [
            "angle_left_fit_deg",
            "angle_right_fit_deg",
            "height_m",
            "packing_fraction",
        ] {
            assert!(
                same(number(&summary["final"][key]), number(&found[key])),
                "{name}: {key}"
            );
        }
        let z = number(&summary["final"]["coordination"]);
        assert!(
            same(z, number(&found["coordination_no_rattlers"])),
            "{name}: coordination"
        );
        assert!(
            number(&found["pile_grains"]) > 0.0,
            "{name}: no pile to measure"
        );
        assert_eq!(
            number(&again["time_s"]),
            number(&summary["final"]["time_s"])
        );

        // The series measured every output interval: each row is a snapshot's, the first
        // at time 0.
        let (series_header, series) = csv(&out.join("series.csv"));
        let (header, rows) = csv(&measured.csv);
        assert_eq!(header[0], "time_s");
        let first = series_header.len() - (header.len() - 1);
        assert_eq!(series_header[first..], header[1..]);
        assert_eq!((rows.len(), measured.rows), (series.len(), series.len()));
        assert_eq!(series[0][0], 0.0, "{name}: no row at t = 0");
        for (row, expected) in rows.iter().zip(&series) {
            assert!(same(row[0], expected[0]), "{name}: time");
            for (c, column) in header.iter().enumerate().skip(1) {
                let (a, b) = (expected[first + c - 1], row[c]);
                assert!(
                    same(a, b),
                    "{name}: t = {}: {column}: {a} in the run, {b} again",
                    row[0]
                );
            }
        }
        if name == "measure-wet" {
            assert!(
                number(&found["bridges_per_grain"]) > 0.0,
                "the wet heap has bridges"
            );
        }
    }
}

#[test]
fn measure_names_what_is_missing_or_broken() {
    let (out, file) = setup("measure-broken", HEAP_2D);
    let message = |rundir: &Path| format!("{:#}", measure_run(rundir).unwrap_err());
    assert!(
        message(&out).contains("no such run folder"),
        "{}",
        message(&out)
    );
    run_data(&file, &out);

    let scenario = out.join(SCENARIO);
    std::fs::write(&scenario, "dim = 2\nduration = \"long\"\n").unwrap();
    let bad = message(&out);
    assert!(
        bad.contains("scenario.toml") && bad.contains("duration"),
        "{bad}"
    );
    std::fs::remove_file(&scenario).unwrap();
    let missing = message(&out);
    assert!(missing.contains("scenario.toml"), "{missing}");
    std::fs::write(&scenario, HEAP_2D).unwrap();

    let snapshot = out.join("snapshots/snapshot_00001.bin");
    std::fs::write(&snapshot, "{ \"dim\": 2 }").unwrap();
    let broken = message(&out);
    assert!(broken.contains("snapshot_00001.bin"), "{broken}");
    assert!(
        !out.join(CSV).exists(),
        "nothing is written from a broken folder"
    );
}
