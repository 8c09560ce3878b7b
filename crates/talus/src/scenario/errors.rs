//! The parser's errors mapped to the key's full path and its line, with a "did you mean".

use super::*;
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
