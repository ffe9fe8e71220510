//! A self-contained HTML report: one file holding its style and its figures, referring to no
//! other resource (no network, no fonts, no scripts, no image files).
//!
//! A report is a title followed by blocks in order: section headings (listed in a table of
//! contents), paragraphs, key/value tables (the scenario), tables (results, binding
//! constraints; rows may be emphasised) and figures. Figures are embedded as inline SVG (the
//! default: sharp at any zoom, text searchable) or as base64 PNG `data:` images. All text is
//! HTML-escaped; `x_{i}` and `x^{2}` in it become sub- and superscripts.
//!
//! ```
//! use flextraj_plot::report::{Report, Table};
//! let html = Report::new("Plan: case study")
//!     .section("Scenario")
//!     .key_values([("base", "free-floating"), ("T_f", "12.2 s")])
//!     .section("Binding constraints")
//!     .table(
//!         Table::new("Binding constraints", ["constraint", "peak", "limit"])
//!             .emphasized_row(["τ_m left_w0", "50.0 N·m", "50 N·m"]),
//!     )
//!     .to_html()?;
//! assert!(html.starts_with("<!DOCTYPE html>"));
//! # Ok::<(), flextraj_plot::Error>(())
//! ```

use std::fmt::Write;

use crate::error::Error;
use crate::figure::Figure;
use crate::font::FONT_FAMILY;
use crate::markup::escape_xml;
use crate::render::{to_png_bytes, to_svg_string};

/// How figures are embedded in the page.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Embed {
    /// Inline `<svg>` elements.
    #[default]
    Svg,
    /// `<img>` elements with base64 PNG `data:` URLs.
    Png,
}

/// A table with a caption, a header row and body rows of text cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    caption: String,
    headers: Vec<String>,
    rows: Vec<(Vec<String>, bool)>,
}

