//! Potential particles against the device's walls, taken as the exact surfaces the clump
//! model uses (walls.rs), not as potential cuboids: the same one-sided faces, the same line
//! contacts at live edges, so that the two shape models meet the same container.
//!
//! * A face (plane, rectangle, disc) is the half-space behind it, `g(x) = n . (x - p) / L`,
//!   and the contact is the minimax point of `max(f, g)`, as between two particles; the
//!   overlap is the chord from the face to the particle's surface along `n`.
//! * The cylinder's inner face is the plane tangent to it nearest the particle's centre (the
//!   grain is 16 times smaller than the radius: the sagitta over a contact patch is far below
//!   the overlaps), with its normal updated every step.
//! * A line contact (live edge, segment or circle) is at the edge point where `f` is least;
//!   the normal is `-grad f` there and the overlap the distance to the surface along it.

use super::contact::{chord_end, exit_distance};
use super::minimax::{Minimax, NotConverged, Potential, Solver, Start, minimise_max_by};
use super::placed::Placed;
use super::shape::{Eval, Posed, bracketed_root};
use crate::dem::contact::ContactGeometry;
use crate::dem::walls::{Wall, WallShape};
use nalgebra::{Matrix3, Vector3};

/// The half-space `n . (x - p) <= 0` behind a face, as a potential of slope `1/L`.
struct HalfSpace {
    normal: Vector3<f64>,
    point: Vector3<f64>,
    scale: f64,
}

impl Potential for HalfSpace {
    fn eval(&self, x: &Vector3<f64>) -> Eval {
        Eval {
            f: self.value(x),
            grad: self.normal / self.scale,
            hess: Matrix3::zeros(),
        }
    }
    fn value(&self, x: &Vector3<f64>) -> f64 {
        self.normal.dot(&(x - self.point)) / self.scale
    }
}

/// A particle–wall contact: geometry (normal from the wall toward the particle) and the
/// minimax state to warm-start from, when a face was solved.
pub struct WallDetection {
    pub touch: Option<ContactGeometry>,
    pub minimax: Option<Minimax>,
}

const NONE: WallDetection = WallDetection {
    touch: None,
    minimax: None,
};

/// Contact of the posed particle `p` (bounding radius `bound`) with `wall`.
pub fn detect_wall(
    p: &Posed,
    bound: f64,
    wall: &Wall,
    start: Option<Start>,
    solver: Solver,
) -> Result<WallDetection, NotConverged> {
    if !wall.active || wall.support_distance(&p.center) > bound {
        return Ok(NONE);
    }
    match &wall.shape {
        WallShape::Plane { normal } => face(p, (*normal, wall.position), start, solver, |_| true),
        WallShape::Rect {
            normal,
            u,
            half_u,
            half_v,
            edges,
        } => rect(
            p,
            wall,
            (normal, u),
            (*half_u, *half_v),
            edges,
            (start, solver),
        ),
        WallShape::Disc {
            normal,
            radius,
            edge,
        } => disc(p, bound, wall, (normal, *radius, *edge), (start, solver)),
        WallShape::Cylinder {
            radius,
            height,
            top_edge,
        } => cylinder(
            p,
            bound,
            wall,
            (*radius, *height, *top_edge),
            (start, solver),
        ),
    }
}

/// A rectangle (normal and first axis; half sides), then its edges that are marked.
fn rect(
    p: &Posed,
    wall: &Wall,
    (normal, u): (&Vector3<f64>, &Vector3<f64>),
    (hu, hv): (f64, f64),
    edges: &[bool; 4],
    (start, solver): (Option<Start>, Solver),
) -> Result<WallDetection, NotConverged> {
    let v = normal.cross(u);
    let inside = |x: &Vector3<f64>| {
        let d = x - wall.position;
        d.dot(u).abs() <= hu && d.dot(&v).abs() <= hv
    };
    let hit = face(p, (*normal, wall.position), start, solver, inside)?;
    if hit.touch.is_some() {
        return Ok(hit);
    }
    let corners = |a: f64, b: f64| wall.position + u * a + v * b;
    let segments = [
        (edges[0], corners(-hu, -hv), corners(-hu, hv)),
        (edges[1], corners(hu, -hv), corners(hu, hv)),
        (edges[2], corners(-hu, -hv), corners(hu, -hv)),
        (edges[3], corners(-hu, hv), corners(hu, hv)),
    ];
    Ok(deepest(
        segments
            .iter()
            .filter(|s| s.0)
            .map(|s| segment(p, s.1, s.2, solver)),
    ))
}

/// A disc, then its rim when it has one.
fn disc(
    p: &Posed,
    bound: f64,
    wall: &Wall,
    (normal, radius, edge): (&Vector3<f64>, f64, bool),
    (start, solver): (Option<Start>, Solver),
) -> Result<WallDetection, NotConverged> {
    let inside = |x: &Vector3<f64>| {
        let d = x - wall.position;
        (d - normal * d.dot(normal)).norm() <= radius
    };
    let hit = face(p, (*normal, wall.position), start, solver, inside)?;
    if hit.touch.is_some() || !edge {
        return Ok(hit);
    }
    Ok(circle(p, (wall.position, *normal, radius), bound, solver))
}

