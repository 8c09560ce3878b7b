//! `talus check`: regression tests. Each scenario with an `[expect]` table is run (data only,
//! no images) and its final values in `summary.json` are compared with the expected ones.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use talus_snapshot::run_folder;
use talus2d::scenario::ANGLES_AGREE;

use crate::engine::Scenario;

/// Where `talus check` looks for scenarios when given none.
pub const SCENARIOS: &str = "assets/scenarios";

/// One expectation of one scenario, checked.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckRow {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The `final.*` name of the value (or `angles_agree_deg`: the difference of the left
    /// and right fitted angles).
    pub quantity: String,
    /// The expected value.
    pub expected: f64,
    /// The largest difference that passes.
    pub tolerance: f64,
    /// The value of the run (NaN where the run could not measure it).
    pub got: f64,
}

impl CheckRow {
    /// Whether the value is within tolerance (a NaN never is).
    pub fn passed(&self) -> bool {
        (self.got - self.expected).abs() <= self.tolerance
    }
}

/// The `quick-*.toml` scenarios of `dir` that have an `[expect]` table, sorted by name.
pub fn default_scenarios(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).with_context(|| {
        format!(
            "cannot list {} (run from the repository root)",
            dir.display()
        )
    })?;
    let mut found = Vec::new();
    for entry in entries {
        let path = entry
            .with_context(|| format!("cannot list {}", dir.display()))?
            .path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name.starts_with("quick-") && name.ends_with(".toml") && has_expect(&path)? {
            found.push(path);
        }
    }
    if found.is_empty() {
        bail!(
            "no {}/quick-*.toml has an [expect] table: name the scenarios to check",
            dir.display()
        );
    }
    found.sort();
    Ok(found)
}

fn has_expect(path: &Path) -> Result<bool> {
    let table: toml::Table = crate::shared::read(path)?
        .parse()
        .map_err(|e: toml::de::Error| anyhow::anyhow!("{}: {}", path.display(), e.message()))?;
    Ok(table.contains_key("expect"))
}

/// Wall-clock (s) per grain and time step, settling included, in 2D and 3D: the quick presets'
/// runs on this project's 2-core machine (2 000 discs for 2 s: about 120 s; 2 000 spheres:
/// about 360 s). For an estimate only.
const GRAIN_STEP_S: [f64; 2] = [3.0e-6, 9.0e-6];

/// How long `talus check` of `files` into `runs` should take (s), and how that was found:
/// each scenario's last check in `runs` where one completed (its simulation time), else its
/// grains and steps at [`GRAIN_STEP_S`].
pub fn estimate(files: &[PathBuf], runs: &Path) -> Result<(f64, String)> {
    let (mut total, mut measured) = (0.0, 0);
    for file in files {
        let last = runs
            .join(file.file_stem().unwrap_or_default())
            .join(run_folder::SUMMARY);
        let wall = read_summary(&last).ok().and_then(|json| {
            let completed = json.get("status")? == "completed";
            let perf = json["perf"]["wall_s"].as_f64()?;
            let settle = json["settle"]["wall_s"].as_f64().unwrap_or(0.0);
            completed.then_some(perf + settle)
        });
        total += match wall {
            Some(wall) => {
                measured += 1;
                wall
            }
            None => {
                let scenario = Scenario::parse(file, &crate::shared::read(file)?)?;
                let (grains, steps) = scenario.size()?;
                grains as f64 * steps as f64 * GRAIN_STEP_S[scenario.dim() - 2]
            }
        };
    }
    let how = match measured {
        0 => "from their grains and steps".to_owned(),
        n if n == files.len() => format!("as their last check in {} took", runs.display()),
        n => format!(
            "{n} as their last check in {} took, {} from their grains and steps",
            runs.display(),
            files.len() - n
        ),
    };
    Ok((total, how))
}

/// Runs each of `files` into `runs/<scenario name>` (data only), `jobs` at once, each on its
/// share of the pool's threads, and checks its final values against its `[expect]` table: a
/// row per expectation, in file order. A scenario without expectations, or that fails to
/// run, is an error. (The quick presets run faster side by side on a thread each than one
/// after the other on two: their few thousand contacts keep two threads waiting on each
/// other.)
pub fn check(files: &[PathBuf], runs: &Path, jobs: usize) -> Result<Vec<CheckRow>> {
    let mut names = std::collections::HashSet::new();
    if let Some(file) = files.iter().find(|f| !names.insert(f.file_stem())) {
        let folder = runs.join(file.file_stem().unwrap_or_default());
        bail!(
            "{}: two scenarios of this name would share {}: rename one",
            file.display(),
            folder.display()
        );
    }
    let threads = (rayon::current_num_threads() / jobs.max(1)).max(1);
    let pool = || {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .use_current_thread()
            .build()
            .context("cannot start a check's threads")
    };
    let checked = crate::shared::at_most(files.len(), jobs, pool, |pool, k| match pool {
        Ok(pool) => pool.install(|| check_one(&files[k], runs)),
        Err(e) => Err(anyhow::anyhow!("{e:#}")),
    });
    let mut rows = Vec::new();
    for file_rows in checked {
        rows.extend(file_rows?);
    }
    Ok(rows)
}

