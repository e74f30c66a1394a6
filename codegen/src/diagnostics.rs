//! Located, actionable errors about model files, rendered in the style of rustc: the file, line and column,
//! the offending line with the text underlined, and a hint saying what to do.

use std::fmt;
use std::ops::Range;

/// One mistake in a model file. `span` is a byte range of the file's text, when the mistake has a place.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelError {
    pub message: String,
    pub span: Option<Range<usize>>,
    pub hint: Option<String>,
}

impl ModelError {
    pub fn new(message: impl Into<String>, span: Option<Range<usize>>) -> ModelError {
        ModelError { message: message.into(), span, hint: None }
    }

    pub fn hint(mut self, hint: impl Into<String>) -> ModelError {
        self.hint = Some(hint.into());
        self
    }

    pub fn maybe_hint(mut self, hint: Option<String>) -> ModelError {
        self.hint = hint;
        self
    }
}

/// Every mistake found in one model file, with what is needed to show them.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ModelErrors {
    /// The file's name as the user should read it, e.g. `models/leg.toml`.
    pub file: String,
    pub source: String,
    pub errors: Vec<ModelError>,
}

/// The 1-based line and column of a byte offset, and the text of that line.
pub fn line_col(source: &str, offset: usize) -> (usize, usize, &str) {
    let offset = offset.min(source.len());
    let line_start = source[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line_end = source[offset..].find('\n').map_or(source.len(), |i| offset + i);
    let line = source[..offset].matches('\n').count() + 1;
    let col = source[line_start..offset].chars().count() + 1;
    (line, col, &source[line_start..line_end])
}

impl fmt::Display for ModelErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.errors.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            writeln!(f, "error: {}", e.message)?;
            match &e.span {
                Some(span) => {
                    let (line, col, text) = line_col(&self.source, span.start);
                    let width = line.to_string().len();
                    writeln!(f, "{:width$}--> {}:{}:{}", "", self.file, line, col)?;
                    writeln!(f, "{:width$} |", "")?;
                    writeln!(f, "{line} | {text}")?;
                    let len = self.source[span.start.min(self.source.len())..span.end.min(self.source.len())]
                        .chars()
                        .take_while(|c| *c != '\n')
                        .count()
                        .max(1);
                    writeln!(f, "{:width$} | {}{}", "", " ".repeat(col - 1), "^".repeat(len))?;
                }
                None => writeln!(f, "  --> {}", self.file)?,
            }
            if let Some(h) = &e.hint {
                writeln!(f, "  = hint: {h}")?;
            }
        }
        Ok(())
    }
}

impl std::error::Error for ModelErrors {}

/// The declared name closest to `name` by edit distance, if it is close enough to be a likely typo.
/// At equal distance, the candidate whose differing characters are closest wins, so `q5` suggests `q4`.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<((usize, u32), &str)> = None;
    for c in candidates {
        let d = (edit_distance(name, c), char_gap(name, c));
        if d.0 <= (name.len().max(c.len()) / 3).max(1) && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// How far apart the characters of two names are where they differ, position by position.
fn char_gap(a: &str, b: &str) -> u32 {
    a.chars().zip(b.chars()).map(|(x, y)| (x as u32).abs_diff(y as u32)).sum::<u32>()
        + (a.chars().count().abs_diff(b.chars().count()) as u32) * 128
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            cur.push((prev[j] + cost).min(prev[j + 1] + 1).min(cur[j] + 1));
        }
        prev = cur;
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn renders_file_line_column_and_underline() {
        let errors = ModelErrors {
            file: "models/x.toml".into(),
            source: "a = 1\nmass = \"m5\"\n".into(),
            errors: vec![ModelError::new("unknown symbol `m5`", Some(14..16)).hint("did you mean `m4`?")],
        };
        let text = errors.to_string();
        assert!(text.contains("--> models/x.toml:2:9"), "{text}");
        assert!(text.contains("2 | mass = \"m5\""), "{text}");
        assert!(text.contains("  |         ^^"), "{text}");
        assert!(text.contains("= hint: did you mean `m4`?"), "{text}");
    }

    #[test]
    fn nearest_name_suggests_typos_only() {
        assert_eq!(nearest("q5", ["q1", "q4"]), Some("q4"));
        assert_eq!(nearest("i4xx", ["i4x", "i4y"]), Some("i4x"));
        assert_eq!(nearest("zeta", ["q1", "m4"]), None);
    }
}