/// The inside of a vertical cylinder (radius, height), then its top rim when it has one.
fn cylinder(
    p: &Posed,
    bound: f64,
    wall: &Wall,
    (radius, height, top_edge): (f64, f64, bool),
    (start, solver): (Option<Start>, Solver),
) -> Result<WallDetection, NotConverged> {
    let c = p.center - wall.position;
    let rho = (c.x * c.x + c.y * c.y).sqrt();
    if rho == 0.0 {
        return Ok(NONE);
    }
    let radial = Vector3::new(c.x / rho, c.y / rho, 0.0);
    if c.z <= height && rho < radius {
        let at = wall.position + radial * radius + Vector3::z() * c.z;
        let inside = |x: &Vector3<f64>| {
            let z = x.z - wall.position.z;
            (0.0..=height).contains(&z)
        };
        let hit = face(p, (-radial, at), start, solver, inside)?;
        if hit.touch.is_some() {
            return Ok(hit);
        }
    }
    if !top_edge {
        return Ok(NONE);
    }
    let top = wall.position + Vector3::z() * height;
    Ok(circle(p, (top, Vector3::z(), radius), bound, solver))
}

/// A one-sided face through `at` with inward normal `n`; `inside` tells whether a contact
/// point lies on the bounded face.
fn face(
    p: &Posed,
    (n, at): (Vector3<f64>, Vector3<f64>),
    start: Option<Start>,
    solver: Solver,
    inside: impl Fn(&Vector3<f64>) -> bool,
) -> Result<WallDetection, NotConverged> {
    // One-sided: a particle whose centre has passed the plane no longer touches it.
    if n.dot(&(p.center - at)) < 0.0 {
        return Ok(NONE);
    }
    let scale = p.shape.big_r;
    let half = HalfSpace {
        normal: n,
        point: at,
        scale,
    };
    let start = start.unwrap_or(Start {
        point: p.center - n * n.dot(&(p.center - at)),
        lambda_a: None,
    });
    // The Newton solver works on the placed particle, for the solve and the chord alike.
    let placed = (solver == Solver::Newton).then(|| Placed::of(p)).flatten();
    let m = match &placed {
        Some(placed) => minimise_max_by(solver, placed, &half, start, scale)?,
        None => minimise_max_by(solver, p, &half, start, scale)?,
    };
    if m.value >= 0.0 {
        return Ok(WallDetection {
            touch: None,
            minimax: Some(m),
        });
    }
    let x = m.point;
    let s_p = match &placed {
        Some(placed) => placed.ray_exit(&x, &(-n)),
        None => exit_distance(p, &x, &(-n), 4.0 * scale),
    };
    let s_w = n.dot(&(at - x));
    let surface = x - n * s_p;
    let overlap = s_p + s_w;
    let point = surface + n * (0.5 * overlap);
    let touch = (overlap > 0.0 && inside(&point)).then_some(ContactGeometry {
        normal: n,
        overlap,
        point,
    });
    Ok(WallDetection {
        touch,
        minimax: Some(m),
    })
}

/// The deepest of several edge contacts.
fn deepest(hits: impl Iterator<Item = Option<ContactGeometry>>) -> WallDetection {
    let touch = hits
        .flatten()
        .max_by(|a, b| a.overlap.total_cmp(&b.overlap));
    WallDetection {
        touch,
        minimax: None,
    }
}

/// Line contact with the segment `[e0, e1]`: `f` is convex along it, so its least value is
/// at an end or at the root of the derivative.
fn segment(
    p: &Posed,
    e0: Vector3<f64>,
    e1: Vector3<f64>,
    solver: Solver,
) -> Option<ContactGeometry> {
    let len = (e1 - e0).norm();
    let d = (e1 - e0) / len;
    let slope = |s: f64| {
        let e = p.eval(&(e0 + d * s));
        (e.grad.dot(&d), d.dot(&(e.hess * d)))
    };
    let s = if slope(0.0).0 >= 0.0 {
        0.0
    } else if slope(len).0 <= 0.0 {
        len
    } else {
        bracketed_root(slope, 0.0, len)
    };
    edge_touch(p, e0 + d * s, solver)
}

/// Line contact with the circle of `radius` about `center` in the plane of `axis`: the
/// least `f` over the arc facing the particle, by golden-section search in the angle.
fn circle(
    p: &Posed,
    (center, axis, radius): (Vector3<f64>, Vector3<f64>, f64),
    bound: f64,
    solver: Solver,
) -> WallDetection {
    let c = p.center - center;
    let radial = c - axis * axis.dot(&c);
    if radial.norm() == 0.0 {
        return NONE;
    }
    let e1 = radial.normalize();
    let e2 = axis.cross(&e1);
    let at = |th: f64| center + (e1 * th.cos() + e2 * th.sin()) * radius;
    let span = (2.0 * bound / radius).min(std::f64::consts::PI);
    let (mut lo, mut hi) = (-span, span);
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (m1, m2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if p.value(&at(m1)) < p.value(&at(m2)) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    WallDetection {
        touch: edge_touch(p, at(0.5 * (lo + hi)), solver),
        minimax: None,
    }
}

/// The contact at edge point `y` if it lies inside the particle.
fn edge_touch(p: &Posed, y: Vector3<f64>, solver: Solver) -> Option<ContactGeometry> {
    let e = p.eval(&y);
    if e.f >= 0.0 {
        return None;
    }
    let out = e.grad.normalize();
    let overlap = chord_end(solver, p, &y, &out, 4.0 * p.shape.big_r);
    Some(ContactGeometry {
        normal: -out,
        overlap,
        point: y + out * (0.5 * overlap),
    })
}
