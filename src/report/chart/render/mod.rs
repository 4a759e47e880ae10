//! Drawing a [`Figure`] with plotters, as PNG or SVG by the file's extension. The font is
//! DejaVu Sans, built into the program: no system font is needed.

mod layers;
mod panel;
mod scale;

use super::figure::Figure;
use anyhow::{Context, bail};
use panel::draw_panel;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;

const FONT: &str = "sans-serif";
/// Okabe–Ito colours: distinct for colour-blind readers and in grey print.
const COLORS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(150, 120, 20),
];

pub fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// `v` pixels of a 1000-pixel-wide column at the figure's `scale`.
fn px(scale: f64, v: f64) -> i32 {
    (v * scale).round() as i32
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| ())
            .expect("the bundled DejaVu Sans is a valid font");
    });
}

/// Writes the figure to `path`: `.png` or `.svg`.
pub fn save(fig: &Figure, path: &Path) -> anyhow::Result<()> {
    register_font();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => {
            let root = BitMapBackend::new(path, fig.size).into_drawing_area();
            draw(fig, &root)?;
            root.present()
                .with_context(|| format!("writing {}", path.display()))?;
        }
        Some("svg") => {
            let root = SVGBackend::new(path, fig.size).into_drawing_area();
            draw(fig, &root)?;
            root.present()
                .with_context(|| format!("writing {}", path.display()))?;
        }
        _ => bail!(
            "{}: the output's extension chooses the format: use .png or .svg",
            path.display()
        ),
    }
    Ok(())
}

/// The figure as an SVG document (for a web page).
pub fn svg(fig: &Figure) -> anyhow::Result<String> {
    register_font();
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, fig.size).into_drawing_area();
        draw(fig, &root)?;
        root.present()?;
    }
    Ok(out)
}

fn draw<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE)?;
    let (w, h) = fig.size;
    // Fonts and strokes scale with one column's width.
    let scale = f64::from(w) / (1000.0 * fig.columns.max(1) as f64);
    let px = |v: f64| px(scale, v);
    let root = root.titled(&fig.title, (FONT, px(30.0)))?;
    // DejaVu Sans averages about 0.5 em per character at the footer's size.
    let per_line = ((f64::from(w) - 24.0 * scale) / (0.56 * 19.0 * 0.81 * scale)) as usize;
    let lines: Vec<String> = fig.footer.iter().flat_map(|l| wrap(l, per_line)).collect();
    let footer_h = px(26.0) * lines.len() as i32 + px(8.0);
    let body_h = (h as i32 - px(40.0) - footer_h).max(50);
    let (body, footer) = root.split_vertically(body_h);
    for (i, line) in lines.iter().enumerate() {
        footer.draw_text(
            line,
            &(FONT, px(19.0)).into_text_style(&footer),
            (px(12.0), px(2.0) + i as i32 * px(26.0)),
        )?;
    }
    let columns = fig.columns.max(1);
    let areas = body.split_evenly((fig.panels.len().div_ceil(columns).max(1), columns));
    for (panel, area) in fig.panels.iter().zip(&areas) {
        draw_panel(panel, area, scale)?;
    }
    Ok(())
}

/// Splits a line at spaces into lines of at most `width` characters.
fn wrap(line: &str, width: usize) -> Vec<String> {
    let mut out = vec![String::new()];
    for word in line.split(' ') {
        let last = out.last_mut().expect("one line");
        if !last.is_empty() && last.chars().count() + 1 + word.chars().count() > width.max(20) {
            out.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn footers_wrap_at_spaces() {
        let lines = wrap("aaaa bbbb cccc dddd eeee ffff gggg hhhh iiii jjjj", 20);
        assert!(lines.iter().all(|l| l.chars().count() <= 20), "{lines:?}");
        assert_eq!(
            lines.join(" "),
            "aaaa bbbb cccc dddd eeee ffff gggg hhhh iiii jjjj"
        );
        assert_eq!(wrap("short", 80), ["short"]);
    }
}
