//! The parser's errors mapped to the key's full path and its line, with a "did you mean".

use super::*;
use crate::math::{COMPONENTS, DIM};
use std::path::Path;

/// The error of a file that is not TOML or does not fit the schema: the key's full path
/// (`grains[0].fill.count`, `gravity[1]`) and line, and for an unknown key or kind the known
/// one it is a typo of, if any.
pub(super) fn parse_error(
    text: &str,
    file: &Path,
    path: &str,
    error: &toml::de::Error,
) -> ScenarioError {
    let line_of = |at: usize| text[..at.min(text.len())].matches('\n').count() + 1;
    let span = error.span();
    let spelt = span.clone().and_then(|s| text.get(s)).unwrap_or("").trim();
    let mut message = error.message().trim_end().to_owned();
    let mut key = if path.is_empty() || path == "." {
        // a syntax error: before the schema, so no path; the span is the key at fault
        spelt.trim_matches(['[', ']', '"']).to_owned()
    } else {
        path.to_owned()
    };
    // within a tagged table ([`tagged`]): its own path comes first in the message
    if let Some((inner, rest)) = message
        .strip_prefix(INNER_AT)
        .and_then(|m| m.split_once("`: "))
    {
        if inner != "." {
            key = format!("{key}.{inner}");
        }
        message = rest.to_owned();
    }
    if let Some(n) = message
        .strip_prefix("invalid length ")
        .and_then(|m| m.strip_suffix(&format!(", expected {COMPONENTS}")))
    {
        message = wrong_components(text, n);
    }
    let key = if key.is_empty() {
        "(document)".to_owned()
    } else {
        key
    };
    if message == "duplicate key" {
        let first = span
            .as_ref()
            .and_then(|s| first_line_of(text, spelt, s.start));
        message = match first {
            Some(first) => format!("duplicate key `{key}`, first set at line {first}"),
            None => format!("duplicate key `{key}`"),
        };
    }
    if let Some(guess) = did_you_mean(&message) {
        message = format!("{message}; did you mean `{guess}`?");
    }
    ScenarioError {
        file: file.to_owned(),
        key: match span {
            Some(span) => format!("{key} (line {})", line_of(span.start)),
            None => key,
        },
        message,
    }
}

/// The message of a vector of `n` components in a build of [`DIM`]: the vectors and the
/// file's `dim` disagree (a `dim` changed alone, or a vector of the other dimension).
fn wrong_components(text: &str, n: &str) -> String {
    let dim = text
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("dim")?.as_integer());
    let rule = format!("a {DIM}D scenario's vectors have {DIM} components");
    match dim {
        Some(d) if d == DIM as i64 => {
            let line = first_line_of(text, "dim", text.len())
                .map_or(String::new(), |l| format!(" (line {l})"));
            format!(
                "has {n} components but dim = {DIM}{line}: the dimension and the vectors \
                 disagree ({rule})"
            )
        }
        _ => format!("has {n} components but this is the {DIM}D build ({rule})"),
    }
}

/// `bytes` read from `file` as text, or the error naming the line and the column of the first
/// byte that is not UTF-8.
pub fn decode(bytes: Vec<u8>, file: &Path) -> Result<String, ScenarioError> {
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let before = &bytes[..at];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |k| k + 1);
        // the text before it on its line is valid UTF-8
        let column = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
        ScenarioError {
            file: file.to_owned(),
            key: format!("(document) (line {line})"),
            message: format!(
                "byte 0x{:02x} at column {column} is not UTF-8: save the file as UTF-8 text",
                bytes[at]
            ),
        }
    })
}

/// The line of the first line before byte `before` that sets `key` (`key = ...`) or opens
/// it as a table (`[key]`).
fn first_line_of(text: &str, key: &str, before: usize) -> Option<usize> {
    let name = key.trim_matches(['[', ']', '"']);
    text[..before.min(text.len())]
        .lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(name)
                .is_some_and(|rest| rest.trim_start().starts_with('='))
                || l.trim_end().trim_matches(['[', ']']) == name
        })
        .map(|k| k + 1)
}

/// For serde's "unknown field `x`, expected one of `a`, `b`" (or "unknown variant"), the
/// expected name within two edits of `x`.
fn did_you_mean(message: &str) -> Option<&str> {
    if !message.starts_with("unknown") {
        return None;
    }
    let mut quoted = message.split('`').skip(1).step_by(2);
    let given = quoted.next()?;
    quoted
        .map(|known| (strsim::levenshtein(given, known), known))
        .filter(|&(d, _)| d <= 2)
        .min()
        .map(|(_, known)| known)
}
