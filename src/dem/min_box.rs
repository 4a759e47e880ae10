//! Minimal-volume oriented bounding boxes, the box the shape indices are read from
//! (docs/physics.md#shape-indices).
//!
//! A body is known by its extent function: the interval `[min, max]` of `x . u` over the
//! body for a unit direction `u`. For a given orientation the box is then exact. The search
//! over orientations has two stages:
//!
//! 1. Candidates from the convex hull of sample points of the body: each hull facet normal
//!    is one box axis, and the other two come from the minimal-area rectangle of the
//!    hull's projection on the facet plane, one side flush with a projected hull edge (the
//!    rectangles rotating calipers visit). Up to [`MAX_NORMALS`] distinct normals are tried.
//! 2. The best candidates, by the exact extents, are refined by pattern search: small
//!    rotations about the box axes and their pairwise diagonals, the step halved from
//!    0.02 rad to 1e-10 rad whenever none lowers the volume.
//!
//! For a polyhedral point set stage 1 alone is exact whenever a face of the minimal box is
//! flush with a hull facet (every box, prism and most grains); otherwise stage 2 finds a
//! local minimum near the best candidate. The result is deterministic.

use nalgebra::{Rotation3, Unit, Vector2, Vector3};
use serde::Serialize;

/// Most distinct hull facet normals tried as candidate axes; a hull with more is thinned to
/// one normal per cell of a direction grid.
pub const MAX_NORMALS: usize = 400;
/// Candidates refined by pattern search.
const REFINED: usize = 6;
/// Cap on volume evaluations per refinement.
const MAX_EVALUATIONS: usize = 20_000;

/// An oriented box: unit axes (right-handed), the side along each, its centre.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OrientedBox {
    /// Unit axes, longest side first.
    pub axes: [Vector3<f64>; 3],
    /// Sides along the axes, `dims[0] >= dims[1] >= dims[2]`, m.
    pub dims: [f64; 3],
    pub center: Vector3<f64>,
}

impl OrientedBox {
    pub fn volume(&self) -> f64 {
        self.dims.iter().product()
    }

    /// The box of `extent` with the given orthonormal axes, sides sorted longest first.
    pub fn along(axes: [Vector3<f64>; 3], extent: &impl Fn(&Vector3<f64>) -> (f64, f64)) -> Self {
        let mut sides: Vec<(f64, Vector3<f64>, f64)> = axes
            .iter()
            .map(|a| {
                let (lo, hi) = extent(a);
                (hi - lo, *a, 0.5 * (lo + hi))
            })
            .collect();
        let center = sides.iter().map(|(_, a, mid)| a * *mid).sum();
        sides.sort_by(|x, y| y.0.total_cmp(&x.0));
        let mut axes = [sides[0].1, sides[1].1, sides[2].1];
        if axes[0].cross(&axes[1]).dot(&axes[2]) < 0.0 {
            axes[2] = -axes[2];
        }
        Self {
            axes,
            dims: [sides[0].0, sides[1].0, sides[2].0],
            center,
        }
    }
}

/// The minimal box of a point set (its extents over the points' convex hull).
pub fn minimal_bounding_box(points: &[Vector3<f64>]) -> OrientedBox {
    let hull = Hull::of(points);
    let vertices = if hull.vertices.is_empty() {
        points.to_vec()
    } else {
        hull.vertices.clone()
    };
    let extent = |u: &Vector3<f64>| point_extent(&vertices, u);
    search(&hull, &extent)
}

/// The minimal box of a body given by its `extent` function, with candidate orientations
/// from the convex hull of `samples`, points on (or near) the body's surface.
pub fn minimal_bounding_box_with(
    samples: &[Vector3<f64>],
    extent: impl Fn(&Vector3<f64>) -> (f64, f64),
) -> OrientedBox {
    search(&Hull::of(samples), &extent)
}

/// `[min, max]` of `p . u` over `points`.
pub fn point_extent(points: &[Vector3<f64>], u: &Vector3<f64>) -> (f64, f64) {
    points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            let s = p.dot(u);
            (lo.min(s), hi.max(s))
        })
}

fn search(hull: &Hull, extent: &impl Fn(&Vector3<f64>) -> (f64, f64)) -> OrientedBox {
    let mut candidates: Vec<OrientedBox> = vec![OrientedBox::along(
        [Vector3::x(), Vector3::y(), Vector3::z()],
        extent,
    )];
    for n in hull.candidate_normals() {
        candidates.push(OrientedBox::along(flush_axes(&n, &hull.vertices), extent));
    }
    candidates.sort_by(|a, b| a.volume().total_cmp(&b.volume()));
    candidates
        .iter()
        .take(REFINED)
        .map(|c| refine(c, extent, 0.02, 1e-10))
        .min_by(|a, b| a.volume().total_cmp(&b.volume()))
        .expect("at least the identity candidate")
}

/// Axes `(n, e, n x e)` with `e` along the edge of the minimal-area rectangle around the
/// projection of `vertices` on the plane normal to `n`.
fn flush_axes(n: &Vector3<f64>, vertices: &[Vector3<f64>]) -> [Vector3<f64>; 3] {
    let (p, q) = plane_basis(n);
    let projected: Vec<Vector2<f64>> = vertices
        .iter()
        .map(|v| Vector2::new(v.dot(&p), v.dot(&q)))
        .collect();
    let ring = hull_2d(projected);
    let mut best = (f64::INFINITY, Vector2::x());
    for i in 0..ring.len() {
        let edge = ring[(i + 1) % ring.len()] - ring[i];
        let len = edge.norm();
        if len <= 0.0 {
            continue;
        }
        let e = edge / len;
        let f = Vector2::new(-e.y, e.x);
        let (mut a0, mut a1, mut b0, mut b1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for v in &ring {
            let (s, t) = (v.dot(&e), v.dot(&f));
            (a0, a1, b0, b1) = (a0.min(s), a1.max(s), b0.min(t), b1.max(t));
        }
        let area = (a1 - a0) * (b1 - b0);
        if area < best.0 {
            best = (area, e);
        }
    }
    let e = p * best.1.x + q * best.1.y;
    [*n, e, n.cross(&e)]
}

/// An orthonormal basis of the plane normal to the unit vector `n`.
pub(crate) fn plane_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let p = n.cross(&helper).normalize();
    (p, n.cross(&p))
}

