//! The report as plain text (the default, for a terminal) or Markdown (for pasting into a review): one list of
//! blocks, two renderings. Expressions are code spans in Markdown and plain text otherwise.

/// A piece of a line: prose or an expression.
#[derive(Clone, Debug)]
pub enum Seg {
    Text(String),
    Code(String),
}

/// A block of the report.
#[derive(Clone, Debug)]
pub enum Block {
    /// A section heading.
    Heading(String),
    /// A line at an indentation level (0: a top-level line; 1: under the line before).
    Line(usize, Vec<Seg>),
    /// A table: header, then rows; the columns after the first `left` are right-aligned in plain text.
    Table { header: Vec<String>, rows: Vec<Vec<String>>, left: usize },
    /// An empty line in plain text (nothing in Markdown, where headings and lists separate themselves).
    Gap,
}

/// The output format of the report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    #[default]
    Plain,
    Markdown,
}

pub fn text(s: impl Into<String>) -> Seg {
    Seg::Text(s.into())
}

pub fn code(s: impl Into<String>) -> Seg {
    Seg::Code(s.into())
}

/// Renders the blocks.
pub fn render(title: &[Seg], blocks: &[Block], format: Format) -> String {
    let mut o = String::new();
    let join = |segs: &[Seg], md: bool| -> String {
        segs.iter()
            .map(|s| match s {
                Seg::Text(t) => t.clone(),
                Seg::Code(c) if md && !c.is_empty() => format!("`{c}`"),
                Seg::Code(c) => c.clone(),
            })
            .collect()
    };
    match format {
        Format::Plain => {
            o.push_str(&join(title, false));
            o.push_str("\n\n");
            for b in blocks {
                match b {
                    Block::Heading(h) => {
                        o.push_str(h);
                        o.push('\n');
                    }
                    Block::Line(level, segs) => {
                        o.push_str(&"  ".repeat(*level));
                        o.push_str(&join(segs, false));
                        o.push('\n');
                    }
                    Block::Table { header, rows, left } => {
                        let columns = header.len();
                        let width: Vec<usize> = (0..columns)
                            .map(|c| {
                                rows.iter()
                                    .map(|r| r.get(c).map_or(0, |x| x.chars().count()))
                                    .chain([header[c].chars().count()])
                                    .max()
                                    .unwrap_or(0)
                            })
                            .collect();
                        for r in std::iter::once(header).chain(rows) {
                            let cells: Vec<String> = (0..columns)
                                .map(|c| {
                                    let x = r.get(c).cloned().unwrap_or_default();
                                    let pad = " ".repeat(width[c] - x.chars().count());
                                    if c < *left {
                                        format!("{x}{pad}")
                                    } else {
                                        format!("{pad}{x}")
                                    }
                                })
                                .collect();
                            o.push_str("  ");
                            o.push_str(cells.join("  ").trim_end());
                            o.push('\n');
                        }
                    }
                    Block::Gap if !o.ends_with("\n\n") => o.push('\n'),
                    Block::Gap => {}
                }
            }
        }
        Format::Markdown => {
            o.push_str("## ");
            o.push_str(&join(title, true));
            o.push_str("\n\n");
            let mut in_list = false;
            // A list starts at the level of its first line, so that it is never indented under a heading.
            let mut base: Option<usize> = None;
            for b in blocks {
                match b {
                    Block::Heading(h) => {
                        base = None;
                        if in_list {
                            o.push('\n');
                            in_list = false;
                        }
                        o.push_str("### ");
                        o.push_str(h.trim_end_matches(':'));
                        o.push_str("\n\n");
                    }
                    Block::Line(level, segs) => {
                        let base = *base.get_or_insert(*level);
                        o.push_str(&"  ".repeat(level.saturating_sub(base)));
                        o.push_str("- ");
                        o.push_str(&join(segs, true));
                        o.push('\n');
                        in_list = true;
                    }
                    Block::Table { header, rows, left } => {
                        base = None;
                        if in_list {
                            o.push('\n');
                            in_list = false;
                        }
                        o.push_str(&format!("| {} |\n", header.join(" | ")));
                        let rule: Vec<&str> =
                            (0..header.len()).map(|c| if c < *left { "---" } else { "---:" }).collect();
                        o.push_str(&format!("|{}|\n", rule.join("|")));
                        for r in rows {
                            o.push_str(&format!("| {} |\n", r.join(" | ")));
                        }
                        o.push('\n');
                    }
                    Block::Gap => {}
                }
            }
            if in_list {
                o.push('\n');
            }
        }
    }
    // One trailing newline in either format.
    while o.ends_with("\n\n") {
        o.pop();
    }
    o
}
