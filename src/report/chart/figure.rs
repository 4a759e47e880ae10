//! What a chart shows, independent of the drawing library: panels of layers on axes, a
//! title and footer lines (runs per point, runs left out).

/// One axis: its label (with units) and whether it is logarithmic (base 10).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub label: String,
    pub log: bool,
    /// The data range to show whatever the layers hold (panels that share an axis).
    pub range: Option<(f64, f64)>,
}

impl Axis {
    pub fn linear(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            log: false,
            range: None,
        }
    }

    pub fn log(label: impl Into<String>) -> Self {
        Self {
            label: label.into(),
            log: true,
            range: None,
        }
    }

    /// Logarithmic when the positive values span two decades or more.
    pub fn auto(label: impl Into<String>, values: impl IntoIterator<Item = f64>) -> Self {
        Self {
            label: label.into(),
            log: spans_decades(values),
            range: None,
        }
    }

    /// The same axis showing at least `lo..hi`.
    pub fn spanning(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }
}

/// Whether all values are positive and the largest is at least 100 times the smallest.
pub fn spans_decades(values: impl IntoIterator<Item = f64>) -> bool {
    let (mut lo, mut hi, mut any) = (f64::INFINITY, 0.0f64, false);
    for v in values {
        if v.is_nan() || v <= 0.0 || !v.is_finite() {
            return false;
        }
        lo = lo.min(v);
        hi = hi.max(v);
        any = true;
    }
    any && hi / lo >= 100.0
}

/// A mean with its spread and an optional text label beside it.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    pub x: f64,
    pub y: f64,
    /// Half-height of the error bar (one standard deviation).
    pub err: Option<f64>,
    pub label: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Layer {
    /// Means with error bars, joined by a line when `join`.
    Marks {
        name: Option<String>,
        color: usize,
        marks: Vec<Mark>,
        join: bool,
    },
    /// Single runs: small hollow markers.
    Scatter {
        name: Option<String>,
        color: usize,
        points: Vec<(f64, f64)>,
    },
    /// A curve (a fit, a reference line).
    Curve {
        name: Option<String>,
        color: usize,
        points: Vec<(f64, f64)>,
        dashed: bool,
    },
    /// A horizontal band `[lo, hi]` across the panel, drawn dashed and lightly filled.
    Band {
        name: Option<String>,
        color: usize,
        lo: f64,
        hi: f64,
    },
    /// Histogram bars `(x0, x1, count)`, translucent so groups can overlap.
    Bars {
        name: Option<String>,
        color: usize,
        bars: Vec<(f64, f64, f64)>,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    pub caption: Option<String>,
    pub x: Axis,
    pub y: Axis,
    pub layers: Vec<Layer>,
    /// The legend in the lower right instead of the upper right.
    pub legend_low: bool,
    /// A second y axis on the right with its own layers (e.g. the cost per run).
    pub secondary: Option<Secondary>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Secondary {
    pub y: Axis,
    pub layers: Vec<Layer>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    /// Lines under the panels: runs per point, runs left out, notes.
    pub footer: Vec<String>,
    /// Panels per row, filled row by row.
    pub columns: usize,
    /// Pixels (PNG) or SVG user units.
    pub size: (u32, u32),
}

impl Layer {
    pub fn name(&self) -> Option<&str> {
        match self {
            Layer::Marks { name, .. }
            | Layer::Scatter { name, .. }
            | Layer::Curve { name, .. }
            | Layer::Band { name, .. }
            | Layer::Bars { name, .. } => name.as_deref(),
        }
    }

    /// The same layer with every y value (marks with their error bars) passed through `f`.
    pub fn map_y(&self, f: impl Fn(f64) -> f64) -> Layer {
        let mut out = self.clone();
        match &mut out {
            Layer::Marks { marks, .. } => {
                for m in marks {
                    let (lo, hi) = (m.err.map(|e| f(m.y - e)), m.err.map(|e| f(m.y + e)));
                    m.y = f(m.y);
                    // Symmetric bars on the new scale: the larger half keeps the spread visible.
                    m.err = lo.zip(hi).map(|(lo, hi)| (m.y - lo).max(hi - m.y));
                }
            }
            Layer::Scatter { points, .. } | Layer::Curve { points, .. } => {
                points.iter_mut().for_each(|p| p.1 = f(p.1));
            }
            Layer::Band { lo, hi, .. } => {
                (*lo, *hi) = (f(*lo), f(*hi));
            }
            Layer::Bars { bars, .. } => bars.iter_mut().for_each(|b| b.2 = f(b.2)),
        }
        out
    }

    /// The data's extent `(x, y)` pairs, in data units (bars include 0; bands only y).
    pub fn extent(&self) -> Vec<(Option<f64>, f64)> {
        match self {
            Layer::Marks { marks, .. } => marks
                .iter()
                .flat_map(|m| {
                    let e = m.err.unwrap_or(0.0);
                    [(Some(m.x), m.y - e), (Some(m.x), m.y + e)]
                })
                .collect(),
            Layer::Scatter { points, .. } | Layer::Curve { points, .. } => {
                points.iter().map(|&(x, y)| (Some(x), y)).collect()
            }
            Layer::Band { lo, hi, .. } => vec![(None, *lo), (None, *hi)],
            Layer::Bars { bars, .. } => bars
                .iter()
                .flat_map(|&(x0, x1, h)| [(Some(x0), 0.0), (Some(x1), h)])
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_decades_of_positive_values_make_a_log_axis() {
        assert!(spans_decades([1.0, 10.0, 100.0]));
        assert!(!spans_decades([1.0, 99.0]));
        assert!(!spans_decades([0.0, 10.0, 1000.0]), "zero has no logarithm");
        assert!(!spans_decades(Vec::<f64>::new()));
        assert!(Axis::auto("rho", [100.0, 10000.0]).log);
    }
}