impl Table {
    /// An empty table with a caption and column headers.
    pub fn new<S: Into<String>>(
        caption: impl Into<String>,
        headers: impl IntoIterator<Item = S>,
    ) -> Self {
        Self {
            caption: caption.into(),
            headers: headers.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Appends a row (one cell per column; checked when the report is written).
    pub fn row<S: Into<String>>(mut self, cells: impl IntoIterator<Item = S>) -> Self {
        self.rows
            .push((cells.into_iter().map(Into::into).collect(), false));
        self
    }

    /// Appends an emphasised row, e.g. a binding constraint.
    pub fn emphasized_row<S: Into<String>>(mut self, cells: impl IntoIterator<Item = S>) -> Self {
        self.rows
            .push((cells.into_iter().map(Into::into).collect(), true));
        self
    }

    fn name(&self) -> String {
        if self.caption.is_empty() {
            self.headers.first().cloned().unwrap_or_default()
        } else {
            self.caption.clone()
        }
    }

    fn check(&self) -> Result<(), Error> {
        for (i, (cells, _)) in self.rows.iter().enumerate() {
            if cells.len() != self.headers.len() {
                return Err(Error::TableShape {
                    table: self.name(),
                    row: i,
                    got: cells.len(),
                    expected: self.headers.len(),
                });
            }
        }
        Ok(())
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Block {
    Section(String),
    Text(String),
    KeyValues(Vec<(String, String)>),
    Table(Table),
    Figure(Box<Figure>, String),
}

/// An HTML report under construction; see the module docs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    title: String,
    embed: Embed,
    blocks: Vec<Block>,
}

/// Escapes text for HTML content and attribute values.
pub fn escape_html(text: &str) -> String {
    escape_xml(text)
}

/// Escaped text with its sub- and superscript markup ([`crate::figure`] docs) as HTML.
fn rich(text: &str) -> String {
    crate::markup::to_html(text)
}

/// True if a cell reads as a number, possibly followed by a unit (right-aligned).
fn numeric(cell: &str) -> bool {
    cell.split_whitespace()
        .next()
        .map(|w| {
            w.replace('\u{2212}', "-")
                .trim_end_matches('%')
                .parse::<f64>()
                .is_ok()
        })
        .unwrap_or(false)
}

/// Base64 (RFC 4648, with padding) of `bytes`.
fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// An SVG document made fit to sit inside HTML: the namespace declaration (implied in HTML)
/// is dropped, so that the page names no address at all.
fn inline_svg(svg: &str) -> String {
    svg.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1)
}

const STYLE: &str = "\
body { margin: 0 auto; max-width: 1440px; padding: 0 24px 48px; color: #222; \
background: #fff; font-family: FONTS; font-size: 15px; line-height: 1.45; }
h1 { font-size: 26px; font-weight: normal; margin: 28px 0 8px; }
h2 { font-size: 20px; font-weight: normal; margin: 32px 0 10px; padding-bottom: 4px; \
border-bottom: 1px solid #ddd; }
nav ol { margin: 8px 0 0; padding-left: 22px; color: #555; }
nav a { color: #0b5394; text-decoration: none; }
table { border-collapse: collapse; margin: 10px 0 18px; }
caption { text-align: left; color: #555; padding-bottom: 4px; }
th, td { padding: 4px 14px 4px 8px; border-bottom: 1px solid #e4e4e4; text-align: left; \
vertical-align: top; }
th { border-bottom: 2px solid #bbb; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
table.kv th { border-bottom: 1px solid #e4e4e4; font-weight: normal; color: #555; }
tr.emph td { background: #fbeaea; font-weight: 600; }
figure { margin: 18px 0 28px; }
figure svg, figure img { max-width: 100%; height: auto; display: block; \
border: 1px solid #eee; }
figcaption { color: #555; margin-top: 6px; }
";

impl Report {
    /// An empty report with a title (the page title and its `<h1>`).
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Self::default()
        }
    }

    /// Chooses how figures are embedded (inline SVG by default).
    pub fn embed(mut self, embed: Embed) -> Self {
        self.embed = embed;
        self
    }

    /// Starts a section with a heading (listed in the table of contents).
    pub fn section(mut self, title: impl Into<String>) -> Self {
        self.blocks.push(Block::Section(title.into()));
        self
    }

    /// Adds a paragraph of plain text.
    pub fn text(mut self, paragraph: impl Into<String>) -> Self {
        self.blocks.push(Block::Text(paragraph.into()));
        self
    }

    /// Adds a two-column table of names and values (e.g. the scenario).
    pub fn key_values<K: Into<String>, V: Into<String>>(
        mut self,
        pairs: impl IntoIterator<Item = (K, V)>,
    ) -> Self {
        let pairs = pairs
            .into_iter()
            .map(|(k, v)| (k.into(), v.into()))
            .collect();
        self.blocks.push(Block::KeyValues(pairs));
        self
    }

    /// Adds a table.
    pub fn table(mut self, table: Table) -> Self {
        self.blocks.push(Block::Table(table));
        self
    }

    /// Adds a figure with a caption; it is rendered when the page is built.
    pub fn figure(mut self, figure: Figure, caption: impl Into<String>) -> Self {
        self.blocks
            .push(Block::Figure(Box::new(figure), caption.into()));
        self
    }

    /// Builds the page. Fails if a table row has the wrong number of cells or a figure does
    /// not render.
    pub fn to_html(&self) -> Result<String, Error> {
        let mut html = String::with_capacity(256 * 1024);
        let title = escape_html(&self.title);
        // Writing to a String cannot fail.
        let _ = write!(
            html,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{title}</title>\n<style>\n{}</style>\n</head>\n<body>\n<h1>{title}</h1>\n",
            STYLE.replace("FONTS", FONT_FAMILY)
        );
        let sections: Vec<&String> = self
            .blocks
            .iter()
            .filter_map(|b| match b {
                Block::Section(s) => Some(s),
                _ => None,
            })
            .collect();
        if sections.len() > 1 {
            html.push_str("<nav><ol>\n");
            for (i, s) in sections.iter().enumerate() {
                let _ = writeln!(
                    html,
                    "<li><a href=\"#section-{}\">{}</a></li>",
                    i + 1,
                    rich(s)
                );
            }
            html.push_str("</ol></nav>\n");
        }
        let mut section = 0;
        for block in &self.blocks {
            match block {
                Block::Section(s) => {
                    section += 1;
                    let _ = writeln!(html, "<h2 id=\"section-{section}\">{}</h2>", rich(s));
                }
                Block::Text(t) => {
                    let _ = writeln!(html, "<p>{}</p>", rich(t));
                }
                Block::KeyValues(pairs) => {
                    html.push_str("<table class=\"kv\">\n");
                    for (k, v) in pairs {
                        let class = if numeric(v) { " class=\"num\"" } else { "" };
                        let _ = writeln!(
                            html,
                            "<tr><th scope=\"row\">{}</th><td{class}>{}</td></tr>",
                            rich(k),
                            rich(v)
                        );
                    }
                    html.push_str("</table>\n");
                }
                Block::Table(t) => write_table(&mut html, t)?,
                Block::Figure(figure, caption) => {
                    html.push_str("<figure>\n");
                    match self.embed {
                        Embed::Svg => html.push_str(&inline_svg(&to_svg_string(figure)?)),
                        Embed::Png => {
                            let _ = writeln!(
                                html,
                                "<img width=\"{}\" height=\"{}\" alt=\"{}\" \
                                 src=\"data:image/png;base64,{}\">",
                                figure.width,
                                figure.height,
                                escape_html(&figure.title),
                                base64(&to_png_bytes(figure)?)
                            );
                        }
                    }
                    if !caption.is_empty() {
                        let _ = writeln!(html, "<figcaption>{}</figcaption>", rich(caption));
                    }
                    html.push_str("</figure>\n");
                }
            }
        }
        html.push_str("</body>\n</html>\n");
        Ok(html)
    }
}

fn write_table(html: &mut String, t: &Table) -> Result<(), Error> {
    t.check()?;
    html.push_str("<table>\n");
    if !t.caption.is_empty() {
        let _ = writeln!(html, "<caption>{}</caption>", rich(&t.caption));
    }
    html.push_str("<thead><tr>");
    for h in &t.headers {
        let _ = write!(html, "<th scope=\"col\">{}</th>", rich(h));
    }
    html.push_str("</tr></thead>\n<tbody>\n");
    for (cells, emphasis) in &t.rows {
        html.push_str(if *emphasis {
            "<tr class=\"emph\">"
        } else {
            "<tr>"
        });
        for c in cells {
            let class = if numeric(c) { " class=\"num\"" } else { "" };
            let _ = write!(html, "<td{class}>{}</td>", rich(c));
        }
        html.push_str("</tr>\n");
    }
    html.push_str("</tbody>\n</table>\n");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_rfc_4648_vectors() {
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (plain, encoded) in cases {
            assert_eq!(base64(plain.as_bytes()), encoded);
        }
    }

    #[test]
    fn text_is_escaped_everywhere() {
        let html = Report::new("<b>&</b>")
            .section("a \"quoted\" section")
            .text("x < y & y > z")
            .key_values([("<k>", "<v>")])
            .table(Table::new("<t>", ["<h>"]).row(["<c>"]))
            .to_html()
            .unwrap();
        for raw in ["<b>", "<k>", "<v>", "<t>", "<h>", "<c>", "x < y"] {
            assert!(!html.contains(raw), "unescaped {raw}");
        }
        assert!(html.contains("&lt;b&gt;&amp;&lt;/b&gt;"));
        assert!(html.contains("a &quot;quoted&quot; section"));
    }

    #[test]
    fn ragged_tables_are_refused_with_their_caption() {
        let err = Report::new("r")
            .table(Table::new("results", ["a", "b"]).row(["1"]))
            .to_html()
            .unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("'results'") && msg.contains("1 cells"),
            "{msg}"
        );
    }

    #[test]
    fn numbers_are_right_aligned_and_rows_emphasised() {
        let html = Report::new("r")
            .table(
                Table::new("c", ["name", "value"])
                    .row(["T_f", "27.9 s"])
                    .emphasized_row(["τ_m", "\u{2212}50 N·m"]),
            )
            .to_html()
            .unwrap();
        assert!(html.contains("<td>T_f</td><td class=\"num\">27.9 s</td>"));
        assert!(html.contains("<tr class=\"emph\"><td>τ_m</td><td class=\"num\">"));
    }

    #[test]
    fn markup_becomes_sub_and_sup() {
        let html = Report::new("r")
            .key_values([("τ_{max}", "10^{3} N·m")])
            .to_html()
            .unwrap();
        assert!(html.contains("τ<sub>max</sub>") && html.contains("10<sup>3</sup> N·m"));
    }

    #[test]
    fn contents_list_the_sections() {
        let html = Report::new("r")
            .section("One")
            .section("Two")
            .to_html()
            .unwrap();
        assert!(html.contains("<a href=\"#section-2\">Two</a>"));
        assert!(html.contains("<h2 id=\"section-1\">One</h2>"));
    }
}
