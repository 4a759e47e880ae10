//! Each kind of layer drawn on a panel's chart; each returns whether it added a legend
//! entry.

use super::super::figure::{Axis, Layer, Mark};
use super::scale::t;
use super::{FONT, color, px};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// What a layer is drawn with: the panel's axes, its x extent (plot coordinates) and the
/// figure's scale.
pub(super) struct Ink<'p> {
    pub x: &'p Axis,
    pub y: &'p Axis,
    pub x_span: (f64, f64),
    pub scale: f64,
}

impl Ink<'_> {
    fn px(&self, v: f64) -> i32 {
        px(self.scale, v)
    }

    fn stroke(&self) -> u32 {
        self.px(3.0).max(1) as u32
    }

    /// A point in plot coordinates; `None` where either value has no place on its axis.
    fn at(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        Some((t(self.x, x)?, t(self.y, y)?))
    }
}

pub(super) fn draw_layer<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    layer: &Layer,
    ink: &Ink,
) -> anyhow::Result<bool>
where
    DB::ErrorType: 'static,
{
    match layer {
        Layer::Band {
            name,
            color: c,
            lo,
            hi,
        } => band(chart, name.as_deref(), color(*c), (*lo, *hi), ink),
        Layer::Bars {
            name,
            color: c,
            bars,
        } => self::bars(chart, name.as_deref(), color(*c), bars, ink),
        Layer::Curve {
            name,
            color: c,
            points,
            dashed,
        } => curve(chart, name.as_deref(), color(*c), points, *dashed, ink),
        Layer::Scatter {
            name,
            color: c,
            points,
        } => scatter(chart, name.as_deref(), color(*c), points, ink),
        Layer::Marks {
            name,
            color: c,
            marks,
            join,
        } => self::marks(chart, name.as_deref(), *c, marks, *join, ink),
    }
}

/// A shaded band across the panel between `lo` and `hi`, its edges dashed.
fn band<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    name: Option<&str>,
    col: RGBColor,
    (lo, hi): (f64, f64),
    ink: &Ink,
) -> anyhow::Result<bool>
where
    DB::ErrorType: 'static,
{
    let (Some(lo), Some(hi)) = (t(ink.y, lo), t(ink.y, hi)) else {
        return Ok(false);
    };
    let (x0, x1) = ink.x_span;
    chart.draw_series([Rectangle::new([(x0, lo), (x1, hi)], col.mix(0.10).filled())])?;
    let dash = |y: f64| {
        DashedLineSeries::new(
            [(x0, y), (x1, y)],
            ink.px(12.0),
            ink.px(8.0),
            col.stroke_width(ink.stroke().max(2) - 1),
        )
    };
    chart.draw_series(dash(hi))?;
    let s = chart.draw_series(dash(lo))?;
    if let Some(n) = name {
        s.label(n).legend(move |(x, y)| {
            Rectangle::new([(x, y - 6), (x + 24, y + 6)], col.mix(0.3).filled())
        });
    }
    Ok(name.is_some())
}

/// Histogram bars `(from, to, height)` standing on zero.
fn bars<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    name: Option<&str>,
    col: RGBColor,
    bars: &[(f64, f64, f64)],
    ink: &Ink,
) -> anyhow::Result<bool>
where
    DB::ErrorType: 'static,
{
    let rects: Vec<_> = bars
        .iter()
        .filter_map(|&(a, b, h)| {
            let (a, b, h) = (t(ink.x, a)?, t(ink.x, b)?, t(ink.y, h)?);
            Some(Rectangle::new([(a, 0.0), (b, h)], col.mix(0.45).filled()))
        })
        .collect();
    let s = chart.draw_series(rects)?;
    if let Some(n) = name {
        s.label(n).legend(move |(x, y)| {
            Rectangle::new([(x, y - 6), (x + 24, y + 6)], col.mix(0.6).filled())
        });
    }
    Ok(name.is_some())
}

