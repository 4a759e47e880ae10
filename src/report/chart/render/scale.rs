//! From data to plot coordinates: log axes, padded ranges with room for a legend, tick
//! labels, and the secondary axis' layers moved onto the primary one.

use super::super::figure::{Axis, Layer, Secondary};

/// Data to plot coordinates: log10 on a logarithmic axis (non-positive values dropped).
pub(super) fn t(axis: &Axis, v: f64) -> Option<f64> {
    match axis.log {
        true if v > 0.0 => Some(v.log10()),
        true => None,
        false => v.is_finite().then_some(v),
    }
}

/// The extent of `values`, padded; `room_top`/`room_bottom`: extra fractions of the span
/// kept free for a legend.
pub(super) fn range(
    values: impl Iterator<Item = f64>,
    room_top: f64,
    room_bottom: f64,
) -> (f64, f64) {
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
pub(super) fn tick(v: f64, log: bool) -> String {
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

/// How many ticks an axis spanning `lo..hi` (plot coordinates) gets: one per decade on a
/// log axis, at least 4; 7 on a linear one.
pub(super) fn ticks(log: bool, (lo, hi): (f64, f64)) -> usize {
    if log {
        ((hi - lo).ceil() as usize + 1).max(4)
    } else {
        7
    }
}

/// The secondary axis' range (in its plot coordinates) and its layers moved onto the
/// primary axis, where they are drawn: the right-hand ticks read them back.
pub(super) fn secondary_layers(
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
}
