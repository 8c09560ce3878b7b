//! `talus check` compares a run's final values with its scenario's `[expect]` table: a small
//! pile whose expectations hold, and the same pile with one that does not.

use std::path::{Path, PathBuf};

use talus_cli::check::{CheckRow, check, default_scenarios, table};

/// The fixture pile, its `[expect]` table as given or with `height_m` expected 1 m.
fn scenario(name: &str, failing: bool) -> PathBuf {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small-pile.toml");
    let mut text = std::fs::read_to_string(fixture).unwrap();
    if failing {
        let (before, after) = text.split_once("height_m = { value = ").expect("a height");
        let rest = after.split_once(',').expect("a tolerance").1;
        text = format!("{before}height_m = {{ value = 1.0,{rest}");
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pile.toml");
    std::fs::write(&file, text).unwrap();
    file
}

fn run(file: &Path) -> Vec<CheckRow> {
    check(&[file.to_owned()], &file.with_file_name("runs"), 1).unwrap()
}

#[test]
fn expectations_that_hold_pass() {
    let file = scenario("check-pass", false);
    let rows = run(&file);
    let quantities: Vec<&str> = rows.iter().map(|r| r.quantity.as_str()).collect();
    assert_eq!(
        quantities,
        [
            "angle_left_fit_deg",
            "angle_right_fit_deg",
            "height_m",
            "packing_fraction",
            "angles_agree_deg"
        ]
    );
    assert!(rows.iter().all(CheckRow::passed), "{}", table(&rows));
    assert!(file.with_file_name("runs/pile/summary.json").is_file());
    assert!(
        !file.with_file_name("runs/pile/frames").exists(),
        "a check draws no frames"
    );
    let text = table(&rows);
    assert_eq!(text.lines().count(), 1 + rows.len());
    assert!(text.starts_with("scenario"), "{text}");
    assert_eq!(text.matches("PASS").count(), rows.len(), "{text}");
}

#[test]
fn a_value_off_its_expectation_fails_and_the_others_pass() {
    let rows = run(&scenario("check-fail", true));
    let failed: Vec<&str> = rows
        .iter()
        .filter(|r| !r.passed())
        .map(|r| r.quantity.as_str())
        .collect();
    assert_eq!(failed, ["height_m"], "{}", table(&rows));
    assert_eq!(table(&rows).matches("FAIL").count(), 1);
}

#[test]
fn scenarios_checked_two_at_once_give_the_rows_of_one_at_a_time() {
    let first = scenario("check-jobs", false);
    // the other scenario beside it, its expected height off
    let second = first.with_file_name("off.toml");
    std::fs::rename(scenario("check-jobs-off", true), &second).unwrap();
    let files = [first.clone(), second.clone()];
    let runs = first.with_file_name("runs");
    let at_once = check(&files, &runs, 2).unwrap();
    let one_by_one: Vec<CheckRow> = [
        check(std::slice::from_ref(&first), &runs, 1),
        check(&[second], &runs, 1),
    ]
    .into_iter()
    .flat_map(Result::unwrap)
    .collect();
    assert_eq!(at_once, one_by_one);
    assert_eq!(at_once.iter().filter(|r| !r.passed()).count(), 1);
    let twice = check(&[first.clone(), first], &runs, 2).unwrap_err();
    assert!(format!("{twice:#}").contains("would share"), "{twice:#}");
}

#[test]
fn a_scenario_without_expectations_or_a_folder_without_any_is_an_error() {
    let file = scenario("check-none", false);
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, text.split("[expect]").next().unwrap()).unwrap();
    let error = check(std::slice::from_ref(&file), &file.with_file_name("runs"), 1).unwrap_err();
    assert!(
        format!("{error:#}").contains("no [expect] table"),
        "{error:#}"
    );
    let error = default_scenarios(file.parent().unwrap()).unwrap_err();
    assert!(format!("{error:#}").contains("quick-*.toml"), "{error:#}");
}

#[test]
fn the_default_scenarios_are_the_quick_ones_with_expectations() {
    let file = scenario("check-default", false);
    let dir = file.parent().unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    std::fs::write(dir.join("quick-b.toml"), &text).unwrap();
    std::fs::write(dir.join("quick-a.toml"), &text).unwrap();
    std::fs::write(
        dir.join("quick-c.toml"),
        text.split("[expect]").next().unwrap(),
    )
    .unwrap();
    assert_eq!(
        default_scenarios(dir).unwrap(),
        [dir.join("quick-a.toml"), dir.join("quick-b.toml")]
    );
}
