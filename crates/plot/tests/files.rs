//! Every ready-made figure rendered on case-study-shaped data: valid PNG and SVG images of
//! the requested size, text drawn with the embedded font, and a self-contained
//! HTML report.

mod common;

use flextraj_plot::report::{Embed, Report, Table};
use flextraj_plot::{to_png_bytes, to_svg_string, Figure, Panel, Series};

/// Width and height from the IHDR chunk of a PNG, after checking the signature and the chunk
/// layout (IHDR first, 13 bytes, and an IEND chunk at the very end).
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    assert_eq!(be(8), 13, "IHDR length");
    assert_eq!(&bytes[12..16], b"IHDR");
    assert_eq!(bytes[24], 8, "bit depth");
    assert_eq!(&bytes[bytes.len() - 8..bytes.len() - 4], b"IEND");
    (be(16), be(20))
}

/// Decodes a PNG fully (an independent decoder) and returns its RGB bytes.
fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Parses an SVG document as XML; returns the root's width and height attributes and the
/// number of `<text>` elements.
fn svg_facts(svg: &str) -> (String, String, usize) {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(svg);
    let (mut width, mut height, mut texts, mut depth) = (None, None, 0, 0i32);
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) if e.name().as_ref() == b"svg" => {
                for a in e.attributes() {
                    let a = a.unwrap();
                    let v = String::from_utf8(a.value.to_vec()).unwrap();
                    match a.key.as_ref() {
                        b"width" => width = Some(v),
                        b"height" => height = Some(v),
                        _ => {}
                    }
                }
                depth += 1;
            }
            Event::Start(e) => {
                if e.name().as_ref() == b"text" {
                    texts += 1;
                }
                depth += 1;
            }
            Event::End(_) => depth -= 1,
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(depth, 0, "balanced elements");
    (width.expect("width"), height.expect("height"), texts)
}

#[test]
fn every_figure_renders_to_valid_png_and_svg_files_of_its_size() {
    let dir = tempfile::tempdir().unwrap();
    let case = common::CaseStudy::new();
    let figures = case.figures();
    assert_eq!(figures.len(), 8);
    for (stem, figure) in &figures {
        let png_path = dir.path().join(format!("{stem}.png"));
        let svg_path = dir.path().join(format!("{stem}.svg"));
        std::fs::write(&png_path, to_png_bytes(figure).unwrap()).unwrap();
        std::fs::write(&svg_path, to_svg_string(figure).unwrap()).unwrap();

        let bytes = std::fs::read(&png_path).unwrap();
        assert_eq!(png_size(&bytes), (figure.width, figure.height), "{stem}");
        let (w, h, rgb) = decode(&bytes);
        assert_eq!((w, h), (figure.width, figure.height));
        // Something is drawn, but the page stays mostly white background.
        let dark = rgb.chunks(3).filter(|p| p.iter().all(|&c| c < 128)).count();
        let white = rgb
            .chunks(3)
            .filter(|p| p.iter().all(|&c| c == 255))
            .count();
        let pixels = (w * h) as usize;
        assert!(dark > pixels / 500, "{stem}: almost nothing drawn");
        assert!(white > pixels / 2, "{stem}: not mostly background");

        let svg = std::fs::read_to_string(&svg_path).unwrap();
        let (sw, sh, texts) = svg_facts(&svg);
        assert_eq!(sw, figure.width.to_string(), "{stem}");
        assert_eq!(sh, figure.height.to_string(), "{stem}");
        assert!(texts > 10, "{stem}: {texts} text elements");
        assert!(svg.len() < 2_000_000, "{stem}: SVG of {} bytes", svg.len());
    }
}

#[test]
fn figures_show_their_labels_and_limits() {
    let case = common::CaseStudy::new();
    for (stem, figure) in case.figures() {
        let svg = flextraj_plot::to_svg_string(&figure).unwrap();
        for panel in &figure.panels {
            for label in [&panel.x_label, &panel.y_label] {
                let plain: String = label.split(['_', '{', '}']).collect();
                let head: String = plain.chars().take(3).collect();
                assert!(svg.contains(&head), "{stem}: label {label:?} missing");
            }
        }
        if matches!(stem, "motor_torques" | "joint_speeds" | "base_wrench") {
            assert!(svg.contains("limit"), "{stem}: no limit in the legend");
            assert!(figure.panels.iter().all(|p| !p.hlines.is_empty()));
        }
    }
}