/// A line through the points, solid or dashed.
fn curve<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    name: Option<&str>,
    col: RGBColor,
    points: &[(f64, f64)],
    dashed: bool,
    ink: &Ink,
) -> anyhow::Result<bool>
where
    DB::ErrorType: 'static,
{
    let pts: Vec<(f64, f64)> = points.iter().filter_map(|&(x, y)| ink.at(x, y)).collect();
    let style = col.stroke_width(ink.stroke());
    let s = if dashed {
        chart.draw_series(DashedLineSeries::new(pts, ink.px(10.0), ink.px(6.0), style))?
    } else {
        chart.draw_series(LineSeries::new(pts, style))?
    };
    if let Some(n) = name {
        s.label(n)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], col.stroke_width(3)));
    }
    Ok(name.is_some())
}

/// Small open circles, one per point.
fn scatter<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    name: Option<&str>,
    col: RGBColor,
    points: &[(f64, f64)],
    ink: &Ink,
) -> anyhow::Result<bool>
where
    DB::ErrorType: 'static,
{
    let r = ink.px(4.0).max(2);
    let s =
        chart.draw_series(points.iter().filter_map(|&(x, y)| {
            Some(Circle::new(ink.at(x, y)?, r, col.mix(0.6).stroke_width(1)))
        }))?;
    if let Some(n) = name {
        s.label(n)
            .legend(move |(x, y)| Circle::new((x + 12, y), r, col.stroke_width(1)));
    }
    Ok(name.is_some())
}

/// Filled markers (circles, triangles for odd colours) with vertical error bars, joined
/// by a line when asked, and each mark's label beside it.
fn marks<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    name: Option<&str>,
    c: usize,
    marks: &[Mark],
    join: bool,
    ink: &Ink,
) -> anyhow::Result<bool>
where
    DB::ErrorType: 'static,
{
    let col = color(c);
    let stroke = ink.stroke();
    // (x, y - err, y, y + err) in plot coordinates.
    let pts: Vec<(f64, f64, f64, f64)> = marks
        .iter()
        .filter_map(|m| {
            let e = m.err.unwrap_or(0.0);
            let y = t(ink.y, m.y)?;
            let lo = t(ink.y, m.y - e).unwrap_or(y);
            Some((t(ink.x, m.x)?, lo, y, t(ink.y, m.y + e).unwrap_or(y)))
        })
        .collect();
    if join {
        let mut line: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2)).collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart.draw_series(LineSeries::new(line, col.stroke_width(stroke.max(2) - 1)))?;
    }
    chart.draw_series(pts.iter().filter(|p| p.3 > p.1).map(|&(x, lo, y, hi)| {
        ErrorBar::new_vertical(
            x,
            lo,
            y,
            hi,
            col.stroke_width(stroke.max(2) - 1),
            ink.px(12.0) as u32,
        )
    }))?;
    let r = ink.px(6.0).max(3);
    let triangle = c % 2 == 1;
    let marker = move |at: (f64, f64)| {
        if triangle {
            TriangleMarker::new(at, r + 2, col.filled()).into_dyn()
        } else {
            Circle::new(at, r, col.filled()).into_dyn()
        }
    };
    let s = chart.draw_series(pts.iter().map(|&(x, _, y, _)| marker((x, y))))?;
    if let Some(n) = name {
        s.label(n).legend(move |(x, y)| {
            if triangle {
                TriangleMarker::new((x + 12, y), r + 2, col.filled()).into_dyn()
            } else {
                Circle::new((x + 12, y), r, col.filled()).into_dyn()
            }
        });
    }
    mark_labels(chart, col, marks, ink)?;
    Ok(name.is_some())
}

/// Each mark's label, up and to the right of it, in the mark's colour.
fn mark_labels<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    col: RGBColor,
    marks: &[Mark],
    ink: &Ink,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let font = (FONT, ink.px(18.0)).into_font();
    let labels: Vec<_> = marks
        .iter()
        .filter_map(|m| {
            let text = m.label.clone()?;
            Some(
                EmptyElement::at(ink.at(m.x, m.y)?)
                    + Text::new(text, (ink.px(9.0), -ink.px(24.0)), font.clone().color(&col)),
            )
        })
        .collect();
    chart.draw_series(labels)?;
    Ok(())
}