/// Convex hull of 2D points, counter-clockwise (Andrew's monotone chain).
fn hull_2d(mut pts: Vec<Vector2<f64>>) -> Vec<Vector2<f64>> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let mut ring = half_hull(pts.iter());
    ring.extend(half_hull(pts.iter().rev()));
    ring
}

/// One chain of the monotone-chain hull, without its last point (the next chain's first).
fn half_hull<'a>(pts: impl Iterator<Item = &'a Vector2<f64>>) -> Vec<Vector2<f64>> {
    let turn = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut chain: Vec<Vector2<f64>> = Vec::new();
    for p in pts {
        while chain.len() >= 2 && turn(&chain[chain.len() - 2], &chain[chain.len() - 1], p) <= 0.0 {
            chain.pop();
        }
        chain.push(*p);
    }
    chain.pop();
    chain
}

/// Pattern search over rotations of the box by `step` (rad) and less, keeping any that
/// lowers its volume; the step halves down to `min_step` whenever none does.
pub fn refine(
    start: &OrientedBox,
    extent: &impl Fn(&Vector3<f64>) -> (f64, f64),
    step: f64,
    min_step: f64,
) -> OrientedBox {
    let mut best = OrientedBox::along(start.axes, extent);
    let mut step = step;
    let mut evaluations = 0;
    while step > min_step && evaluations < MAX_EVALUATIONS {
        let a = best.axes;
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let pivots = [
            a[0],
            a[1],
            a[2],
            (a[0] + a[1]) * s,
            (a[0] - a[1]) * s,
            (a[0] + a[2]) * s,
            (a[0] - a[2]) * s,
            (a[1] + a[2]) * s,
            (a[1] - a[2]) * s,
        ];
        let mut improved = false;
        for w in pivots {
            for angle in [step, -step] {
                let rot = Rotation3::from_axis_angle(&Unit::new_normalize(w), angle);
                let trial = OrientedBox::along(a.map(|x| rot * x), extent);
                evaluations += 1;
                if trial.volume() < best.volume() {
                    best = trial;
                    improved = true;
                }
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    let [x, y, _] = best.axes;
    let x = x.normalize();
    let y = (y - x * x.dot(&y)).normalize();
    OrientedBox::along([x, y, x.cross(&y)], extent)
}

/// Hull vertices and the distinct unit normals of its facets.
struct Hull {
    vertices: Vec<Vector3<f64>>,
    normals: Vec<Vector3<f64>>,
}

impl Hull {
    /// Qhull's hull of `points`; empty when it fails (fewer than four points, or all in a
    /// plane), leaving the identity axes and refinement.
    fn of(points: &[Vector3<f64>]) -> Self {
        let built = qhull_enhanced::Qh::builder()
            .compute(true)
            .build_from_iter(points.iter().map(|p| [p.x, p.y, p.z]));
        let Ok(qh) = built else {
            return Self {
                vertices: Vec::new(),
                normals: Vec::new(),
            };
        };
        let vertices = qh
            .vertices()
            .filter_map(|v| v.point().map(|p| Vector3::new(p[0], p[1], p[2])))
            .collect();
        let mut normals: Vec<Vector3<f64>> = qh
            .facets()
            .filter_map(|f| {
                f.normal()
                    .map(|n| Vector3::new(n[0], n[1], n[2]).normalize())
            })
            .map(canonical)
            .collect();
        // Coplanar facets (a merged face, a triangulated one) share a normal up to rounding.
        normals.sort_by_key(|n| key(n, 1e9));
        normals.dedup_by(|a, b| key(a, 1e9) == key(b, 1e9));
        Self { vertices, normals }
    }

    /// The normals, thinned to one per direction cell when there are more than [`MAX_NORMALS`].
    fn candidate_normals(&self) -> Vec<Vector3<f64>> {
        if self.normals.len() <= MAX_NORMALS {
            return self.normals.clone();
        }
        let mut per_unit = 32.0;
        loop {
            let mut thinned = self.normals.clone();
            thinned.sort_by_key(|n| key(n, per_unit));
            thinned.dedup_by(|a, b| key(a, per_unit) == key(b, per_unit));
            if thinned.len() <= MAX_NORMALS {
                return thinned;
            }
            per_unit *= 0.5;
        }
    }
}

/// `n` or `-n`, whichever has its first non-zero component positive (a box axis has no sign).
fn canonical(n: Vector3<f64>) -> Vector3<f64> {
    let first = n.iter().copied().find(|c| c.abs() > 1e-12).unwrap_or(1.0);
    if first < 0.0 { -n } else { n }
}

/// Cell of a unit vector on a grid of `per_unit` cells per unit length (a quantised key).
fn key(n: &Vector3<f64>, per_unit: f64) -> [i64; 3] {
    [
        (n.x * per_unit).round() as i64,
        (n.y * per_unit).round() as i64,
        (n.z * per_unit).round() as i64,
    ]
}