#[test]
fn text_is_drawn_with_the_embedded_font() {
    let x: Vec<f64> = (0..50).map(f64::from).collect();
    let panel = Panel::new("").series(Series::line("", x.clone(), x));
    // A title of spaces keeps the layout and draws no glyph.
    let blank = Figure::new("             ", 400, 300).panel(panel.clone());
    let titled = Figure::new("Motor torques", 400, 300).panel(panel);
    let (_, _, a) = decode(&to_png_bytes(&blank).unwrap());
    let (_, _, b) = decode(&to_png_bytes(&titled).unwrap());
    let changed: Vec<usize> = (0..400 * 300)
        .filter(|&i| a[3 * i..3 * i + 3] != b[3 * i..3 * i + 3])
        .collect();
    assert!(
        changed.len() > 150,
        "title not drawn: {} pixels",
        changed.len()
    );
    // All the difference is in the title band, centred.
    let (xs, ys): (Vec<usize>, Vec<usize>) = changed.iter().map(|&i| (i % 400, i / 400)).unzip();
    assert!(ys.iter().all(|&y| y < 40), "ink outside the title band");
    let centre = (xs.iter().min().unwrap() + xs.iter().max().unwrap()) as f64 / 2.0;
    assert!((centre - 200.0).abs() < 3.0, "title centred: {centre}");
    // Anti-aliased glyph edges: intermediate grey levels.
    let greys = changed
        .iter()
        .filter(|&&i| b[3 * i] > 40 && b[3 * i] < 215)
        .count();
    assert!(greys > 20, "glyph edges are anti-aliased");
}

#[test]
fn the_report_is_one_self_contained_file() {
    let case = common::CaseStudy::new();
    let figures = case.figures();
    for embed in [Embed::Svg, Embed::Png] {
        let mut report = Report::new("Plan: built-in case study")
            .embed(embed)
            .section("Scenario")
            .key_values([("base mode", "free"), ("η_{0}", "[0.04, 0.05, 0.02, 0.3]")])
            .section("Results")
            .table(
                Table::new("Times", ["case", "T_{f} [s]", "change"])
                    .row(["initial guess", "27.9", "—"])
                    .row(["optimised", "12.2", "−56 %"]),
            )
            .section("Binding constraints")
            .table(
                Table::new("Binding constraints", ["constraint", "peak", "limit"])
                    .emphasized_row(["τ_{m} left_w0", "50.0 N·m", "50 N·m"]),
            )
            .section("Figures");
        for (stem, figure) in figures.iter().take(3) {
            report = report.figure(figure.clone(), format!("Figure {stem}"));
        }
        let html = report.to_html().unwrap();
        // Embedded PNG payloads are base64, whose alphabet holds '/': check the page around them.
        let mut lower = String::new();
        for (k, part) in html.to_lowercase().split(";base64,").enumerate() {
            if k == 0 {
                lower.push_str(part);
            } else {
                lower.push_str(";base64,");
                lower.push_str(&part[part.find('"').unwrap()..]);
            }
        }
        for banned in [
            "http",
            "//",
            "url(",
            "<script",
            "<link",
            "@import",
            "@font-face",
        ] {
            assert!(
                !lower.contains(banned),
                "{embed:?}: report contains {banned:?}"
            );
        }
        for (i, _) in lower.match_indices("src=") {
            assert!(
                lower[i..].starts_with("src=\"data:image/png;base64,"),
                "{embed:?}"
            );
        }
        for (i, _) in lower.match_indices("href=") {
            assert!(
                lower[i..].starts_with("href=\"#"),
                "{embed:?}: external link"
            );
        }
        assert!(html.contains("τ<sub>m</sub> left_w0"));
        assert!(html.contains("class=\"emph\""));
        match embed {
            Embed::Svg => assert_eq!(html.matches("<svg").count(), 3),
            Embed::Png => assert_eq!(html.matches("<img").count(), 3),
        }
    }
}
