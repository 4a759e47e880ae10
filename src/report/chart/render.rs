//! Drawing a [`Figure`] with plotters, as PNG or SVG by the file's extension. The font is
//! DejaVu Sans, built into the program: no system font is needed.

use super::figure::{Axis, Figure, Layer, Panel, Secondary};
use anyhow::{Context, bail};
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
    let px = |v: f64| (v * scale).round() as i32;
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

/// Data to plot coordinates: log10 on a logarithmic axis (non-positive values dropped).
fn t(axis: &Axis, v: f64) -> Option<f64> {
    match axis.log {
        true if v > 0.0 => Some(v.log10()),
        true => None,
        false => v.is_finite().then_some(v),
    }
}

/// The extent of `values`, padded; `room_top`/`room_bottom`: extra fractions of the span
/// kept free for a legend.
fn range(values: impl Iterator<Item = f64>, room_top: f64, room_bottom: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.08 * (hi - lo)
    } else {
        0.5f64.max(lo.abs() * 0.05)
    };
    let span = (hi - lo).max(pad);
    (lo - pad - room_bottom * span, hi + pad + room_top * span)
}

/// A tick label: plain numbers, powers of ten on a log axis.
fn tick(v: f64, log: bool) -> String {
    if log && (v - v.round()).abs() > 1e-9 {
        // Between decades: three significant figures (two made neighbouring ticks of a
        // narrow range read the same).
        let x = 10f64.powf(v);
        let digits = (2 - x.log10().floor() as i32).max(0) as usize;
        return format!("{x:.digits$}");
    }
    let v = if log { 10f64.powf(v) } else { v };
    let a = v.abs();
    if a == 0.0 || (1e-3..1e5).contains(&a) {
        let s = format!("{:.3}", v);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" { "0".into() } else { s.to_string() }
    } else {
        let e = a.log10().floor();
        let m = v / 10f64.powf(e);
        if (m.abs() - 1.0).abs() < 1e-6 {
            format!("{}1e{e}", if m < 0.0 { "-" } else { "" })
        } else {
            format!("{m:.1}e{e}")
        }
    }
}

/// The secondary axis' range (in its plot coordinates) and its layers moved onto the
/// primary axis, where they are drawn: the right-hand ticks read them back.
fn secondary_layers(
    sec: &Secondary,
    primary: &Axis,
    (y0, y1): (f64, f64),
    (top, bottom): (f64, f64),
) -> (f64, f64, Vec<Layer>) {
    let (s0, s1) = range(
        sec.layers
            .iter()
            .flat_map(|l| l.extent())
            .filter_map(|(_, y)| t(&sec.y, y)),
        top,
        bottom,
    );
    let to_primary = |v: f64| {
        let Some(ts) = t(&sec.y, v) else {
            return f64::NAN;
        };
        let yp = y0 + (ts - s0) / (s1 - s0) * (y1 - y0);
        if primary.log { 10f64.powf(yp) } else { yp }
    };
    let mapped = sec.layers.iter().map(|l| l.map_y(to_primary)).collect();
    (s0, s1, mapped)
}

fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    scale: f64,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let px = |v: f64| (v * scale).round() as i32;
    let extents: Vec<(Option<f64>, f64)> = panel.layers.iter().flat_map(|l| l.extent()).collect();
    let second: &[Layer] = panel.secondary.as_ref().map_or(&[], |s| &s.layers);
    let second_x: Vec<f64> = second
        .iter()
        .flat_map(|l| l.extent())
        .filter_map(|e| e.0)
        .collect();
    let (x0, x1) = range(
        extents
            .iter()
            .filter_map(|e| e.0)
            .chain(second_x)
            .chain(panel.x.range.into_iter().flat_map(|(a, b)| [a, b]))
            .filter_map(|x| t(&panel.x, x)),
        0.0,
        0.0,
    );
    let entries = panel
        .layers
        .iter()
        .chain(second)
        .filter(|l| l.name().is_some())
        .count() as f64;
    let room = (0.075 * entries).min(0.9);
    let (top, bottom) = if panel.legend_low {
        (0.0, room)
    } else {
        (room, 0.0)
    };
    let (y0, y1) = range(
        extents
            .iter()
            .map(|e| e.1)
            .chain(panel.y.range.into_iter().flat_map(|(a, b)| [a, b]))
            .filter_map(|y| t(&panel.y, y)),
        top,
        bottom,
    );
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(px(14.0))
        .x_label_area_size(px(70.0))
        .y_label_area_size(px(95.0));
    if panel.secondary.is_some() {
        builder.right_y_label_area_size(px(95.0));
    }
    if let Some(c) = &panel.caption {
        builder.caption(c, (FONT, px(24.0)));
    }
    let (s0, s1, mapped) = match &panel.secondary {
        Some(sec) => secondary_layers(sec, &panel.y, (y0, y1), (top, bottom)),
        None => (y0, y1, Vec::new()),
    };
    let mut chart = builder
        .build_cartesian_2d(x0..x1, y0..y1)?
        .set_secondary_coord(x0..x1, s0..s1);
    let (xlog, ylog) = (panel.x.log, panel.y.log);
    let fx = move |v: &f64| tick(*v, xlog);
    let fy = move |v: &f64| tick(*v, ylog);
    chart
        .configure_mesh()
        .x_desc(&panel.x.label)
        .y_desc(&panel.y.label)
        .axis_desc_style((FONT, px(24.0)))
        .label_style((FONT, px(20.0)))
        .x_labels(if xlog {
            ((x1 - x0).ceil() as usize + 1).max(4)
        } else {
            7
        })
        .y_labels(if ylog {
            ((y1 - y0).ceil() as usize + 1).max(4)
        } else {
            7
        })
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .max_light_lines(2)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    if let Some(sec) = &panel.secondary {
        let slog = sec.y.log;
        let fs = move |v: &f64| tick(*v, slog);
        chart
            .configure_secondary_axes()
            .y_desc(&sec.y.label)
            .axis_desc_style((FONT, px(24.0)))
            .label_style((FONT, px(20.0)))
            .y_labels(if slog {
                ((s1 - s0).ceil() as usize + 1).max(4)
            } else {
                7
            })
            .y_label_formatter(&fs)
            .draw()?;
    }
    let stroke = px(3.0).max(1) as u32;
    let font = (FONT, px(18.0)).into_font();
    let mut named = false;
    for layer in panel.layers.iter().chain(&mapped) {
        match layer {
            Layer::Band {
                name,
                color: c,
                lo,
                hi,
            } => {
                let col = color(*c);
                let (Some(lo), Some(hi)) = (t(&panel.y, *lo), t(&panel.y, *hi)) else {
                    continue;
                };
                chart
                    .draw_series([Rectangle::new([(x0, lo), (x1, hi)], col.mix(0.10).filled())])?;
                let dash = |y: f64| {
                    DashedLineSeries::new(
                        [(x0, y), (x1, y)],
                        px(12.0),
                        px(8.0),
                        col.stroke_width(stroke.max(2) - 1),
                    )
                };
                chart.draw_series(dash(hi))?;
                let s = chart.draw_series(dash(lo))?;
                if let Some(n) = name {
                    named = true;
                    s.label(n).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 6), (x + 24, y + 6)], col.mix(0.3).filled())
                    });
                }
            }
            Layer::Bars {
                name,
                color: c,
                bars,
            } => {
                let col = color(*c);
                let rects: Vec<_> = bars
                    .iter()
                    .filter_map(|&(a, b, h)| {
                        let (a, b, h) = (t(&panel.x, a)?, t(&panel.x, b)?, t(&panel.y, h)?);
                        Some(Rectangle::new([(a, 0.0), (b, h)], col.mix(0.45).filled()))
                    })
                    .collect();
                let s = chart.draw_series(rects)?;
                if let Some(n) = name {
                    named = true;
                    s.label(n).legend(move |(x, y)| {
                        Rectangle::new([(x, y - 6), (x + 24, y + 6)], col.mix(0.6).filled())
                    });
                }
            }
            Layer::Curve {
                name,
                color: c,
                points,
                dashed,
            } => {
                let col = color(*c);
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .filter_map(|&(x, y)| Some((t(&panel.x, x)?, t(&panel.y, y)?)))
                    .collect();
                let style = col.stroke_width(stroke);
                let s = if *dashed {
                    chart.draw_series(DashedLineSeries::new(pts, px(10.0), px(6.0), style))?
                } else {
                    chart.draw_series(LineSeries::new(pts, style))?
                };
                if let Some(n) = name {
                    named = true;
                    s.label(n).legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 24, y)], col.stroke_width(3))
                    });
                }
            }
            Layer::Scatter {
                name,
                color: c,
                points,
            } => {
                let col = color(*c);
                let r = px(4.0).max(2);
                let s = chart.draw_series(points.iter().filter_map(|&(x, y)| {
                    Some(Circle::new(
                        (t(&panel.x, x)?, t(&panel.y, y)?),
                        r,
                        col.mix(0.6).stroke_width(1),
                    ))
                }))?;
                if let Some(n) = name {
                    named = true;
                    s.label(n)
                        .legend(move |(x, y)| Circle::new((x + 12, y), r, col.stroke_width(1)));
                }
            }
            Layer::Marks {
                name,
                color: c,
                marks,
                join,
            } => {
                let col = color(*c);
                let pts: Vec<(f64, f64, f64, f64)> = marks
                    .iter()
                    .filter_map(|m| {
                        let e = m.err.unwrap_or(0.0);
                        let y = t(&panel.y, m.y)?;
                        let lo = t(&panel.y, m.y - e).unwrap_or(y);
                        Some((t(&panel.x, m.x)?, lo, y, t(&panel.y, m.y + e).unwrap_or(y)))
                    })
                    .collect();
                if *join {
                    let mut line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2)).collect();
                    line.sort_by(|a, b| a.0.total_cmp(&b.0));
                    chart
                        .draw_series(LineSeries::new(line, col.stroke_width(stroke.max(2) - 1)))?;
                }
                chart.draw_series(pts.iter().filter(|p| p.3 > p.1).map(|&(x, lo, y, hi)| {
                    ErrorBar::new_vertical(
                        x,
                        lo,
                        y,
                        hi,
                        col.stroke_width(stroke.max(2) - 1),
                        px(12.0) as u32,
                    )
                }))?;
                let r = px(6.0).max(3);
                let triangle = *c % 2 == 1;
                let s = chart.draw_series(pts.iter().map(|&(x, _, y, _)| {
                    if triangle {
                        TriangleMarker::new((x, y), r + 2, col.filled()).into_dyn()
                    } else {
                        Circle::new((x, y), r, col.filled()).into_dyn()
                    }
                }))?;
                if let Some(n) = name {
                    named = true;
                    s.label(n).legend(move |(x, y)| {
                        if triangle {
                            TriangleMarker::new((x + 12, y), r + 2, col.filled()).into_dyn()
                        } else {
                            Circle::new((x + 12, y), r, col.filled()).into_dyn()
                        }
                    });
                }
                let labels: Vec<_> = marks
                    .iter()
                    .filter_map(|m| {
                        let text = m.label.clone()?;
                        let at = (t(&panel.x, m.x)?, t(&panel.y, m.y)?);
                        Some(
                            EmptyElement::at(at)
                                + Text::new(text, (px(9.0), -px(24.0)), font.clone().color(&col)),
                        )
                    })
                    .collect();
                chart.draw_series(labels)?;
            }
        }
    }
    if named {
        chart
            .configure_series_labels()
            .position(if panel.legend_low {
                SeriesLabelPosition::LowerRight
            } else {
                SeriesLabelPosition::UpperRight
            })
            .label_font((FONT, px(18.0)))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_read_as_plain_numbers() {
        assert_eq!(tick(2.5, false), "2.5");
        assert_eq!(tick(0.0, false), "0");
        assert_eq!(tick(3.0, true), "1000");
        assert_eq!(tick(-2.0, true), "0.01");
        assert_eq!(tick(6.0, true), "1e6");
        // Between decades: three significant figures.
        assert_eq!(tick(0.5, true), "3.16");
        assert_eq!(tick(1.5, true), "31.6");
        assert_eq!(tick(22.4f64.log10(), true), "22.4");
    }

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
