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
    /// A bug of the generator met while deriving or emitting the model, not a mistake in the model file: the
    /// caller reports it as an internal error that names the model, not as something to fix in the file.
    pub internal: bool,
}

impl ModelError {
    pub fn new(message: impl Into<String>, span: Option<Range<usize>>) -> ModelError {
        ModelError { message: message.into(), span, hint: None, internal: false }
    }

    /// A bug of the generator (the field `internal`), with no place in the model file.
    pub fn internal(message: impl Into<String>) -> ModelError {
        ModelError { message: message.into(), span: None, hint: None, internal: true }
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

/// How many characters of a source line an error shows at most, as rustc does for long lines.
pub const WINDOW: usize = 100;

/// The part of `line` to show for a span of `len` characters starting at character `col` (0-based): the text,
/// with `...` where it is cut, the number of characters before the span in that text and the number of carets.
/// A line of at most [`WINDOW`] characters is shown whole; a longer one is cut to a window of that many
/// characters around the span, or starting at the span when the span is longer than the window. Columns are
/// counted in characters, and the cuts fall on character boundaries.
pub fn window(line: &str, col: usize, len: usize) -> (String, usize, usize) {
    let chars: Vec<char> = line.chars().collect();
    let n = chars.len();
    let col = col.min(n);
    if n <= WINDOW {
        return (line.to_string(), col, len.min(n.saturating_sub(col)).max(1));
    }
    let from = if len >= WINDOW { col } else { col.saturating_sub((WINDOW - len) / 2).min(n - WINDOW) };
    let to = (from + WINDOW).min(n);
    let mut shown = String::new();
    if from > 0 {
        shown.push_str("...");
    }
    shown.extend(&chars[from..to]);
    if to < n {
        shown.push_str("...");
    }
    let indent = col - from + if from > 0 { 3 } else { 0 };
    (shown, indent, len.min(to.saturating_sub(col)).max(1))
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
                    let start = span.start.min(self.source.len());
                    let end = span.end.clamp(start, self.source.len());
                    let len = self.source.get(start..end).unwrap_or("").chars().take_while(|c| *c != '\n').count();
                    let (shown, indent, carets) = window(text, col - 1, len.max(1));
                    writeln!(f, "{line} | {shown}")?;
                    writeln!(f, "{:width$} | {}{}", "", " ".repeat(indent), "^".repeat(carets))?;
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

    /// The caret line of a rendered error, and the shown source line above it.
    fn shown_and_carets(text: &str) -> (String, String) {
        let lines: Vec<&str> = text.lines().collect();
        let i = lines.iter().position(|l| l.contains('^')).expect("a caret line");
        let strip = |l: &str| l.split_once(" | ").map(|(_, r)| r.to_string()).unwrap_or_default();
        (strip(lines[i - 1]), strip(lines[i]))
    }

    #[test]
    fn a_long_line_is_cut_around_a_span_near_its_end() {
        let line = format!("position = \"{}m5\"", "a".repeat(1_080));
        let at = line.find("m5").unwrap_or_default();
        let errors = ModelErrors {
            file: "models/x.toml".into(),
            source: format!("[x]\n{line}\n"),
            errors: vec![ModelError::new("unknown symbol `m5`", Some(4 + at..4 + at + 2))],
        };
        let text = errors.to_string();
        assert!(line.chars().count() > 1_000);
        assert!(text.contains(&format!("--> models/x.toml:2:{}", at + 1)), "{text}");
        let (shown, carets) = shown_and_carets(&text);
        assert!(shown.starts_with("...") && !shown.ends_with("..."), "{shown}");
        assert!(shown.chars().count() <= WINDOW + 3, "{shown}");
        let caret = carets.find('^').unwrap_or_default();
        assert_eq!(carets.trim_start(), "^^", "{text}");
        assert_eq!(shown.get(caret..caret + 2), Some("m5"), "{text}");
    }

    #[test]
    fn a_long_line_is_cut_after_a_span_at_its_start() {
        let line = format!("m5 = \"{}\"", "b".repeat(1_100));
        let errors = ModelErrors {
            file: "models/x.toml".into(),
            source: line.clone(),
            errors: vec![ModelError::new("unknown key `m5`", Some(0..2))],
        };
        let (shown, carets) = shown_and_carets(&errors.to_string());
        assert!(!shown.starts_with("...") && shown.ends_with("..."), "{shown}");
        assert_eq!(shown.chars().count(), WINDOW + 3);
        assert_eq!(carets, "^^");
    }

    #[test]
    fn a_span_longer_than_the_window_is_shown_from_its_start() {
        let (shown, indent, carets) = window(&format!("{}{}", "x".repeat(500), "y".repeat(400)), 500, 400);
        assert!(shown.starts_with("...y") && shown.ends_with("y..."), "{shown}");
        assert_eq!((indent, carets), (3, WINDOW));
    }

    #[test]
    fn a_long_non_ascii_line_is_cut_on_character_boundaries() {
        // Three-byte characters before and after the span: byte offsets and columns differ.
        let line = format!("angle = \"{}θ1{}\"", "λ".repeat(600), "ω".repeat(600));
        let at = line.find("θ1").unwrap_or_default();
        let errors = ModelErrors {
            file: "models/x.toml".into(),
            source: line.clone(),
            errors: vec![ModelError::new("unknown symbol `θ1`", Some(at..at + "θ1".len()))],
        };
        let text = errors.to_string();
        assert!(text.contains(&format!("--> models/x.toml:1:{}", line[..at].chars().count() + 1)), "{text}");
        let (shown, carets) = shown_and_carets(&text);
        assert!(shown.starts_with("...λ") && shown.ends_with("ω..."), "{shown}");
        let caret = carets.chars().take_while(|c| *c == ' ').count();
        assert_eq!(carets.trim_start(), "^^", "{text}");
        let under: String = shown.chars().skip(caret).take(2).collect();
        assert_eq!(under, "θ1", "{text}");
    }

    #[test]
    fn a_short_line_is_shown_whole() {
        assert_eq!(window("mass = \"m5\"", 8, 2), ("mass = \"m5\"".to_string(), 8, 2));
    }

    #[test]
    fn nearest_name_suggests_typos_only() {
        assert_eq!(nearest("q5", ["q1", "q4"]), Some("q4"));
        assert_eq!(nearest("i4xx", ["i4x", "i4y"]), Some("i4x"));
        assert_eq!(nearest("zeta", ["q1", "m4"]), None);
    }
}
