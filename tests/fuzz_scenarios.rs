//! Mutated scenario files, thousands of them: each is refused with an error that names the
//! file, or builds and steps; none panics, none hangs (a few steps each). The mutations are
//! those a user makes by mistake: a value of the wrong kind or size, a line lost or doubled,
//! a key misspelt, a file cut short. The refused ones, given to the `talus` binary, exit with
//! status 2 and an error line naming the file, and leave no run folder.

use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Values that fit no key, or only just.
const HOSTILE: &[&str] = &[
    "0",
    "-1",
    "0.0",
    "-0.5",
    "1e300",
    "-1e300",
    "1e-300",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "2.5",
    "\"x\"",
    "true",
    "[]",
    "[1.0]",
    "[1.0, 2.0, 3.0, 4.0]",
    "{}",
];

/// `text` with one mistake.
fn mutate(text: &str, rng: &mut Pcg64) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    if lines.is_empty() {
        return String::new();
    }
    let k = rng.random_range(0..lines.len());
    match rng.random_range(0..6) {
        // a value replaced
        0 => {
            if let Some((key, _)) = lines[k].split_once('=') {
                lines[k] = format!("{key}= {}", HOSTILE.choose(rng).unwrap());
            }
        }
        // a number within the line (an inline table's or an array's) replaced
        1 => {
            let numbers: Vec<(usize, usize)> = numbers_in(&lines[k]);
            if let Some(&(start, end)) = numbers.choose(rng) {
                let hostile = HOSTILE.choose(rng).unwrap();
                lines[k].replace_range(start..end, hostile);
            }
        }
        2 => {
            lines.remove(k);
        }
        3 => {
            let line = lines[k].clone();
            lines.insert(k, line);
        }
        // two letters of a key swapped
        4 => {
            let bytes = lines[k].as_bytes();
            let letters: Vec<usize> = (1..bytes.len())
                .take_while(|&i| bytes[i] != b'=')
                .filter(|&i| bytes[i].is_ascii_lowercase() && bytes[i - 1].is_ascii_lowercase())
                .collect();
            if let Some(&i) = letters.choose(rng) {
                let mut b = lines[k].clone().into_bytes();
                b.swap(i - 1, i);
                lines[k] = String::from_utf8(b).unwrap();
            }
        }
        // the file cut short
        _ => lines.truncate(k),
    }
    lines.join("\n")
}

/// The byte ranges of the numbers of `line`.
fn numbers_in(line: &str) -> Vec<(usize, usize)> {
    let bytes = line.as_bytes();
    let mut found = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if starts {
            let begin = if i > 0 && bytes[i - 1] == b'-' {
                i - 1
            } else {
                i
            };
            let mut end = i;
            while end < bytes.len()
                && (bytes[end].is_ascii_alphanumeric() || b".-+".contains(&bytes[end]))
            {
                end += 1;
            }
            found.push((begin, end));
            i = end;
        } else {
            i += 1;
        }
    }
    found
}

/// The presets of one build, made small enough to build in milliseconds: 40 grains, no
/// settling.
fn bases(dim: usize) -> Vec<String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios");
    let mut bases = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        if !text.contains(&format!("dim = {dim}")) {
            continue;
        }
        let small = text
            .replace("count = 20000", "count = 40")
            .replace("count = 2000", "count = 40");
        let unsettled = match small.find("[settle]") {
            Some(at) => {
                let end = small[at..].find("\n\n").map_or(small.len(), |e| at + e);
                format!("{}{}", &small[..at], &small[end..])
            }
            None => small,
        };
        bases.push(unsettled);
    }
    assert!(bases.len() >= 4, "the presets of {dim}D");
    bases
}

macro_rules! fuzz {
    ($name:ident, $talus:ident, $dim:expr) => {
        #[test]
        fn $name() {
            use $talus::scenario::Scenario;
            let file = Path::new("fuzzed.toml");
            let mut rng = Pcg64::seed_from_u64(2026);
            let bases = bases($dim);
            let (mut refused, mut ran) = (0, 0);
            for case in 0..2500 {
                let base = &bases[case % bases.len()];
                // one mistake, sometimes two
                let mut text = mutate(base, &mut rng);
                if rng.random_bool(0.3) {
                    text = mutate(&text, &mut rng);
                }
                let outcome = catch_unwind(AssertUnwindSafe(|| {
                    match Scenario::parse(&text, file).and_then(|s| s.build()) {
                        Err(e) => Err(e.to_string()),
                        Ok(mut app) => {
                            for _ in 0..3 {
                                app.step();
                            }
                            Ok(())
                        }
                    }
                }));
                match outcome {
                    Err(_) => panic!("case {case} panicked on:\n{text}"),
                    Ok(Err(error)) => {
                        assert!(error.starts_with("fuzzed.toml: "), "case {case}: {error}");
                        refused += 1;
                    }
                    Ok(Ok(())) => ran += 1,
                }
            }
            // the mutations must exercise both outcomes
            assert!(refused > 300 && ran > 100, "{refused} refused, {ran} ran");
            eprintln!("{}D: {refused} refused, {ran} ran", $dim);
        }
    };
}

fuzz!(mutated_2d_scenarios_are_run_or_refused, talus2d, 2);
fuzz!(mutated_3d_scenarios_are_run_or_refused, talus3d, 3);

/// Whether `text`, of `dim` dimensions, is refused in-process.
fn refused(text: &str, dim: usize) -> bool {
    let file = Path::new("fuzzed.toml");
    match dim {
        2 => talus2d::scenario::Scenario::parse(text, file)
            .and_then(|s| s.build().map(drop))
            .is_err(),
        _ => talus3d::scenario::Scenario::parse(text, file)
            .and_then(|s| s.build().map(drop))
            .is_err(),
    }
}

#[test]
fn refused_files_exit_with_status_2_naming_the_file_and_leave_no_run_folder() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz-cli");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Pcg64::seed_from_u64(7);
    let bases = [bases(2), bases(3)];
    let mut checked = 0;
    for case in 0..1000 {
        let dim = 2 + case % 2;
        let base = bases[case % 2].choose(&mut rng).unwrap();
        let text = mutate(base, &mut rng);
        // a file made of the other dimension is another scenario, not a refused one
        if !text.contains(&format!("dim = {dim}")) || !refused(&text, dim) {
            continue;
        }
        let file = dir.join(format!("case-{case}.toml"));
        std::fs::write(&file, &text).unwrap();
        let out = dir.join(format!("out-{case}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_talus"))
            .arg("run")
            .arg(&file)
            .args(["--no-render", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let started = Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break status;
            }
            if started.elapsed() > Duration::from_secs(30) {
                child.kill().unwrap();
                panic!("case {case} ran on, refused in-process:\n{text}");
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        let mut stderr = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
        assert_eq!(status.code(), Some(2), "case {case}: {stderr}\n{text}");
        let named = format!("error: {}: ", file.display());
        assert!(
            stderr.lines().any(|l| l.starts_with(&named)),
            "case {case}: {stderr}"
        );
        assert!(!out.exists(), "case {case} left {}", out.display());
        checked += 1;
        if checked == 100 {
            return;
        }
    }
    panic!("only {checked} refused cases in 1000 mutations");
}
