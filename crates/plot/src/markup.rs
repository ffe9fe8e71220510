//! Sub- and superscripts in labels: `q_{d}` sets "d" as a subscript, `10^{-3}` sets "-3" as a
//! superscript. Only the braced forms are markup, so names such as `left_w1` stay as written;
//! an unclosed brace is kept literally.
//!
//! Scripts are set at [`SCRIPT_SCALE`] of the em size, subscripts lowered by [`SUB_SHIFT`] em
//! and superscripts raised by [`SUPER_SHIFT`] em (em of the surrounding text).

/// Size of scripts relative to the surrounding text.
pub(crate) const SCRIPT_SCALE: f64 = 0.7;
/// Subscript baseline drop, em.
pub(crate) const SUB_SHIFT: f64 = 0.2;
/// Superscript baseline rise, em.
pub(crate) const SUPER_SHIFT: f64 = 0.38;

/// The role of a run of text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Script {
    Normal,
    Sub,
    Super,
}

impl Script {
    /// Em size of this run for surrounding text of em size `em`.
    pub fn em(self, em: f64) -> f64 {
        match self {
            Script::Normal => em,
            _ => SCRIPT_SCALE * em,
        }
    }

    /// Downward shift of this run's baseline, pixels, for surrounding text of em size `em`.
    pub fn drop(self, em: f64) -> f64 {
        match self {
            Script::Normal => 0.0,
            Script::Sub => SUB_SHIFT * em,
            Script::Super => -SUPER_SHIFT * em,
        }
    }
}

/// Splits `text` into runs of normal text and scripts.
pub(crate) fn spans(text: &str) -> Vec<(&str, Script)> {
    let mut out = Vec::new();
    let mut rest = text;
    let mut plain_start = 0;
    let mut offset = 0;
    while let Some(i) = rest.find(['_', '^']) {
        let marker = rest.as_bytes()[i];
        let after = &rest[i + 1..];
        let closed = after
            .strip_prefix('{')
            .and_then(|inner| inner.find('}').map(|j| (inner, j)));
        match closed {
            Some((inner, j)) => {
                let start = offset + i;
                if start > plain_start {
                    out.push((&text[plain_start..start], Script::Normal));
                }
                let kind = if marker == b'_' {
                    Script::Sub
                } else {
                    Script::Super
                };
                out.push((&inner[..j], kind));
                let consumed = i + 2 + j + 1;
                offset += consumed;
                plain_start = offset;
                rest = &rest[consumed..];
            }
            None => {
                offset += i + 1;
                rest = &rest[i + 1..];
            }
        }
    }
    if plain_start < text.len() {
        out.push((&text[plain_start..], Script::Normal));
    }
    out
}

/// `text` with its markup replaced by HTML `<sub>`/`<sup>` elements, every run escaped.
pub(crate) fn to_html(text: &str) -> String {
    spans(text)
        .into_iter()
        .map(|(run, kind)| {
            let run = escape_xml(run);
            match kind {
                Script::Normal => run,
                Script::Sub => format!("<sub>{run}</sub>"),
                Script::Super => format!("<sup>{run}</sup>"),
            }
        })
        .collect()
}

/// Escapes the five XML special characters.
pub(crate) fn escape_xml(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn braced_scripts_are_split_out() {
        assert_eq!(
            spans("τ_{m} [N·m]"),
            [
                ("τ", Script::Normal),
                ("m", Script::Sub),
                (" [N·m]", Script::Normal)
            ]
        );
        assert_eq!(
            spans("10^{-3}"),
            [("10", Script::Normal), ("-3", Script::Super)]
        );
        assert_eq!(
            spans("|q − q_{d}|"),
            [
                ("|q − q", Script::Normal),
                ("d", Script::Sub),
                ("|", Script::Normal)
            ]
        );
    }

    #[test]
    fn plain_underscores_and_unclosed_braces_stay_literal() {
        assert_eq!(spans("left_w1"), [("left_w1", Script::Normal)]);
        assert_eq!(spans("a_{b"), [("a_{b", Script::Normal)]);
        assert_eq!(
            spans("x^2_{i}"),
            [("x^2", Script::Normal), ("i", Script::Sub)]
        );
        assert!(spans("").is_empty());
    }

    #[test]
    fn html_uses_sub_and_sup_and_escapes() {
        assert_eq!(to_html("q_{d<1}"), "q<sub>d&lt;1</sub>");
        assert_eq!(to_html("e^{x}&"), "e<sup>x</sup>&amp;");
    }
}
