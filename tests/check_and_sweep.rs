//! The `talus check`, `talus sweep` and `talus converge` commands, and `talus run` into a
//! folder that holds a run, run as the binary: exit statuses, messages and the files they
//! write. The scenario is the small pile of the CLI's test fixtures.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh folder holding the fixture pile as `pile.toml`, its `height_m` expectation set to
/// `height` when given.
fn setup(name: &str, height: Option<f64>) -> PathBuf {
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/cli/tests/fixtures/small-pile.toml");
    let mut text = std::fs::read_to_string(fixture).unwrap();
    if let Some(height) = height {
        let (before, after) = text.split_once("height_m = { value = ").expect("a height");
        let rest = after.split_once(',').expect("a tolerance").1;
        text = format!("{before}height_m = {{ value = {height:?},{rest}");
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("pile.toml"), text).unwrap();
    dir
}

fn talus(dir: &Path, args: &[&str]) -> (bool, String) {
    let Output {
        status,
        stdout,
        stderr,
    } = Command::new(env!("CARGO_BIN_EXE_talus"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&stdout).into_owned() + &String::from_utf8_lossy(&stderr);
    (status.success(), text)
}

#[test]
fn check_exits_zero_when_every_expectation_holds_and_non_zero_otherwise() {
    let dir = setup("cli-check-pass", None);
    let (ok, text) = talus(&dir, &["check", "pile.toml", "--threads", "1"]);
    assert!(ok, "{text}");
    assert!(text.contains("PASS") && !text.contains("FAIL"), "{text}");
    assert!(dir.join("runs/check/pile/summary.json").is_file());

    let dir = setup("cli-check-fail", Some(1.0));
    let (ok, text) = talus(&dir, &["check", "pile.toml", "--out", "checked"]);
    assert!(!ok, "a failed expectation passed: {text}");
    assert!(text.contains("FAIL"), "{text}");
    assert!(text.contains("1 of 5 expectations failed"), "{text}");
    assert!(dir.join("checked/pile/summary.json").is_file());
}

#[test]
fn sweep_runs_every_point_and_writes_its_table_and_plot() {
    let dir = setup("cli-sweep", None);
    let (ok, text) = talus(
        &dir,
        &[
            "sweep",
            "pile.toml",
            "--set",
            "mu=0.2,0.6",
            "--jobs",
            "2",
            "--out",
            "swept",
        ],
    );
    assert!(ok, "{text}");
    let csv = std::fs::read_to_string(dir.join("swept/sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(
        lines[0].starts_with("mu,angle_left_fit_deg,angle_right_fit_deg,"),
        "{csv}"
    );
    assert!(lines[0].ends_with(",wall_s"), "{csv}");
    assert!(
        lines[1].starts_with("0.2,") && lines[2].starts_with("0.6,"),
        "{csv}"
    );
    let png = std::fs::read(dir.join("swept/sweep.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let point = std::fs::read_to_string(dir.join("swept/point-001/scenario.toml")).unwrap();
    assert!(point.contains("default_friction = 0.6"), "{point}");

    // Run again with a point changed: the unchanged one is not run again.
    let summary = dir.join("swept/point-000/summary.json");
    let written = std::fs::metadata(&summary).unwrap().modified().unwrap();
    let args = [
        "sweep",
        "pile.toml",
        "--set",
        "mu=0.2,0.3",
        "--out",
        "swept",
    ];
    let (ok, text) = talus(&dir, &args);
    assert!(ok, "{text}");
    assert!(text.contains("2 points (1 already run)"), "{text}");
    let kept = std::fs::metadata(&summary).unwrap().modified().unwrap();
    assert_eq!(kept, written, "the point of mu = 0.2 ran again");
    let csv = std::fs::read_to_string(dir.join("swept/sweep.csv")).unwrap();
    assert!(csv.lines().nth(2).unwrap().starts_with("0.3,"), "{csv}");

    // A value put back between the others: every run is found where it is, none replaced.
    let args = [
        "sweep",
        "pile.toml",
        "--set",
        "mu=0.2,0.3,0.6",
        "--out",
        "swept",
    ];
    let (ok, text) = talus(&dir, &args);
    assert!(ok, "{text}");
    assert!(text.contains("3 points (3 already run)"), "{text}");
    let csv = std::fs::read_to_string(dir.join("swept/sweep.csv")).unwrap();
    let values: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(values, ["0.2", "0.3", "0.6"], "{csv}");
}

/// `summary.json`'s final state hash in the run folder `dir`.
fn state_hash(dir: &Path) -> String {
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&summary).unwrap();
    json["final"]["state_hash"].as_str().unwrap().to_owned()
}

#[test]
fn sweep_goes_on_with_a_point_stopped_after_a_checkpoint() {
    let dir = setup("cli-sweep-resume", None);
    let text = std::fs::read_to_string(dir.join("pile.toml")).unwrap();
    let sweep = |duration: &str, out: &str| {
        let scenario = text.replace("duration = 0.25", &format!("duration = {duration}"));
        std::fs::write(dir.join("pile.toml"), scenario).unwrap();
        let args = ["sweep", "pile.toml", "--set", "mu=0.2", "--out", out];
        let (ok, text) = talus(&dir, &args);
        assert!(ok, "{text}");
        text
    };
    sweep("0.2", "whole");
    // the same point run to 0.1 s is the 0.2 s run stopped at its checkpoint of 0.1 s, as a
    // kill would leave it: its scenario the 0.2 s one's, no summary
    sweep("0.1", "parts");
    let (whole, parts) = (dir.join("whole/point-000"), dir.join("parts/point-000"));
    std::fs::copy(whole.join("scenario.toml"), parts.join("scenario.toml")).unwrap();
    std::fs::remove_file(parts.join("summary.json")).unwrap();
    std::fs::write(parts.join("log.txt"), "the first part's log\n").unwrap();

    let text = sweep("0.2", "parts");
    assert!(text.contains("1 points (0 already run)"), "{text}");
    assert_eq!(
        state_hash(&parts),
        state_hash(&whole),
        "not the uninterrupted run's end"
    );
    let log = std::fs::read_to_string(parts.join("log.txt")).unwrap();
    let ended = format!("(state {})", state_hash(&whole));
    assert!(
        log.starts_with("the first part's log\n") && log.contains(&ended),
        "the point ran from the start, or its log was not added to: {log}"
    );
}

#[test]
fn converge_runs_the_tolerances_and_steps_and_writes_the_table_and_plot() {
    let dir = setup("cli-converge", None);
    let text = std::fs::read_to_string(dir.join("pile.toml")).unwrap();
    let short = text.replace("duration = 0.25", "duration = 0.1");
    std::fs::write(dir.join("pile.toml"), short).unwrap();
    let args = ["converge", "pile.toml", "--tol", "1e-5,1e-4", "--jobs", "2"];
    let (ok, text) = talus(&dir, &args);
    assert!(ok, "{text}");
    let study = dir.join("runs/converge/pile");
    let table = std::fs::read_to_string(study.join("converge.md")).unwrap();
    assert!(text.contains(&table), "the table is printed: {text}");
    // a row per tolerance and step, loosest and longest first: the scenario's dt and half of it
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| 1e-")).collect();
    let settings: Vec<String> = rows
        .iter()
        .map(|r| r.split(" | ").take(2).collect::<Vec<_>>().join(" "))
        .collect();
    assert_eq!(
        settings,
        ["| 1e-4 2e-4", "| 1e-5 2e-4", "| 1e-4 1e-4", "| 1e-5 1e-4"],
        "{table}"
    );
    // the loosest setting is compared with the next tighter one and with the shorter step
    let cells: Vec<&str> = rows[0]
        .trim_matches('|')
        .split('|')
        .map(str::trim)
        .collect();
    assert!(cells[cells.len() - 2].ends_with('%') || cells[cells.len() - 2].ends_with('✗'));
    assert!(cells[cells.len() - 1].contains('°'), "{table}");
    let last: Vec<&str> = rows[3]
        .trim_matches('|')
        .split('|')
        .map(str::trim)
        .collect();
    assert_eq!(
        last[last.len() - 2..],
        ["–", "–"],
        "the tightest has nothing to compare with"
    );
    let verdicts = [
        "Converged in the tolerance",
        "Not converged in the tolerance",
    ];
    assert_eq!(
        verdicts.iter().filter(|v| table.contains(*v)).count(),
        1,
        "{table}"
    );
    let png = std::fs::read(study.join("angle_vs_tolerance.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let csv = std::fs::read_to_string(study.join("sweep.csv")).unwrap();
    assert!(csv.starts_with("solver.tol,dt,"), "{csv}");
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",sweeps_per_step,max_overlap_rel,wall_s")
    );
    assert_eq!(csv.lines().count(), 5, "{csv}");
}

#[test]
fn sweep_refuses_a_key_the_scenario_does_not_have() {
    let dir = setup("cli-sweep-bad", None);
    for (key, named) in [
        ("solver.tolx=1e-4", "`solver.tolx` is not a key"),
        ("frictoin=0.2", "`frictoin` is not a key"),
        ("wall.5.material=x", "`wall` has 2 entries"),
        ("dt.x=1", "`dt` is a value"),
        ("mu", "not KEY=v1,v2"),
    ] {
        let (ok, text) = talus(
            &dir,
            &["sweep", "pile.toml", "--set", key, "--out", "swept"],
        );
        assert!(!ok, "{key} accepted: {text}");
        assert!(text.contains(named), "{key}: {text}");
    }
    assert!(
        !dir.join("swept/point-000").exists(),
        "nothing runs before every key is checked"
    );
}

#[test]
fn run_refuses_a_folder_holding_a_run_and_replaces_it_whole_with_force() {
    let dir = setup("cli-run-twice", None);
    let text = std::fs::read_to_string(dir.join("pile.toml")).unwrap();
    std::fs::write(
        dir.join("pile.toml"),
        text.replace("duration = 0.25", "duration = 0.06"),
    )
    .unwrap();
    let run = ["run", "pile.toml", "--no-render", "--out", "out"];
    let (ok, text) = talus(&dir, &run);
    assert!(ok, "{text}");
    let summary = dir.join("out/summary.json");
    let written = std::fs::read(&summary).unwrap();

    let (ok, text) = talus(&dir, &run);
    assert!(!ok && text.contains("holds an earlier run"), "{text}");
    assert!(text.contains("--force"), "{text}");
    assert_eq!(
        std::fs::read(&summary).unwrap(),
        written,
        "the earlier run was touched"
    );

    // a snapshot the new run will not write, and a file of the user's
    let stale = dir.join("out/snapshots/snapshot_00099.bin");
    std::fs::copy(dir.join("out/snapshots/snapshot_00000.bin"), &stale).unwrap();
    std::fs::write(dir.join("out/notes.txt"), "mine").unwrap();
    let old_plot = dir.join("out/plots/bridges.png");
    std::fs::create_dir_all(old_plot.parent().unwrap()).unwrap();
    std::fs::write(&old_plot, "an earlier drawing").unwrap();
    let (ok, text) = talus(&dir, &[&run[..], &["--force"]].concat());
    assert!(ok, "{text}");
    assert!(!stale.exists(), "a file of the earlier run outlived it");
    assert!(!old_plot.exists(), "a plot of the earlier run outlived it");
    assert!(
        dir.join("out/notes.txt").exists(),
        "a file that is not a run's was removed"
    );
    assert!(summary.is_file());
}

#[test]
fn a_deposit_that_does_not_settle_says_what_to_change() {
    let dir = setup("cli-unsettled", None);
    let text = std::fs::read_to_string(dir.join("pile.toml")).unwrap();
    let before = text.split("[expect]").next().unwrap();
    let unsettled = format!("{before}\n[settle]\nspeed = 1e-9\nmax_time = 0.01\n");
    std::fs::write(dir.join("pile.toml"), unsettled).unwrap();
    let (ok, text) = talus(&dir, &["run", "pile.toml", "--no-render", "--out", "out"]);
    assert!(!ok, "{text}");
    assert!(
        text.contains("pile.toml: settle: the deposit did not settle"),
        "{text}"
    );
    assert!(
        text.contains("after 0.01 s, above settle.speed = 1e-9 m/s"),
        "{text}"
    );
    assert!(text.contains("settle.max_time"), "{text}");
}
