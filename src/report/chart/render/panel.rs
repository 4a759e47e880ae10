//! One panel: its ranges (room kept for the legend), the chart with its mesh and the
//! secondary axis, its layers, the legend.

use super::super::figure::{Layer, Panel, Secondary};
use super::layers::{Ink, draw_layer};
use super::scale::{range, secondary_layers, t, tick, ticks};
use super::{FONT, px};
use plotters::chart::DualCoordChartContext;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Both coordinate systems of a panel: linear in plot coordinates (log10 on a log axis).
type Plane = Cartesian2d<RangedCoordf64, RangedCoordf64>;
type Dual<'a, DB> = DualCoordChartContext<'a, DB, Plane, Plane>;

/// A panel's extent in plot coordinates and the legend's room above or below.
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
    room: (f64, f64),
}

pub(super) fn draw_panel<DB: DrawingBackend>(
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
    scale: f64,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let frame = frame(panel);
    let (s0, s1, mapped) = match &panel.secondary {
        Some(sec) => secondary_layers(sec, &panel.y, frame.y, frame.room),
        None => (frame.y.0, frame.y.1, Vec::new()),
    };
    let mut chart = chart_on(area, panel, &frame, (s0, s1), scale)?;
    if let Some(sec) = &panel.secondary {
        secondary_axis(&mut chart, sec, (s0, s1), scale)?;
    }
    let ink = Ink {
        x: &panel.x,
        y: &panel.y,
        x_span: frame.x,
        scale,
    };
    let mut named = false;
    for layer in panel.layers.iter().chain(&mapped) {
        named |= draw_layer(&mut chart, layer, &ink)?;
    }
    if named {
        legend(&mut chart, panel.legend_low, scale)?;
    }
    Ok(())
}

/// The x range over every layer (the secondary's too) and the axis' own range; the y
/// range over the primary layers, with room for one legend line per named layer.
fn frame(panel: &Panel) -> Frame {
    let extents: Vec<(Option<f64>, f64)> = panel.layers.iter().flat_map(|l| l.extent()).collect();
    let second: &[Layer] = panel.secondary.as_ref().map_or(&[], |s| &s.layers);
    let second_x: Vec<f64> = second
        .iter()
        .flat_map(|l| l.extent())
        .filter_map(|e| e.0)
        .collect();
    let x = range(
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
    let y = range(
        extents
            .iter()
            .map(|e| e.1)
            .chain(panel.y.range.into_iter().flat_map(|(a, b)| [a, b]))
            .filter_map(|y| t(&panel.y, y)),
        top,
        bottom,
    );
    Frame {
        x,
        y,
        room: (top, bottom),
    }
}

/// The chart on `area` with its caption, label areas and primary mesh drawn.
fn chart_on<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    panel: &Panel,
    frame: &Frame,
    (s0, s1): (f64, f64),
    scale: f64,
) -> anyhow::Result<Dual<'a, DB>>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = (frame.x, frame.y);
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(px(scale, 14.0))
        .x_label_area_size(px(scale, 70.0))
        .y_label_area_size(px(scale, 95.0));
    if panel.secondary.is_some() {
        builder.right_y_label_area_size(px(scale, 95.0));
    }
    if let Some(c) = &panel.caption {
        builder.caption(c, (FONT, px(scale, 24.0)));
    }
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
        .axis_desc_style((FONT, px(scale, 24.0)))
        .label_style((FONT, px(scale, 20.0)))
        .x_labels(ticks(xlog, frame.x))
        .y_labels(ticks(ylog, frame.y))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .max_light_lines(2)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    Ok(chart)
}

/// The right-hand axis: its label and ticks over `s0..s1`.
fn secondary_axis<'a, DB: DrawingBackend + 'a>(
    chart: &mut Dual<'a, DB>,
    sec: &Secondary,
    span: (f64, f64),
    scale: f64,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    let slog = sec.y.log;
    let fs = move |v: &f64| tick(*v, slog);
    chart
        .configure_secondary_axes()
        .y_desc(&sec.y.label)
        .axis_desc_style((FONT, px(scale, 24.0)))
        .label_style((FONT, px(scale, 20.0)))
        .y_labels(ticks(slog, span))
        .y_label_formatter(&fs)
        .draw()?;
    Ok(())
}

/// The named layers' legend, in the upper or the lower right corner.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Dual<'a, DB>,
    low: bool,
    scale: f64,
) -> anyhow::Result<()>
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(if low {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperRight
        })
        .label_font((FONT, px(scale, 18.0)))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()?;
    Ok(())
}
