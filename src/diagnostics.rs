//! Where a config file is wrong: file:line:column and the key, for sweeps,
//! panels and measurements files alike ([`Error::Config`]).

use crate::error::Error;

/// A place in a config file (1-based line and column), for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column (in characters), from 1.
    pub column: usize,
}

/// The location of byte `offset` of `text`.
pub fn location(text: &str, offset: usize) -> Location {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Location { line, column }
}

/// A config error of the file `source` (its text `text`) at `offset`, about `key`.
pub fn error_at(source: &str, text: &str, offset: usize, key: &str, msg: String) -> Error {
    error_at_location(source, location(text, offset), key, msg)
}

/// A config error of the file `source` at a known location, about `key`.
pub fn error_at_location(source: &str, at: Location, key: &str, msg: String) -> Error {
    Error::Config {
        location: format!("{source}:{}:{}", at.line, at.column),
        key: key.into(),
        message: msg,
    }
}

/// A config error from toml's parser or serde, at its span and about its key:
/// the field an "unknown field" or "missing field" message names, else the key
/// of the line the span points into.
pub fn toml_error(e: &toml::de::Error, source: &str, text: &str) -> Error {
    let offset = e.span().map_or(0, |s| s.start);
    let m = e.message().trim();
    let key = if m.starts_with("unknown field `") || m.starts_with("missing field `") {
        m.split('`').nth(1).unwrap_or("").to_string()
    } else {
        let start = text[..offset.min(text.len())]
            .rfind('\n')
            .map_or(0, |i| i + 1);
        let line = text[start..].lines().next().unwrap_or("");
        match line.split_once('=') {
            Some((k, _)) => k.trim().trim_start_matches('[').to_string(),
            None => line
                .trim()
                .trim_matches(|c| c == '[' || c == ']')
                .to_string(),
        }
    };
    error_at(source, text, offset, &key, m.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_location_example() {
        assert_eq!(
            location("a = 1\nbc = 2\n", 8),
            Location { line: 2, column: 3 }
        );
    }

    #[test]
    fn the_toml_error_example() {
        let text = "task = \"threshold\"\n[sweep]\ndelta = [0.0,\n";
        let e = toml::from_str::<toml::Table>(text).unwrap_err();
        let e = toml_error(&e, "s.toml", text);
        assert!(e.to_string().starts_with("s.toml:"), "{e}");
    }
}