/// [`check`]'s rows of one scenario `file`, run into `runs/<scenario name>`.
fn check_one(file: &Path, runs: &Path) -> Result<Vec<CheckRow>> {
    let text = crate::shared::read(file)?;
    let expectations = Scenario::parse(file, &text)?.expectations()?;
    if expectations.is_empty() {
        bail!("{}: expect: no [expect] table to check", file.display());
    }
    let out = runs.join(file.file_stem().unwrap_or_default());
    crate::run_data(
        file,
        &text,
        &out,
        &crate::RunOptions::default(),
        crate::Start::Replace,
    )?;
    let summary = out.join(run_folder::SUMMARY);
    let last = read_final(&summary)?;
    let mut rows = Vec::new();
    for (name, expected, tolerance) in expectations {
        let got = if name == ANGLES_AGREE {
            let left = number(&last, &summary, "angle_left_fit_deg")?;
            (left - number(&last, &summary, "angle_right_fit_deg")?).abs()
        } else {
            number(&last, &summary, name)?
        };
        rows.push(CheckRow {
            scenario: file.to_owned(),
            quantity: name.to_owned(),
            expected,
            tolerance,
            got,
        });
    }
    Ok(rows)
}

/// The `final` object of a `summary.json`.
pub(crate) fn read_final(summary: &Path) -> Result<serde_json::Value> {
    final_of(&read_summary(summary)?, summary)
}

/// A `summary.json`, whole.
pub(crate) fn read_summary(summary: &Path) -> Result<serde_json::Value> {
    serde_json::from_str(&crate::shared::read(summary)?)
        .with_context(|| format!("{}: not JSON", summary.display()))
}

/// The `final` object of `json`, read from `summary`.
pub(crate) fn final_of(json: &serde_json::Value, summary: &Path) -> Result<serde_json::Value> {
    match json.get("final") {
        Some(last) => Ok(last.clone()),
        None => bail!("{}: no `final` object", summary.display()),
    }
}

/// `final.<name>`: a number, or null for a value the run could not measure (NaN).
pub(crate) fn number(last: &serde_json::Value, summary: &Path, name: &str) -> Result<f64> {
    match last.get(name) {
        Some(serde_json::Value::Null) => Ok(f64::NAN),
        Some(value) => value
            .as_f64()
            .with_context(|| format!("{}: final.{name} is not a number", summary.display())),
        None => bail!("{}: no final.{name}", summary.display()),
    }
}

/// The rows as an aligned text table with a header.
pub fn table(rows: &[CheckRow]) -> String {
    let header = [
        "scenario",
        "quantity",
        "expected",
        "tolerance",
        "got",
        "result",
    ];
    let cells: Vec<[String; 6]> = rows
        .iter()
        .map(|r| {
            [
                r.scenario.display().to_string(),
                r.quantity.clone(),
                cell(r.expected),
                cell(r.tolerance),
                cell(r.got),
                if r.passed() { "PASS" } else { "FAIL" }.to_owned(),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &cells {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.len());
        }
    }
    let mut text = String::new();
    for row in std::iter::once(header.map(str::to_owned)).chain(cells) {
        let line: Vec<String> = row
            .iter()
            .zip(widths)
            .map(|(cell, w)| format!("{cell:<w$}"))
            .collect();
        writeln!(text, "{}", line.join("  ").trim_end()).expect("writing to a String");
    }
    text
}

/// A value in four significant digits or so, in scientific notation when small.
fn cell(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || v.abs() >= 0.1 {
        format!("{v:.4}")
    } else {
        format!("{v:.4e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_takes_the_last_completed_check_else_the_grains_and_steps() {
        let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/small-pile.toml");
        let runs = std::env::temp_dir().join(format!("talus-estimate-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&runs);
        // 120 discs, 0.25 s at 2e-4 s: 1 250 steps
        let from_size = 120.0 * 1250.0 * GRAIN_STEP_S[0];
        let (first, how) = estimate(std::slice::from_ref(&fixture), &runs).unwrap();
        assert!((first - from_size).abs() < 1e-12, "{first}");
        assert_eq!(how, "from their grains and steps");
        let summary = |status: &str| {
            format!(
                r#"{{"status": "{status}", "perf": {{"wall_s": 100.0}}, "settle": {{"wall_s": 20.0}}}}"#
            )
        };
        let dir = runs.join("small-pile");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(run_folder::SUMMARY), summary("interrupted")).unwrap();
        let (interrupted, _) = estimate(std::slice::from_ref(&fixture), &runs).unwrap();
        assert!(
            (interrupted - from_size).abs() < 1e-12,
            "an unfinished run is no measure"
        );
        std::fs::write(dir.join(run_folder::SUMMARY), summary("completed")).unwrap();
        let two = [fixture.clone(), fixture];
        let (last, how) = estimate(&two, &runs).unwrap();
        assert_eq!(last, 240.0);
        assert!(how.starts_with("as their last check"), "{how}");
        std::fs::remove_dir_all(&runs).unwrap();
    }
}
