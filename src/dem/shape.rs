//! Clump templates: rigid unions of member spheres and their mass properties.
//!
//! Mass properties count each point of the union once (docs/physics.md#the-grain), by
//! integrating the union column by column: on a grid over `(x, y)`, each column's
//! intersection with the union is a set of `z` intervals known exactly, so the `z` moments
//! are exact and only the 2D quadrature is refined until it has converged.

use nalgebra::{Matrix3, SymmetricEigen, UnitQuaternion, Vector3};
use serde::Serialize;

/// A member sphere of a template, in the template's principal frame about its centre of mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MemberSphere {
    pub offset: Vector3<f64>,
    pub radius: f64,
}

/// A rigid clump of spheres with its mass properties per unit density.
#[derive(Clone, Debug, Serialize)]
pub struct ClumpTemplate {
    pub name: String,
    /// Members in the principal frame (centre of mass at the origin, principal axes along x, y, z).
    pub members: Vec<MemberSphere>,
    /// Volume of the union, m^3.
    pub volume: f64,
    /// Principal moments of inertia per unit density, m^5.
    pub principal_inertia_per_density: Vector3<f64>,
    /// Inertia tensor per unit density about the centre of mass, in the input frame, m^5.
    pub inertia_per_density: Matrix3<f64>,
    /// Rotation from the principal frame to the input frame.
    pub principal_axes: UnitQuaternion<f64>,
    /// Centre of mass in the input frame.
    pub center_of_mass: Vector3<f64>,
    /// Radius of the sphere about the centre of mass that contains every member.
    pub bounding_radius: f64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ShapeError {
    #[error("a clump template needs at least one member sphere")]
    Empty,
    #[error("member sphere {index}: radius must be positive and finite, got {radius}")]
    BadRadius { index: usize, radius: f64 },
    #[error("member sphere {index}: offset must be finite")]
    BadOffset { index: usize },
    #[error("unknown shape `{0}` (known: {known})", known = KNOWN_SHAPES.join(", "))]
    Unknown(String),
    #[error(
        "{count} member spheres: at most {limit}, since a sphere's contact key `uid << 8 | member` keeps 8 bits for the member"
    )]
    TooManyMembers { count: usize, limit: usize },
    #[error(
        "member sphere {member} is not connected to member sphere 0 (only {reached} of {count} members are, through spheres that overlap or touch): a grain is one rigid piece; set \"allow_disconnected\": true to allow separate pieces"
    )]
    Disconnected {
        member: usize,
        reached: usize,
        count: usize,
    },
}

/// Most member spheres of a template: the kernel keys a sphere by `uid << 8 | member`
/// (`Spheres::key_of`), so a member index needs to fit in 8 bits.
pub const MAX_MEMBERS: usize = 256;

/// Checks member spheres `(centre, radius)` given as data: each finite with a positive
/// radius, at most [`MAX_MEMBERS`], and, unless `allow_disconnected`, one connected piece,
/// two members being linked when they overlap or touch (`|c_i - c_j| <= r_i + r_j`, touching
/// within a relative 1e-12 of rounding).
pub fn check_members(
    spheres: &[(Vector3<f64>, f64)],
    allow_disconnected: bool,
) -> Result<(), ShapeError> {
    check_values(spheres)?;
    if spheres.len() > MAX_MEMBERS {
        return Err(ShapeError::TooManyMembers {
            count: spheres.len(),
            limit: MAX_MEMBERS,
        });
    }
    if allow_disconnected {
        return Ok(());
    }
    let reached = connected_to_first(spheres);
    match reached.iter().position(|r| !r) {
        None => Ok(()),
        Some(member) => Err(ShapeError::Disconnected {
            member,
            reached: reached.iter().filter(|r| **r).count(),
            count: spheres.len(),
        }),
    }
}

/// Non-empty, finite offsets and positive finite radii.
fn check_values(spheres: &[(Vector3<f64>, f64)]) -> Result<(), ShapeError> {
    if spheres.is_empty() {
        return Err(ShapeError::Empty);
    }
    for (index, (c, r)) in spheres.iter().enumerate() {
        if !(r.is_finite() && *r > 0.0) {
            return Err(ShapeError::BadRadius { index, radius: *r });
        }
        if !c.iter().all(|v| v.is_finite()) {
            return Err(ShapeError::BadOffset { index });
        }
    }
    Ok(())
}

/// Which members the overlap-or-touch graph reaches from member 0.
fn connected_to_first(spheres: &[(Vector3<f64>, f64)]) -> Vec<bool> {
    let mut reached = vec![false; spheres.len()];
    reached[0] = true;
    let mut queue = vec![0];
    while let Some(i) = queue.pop() {
        let (ci, ri) = spheres[i];
        for (j, (cj, rj)) in spheres.iter().enumerate() {
            if !reached[j] && (ci - cj).norm() <= (ri + rj) * (1.0 + 1e-12) {
                reached[j] = true;
                queue.push(j);
            }
        }
    }
    reached
}

/// Names accepted by [`ClumpTemplate::named`].
pub const KNOWN_SHAPES: &[&str] = &["jgs-tetra", "sphere"];

/// The study's grain (docs/physics.md#the-grain): four spheres of radius `R_S` on a regular
/// tetrahedron.
pub const JGS_SPHERE_RADIUS: f64 = 3.101e-3;
/// Radius of the sphere circumscribing the study's grain.
pub const JGS_CLUMP_RADIUS: f64 = 5e-3;

/// The study's member-centre directions (unit vectors, grain frame).
pub fn jgs_tetra_directions() -> [Vector3<f64>; 4] {
    let s23 = (2.0f64 / 3.0).sqrt();
    let s2 = 2.0f64.sqrt();
    [
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(-s23, s2 / 3.0, -1.0 / 3.0),
        Vector3::new(0.0, -2.0 * s2 / 3.0, -1.0 / 3.0),
        Vector3::new(s23, s2 / 3.0, -1.0 / 3.0),
    ]
}

impl ClumpTemplate {
    /// Builds a template from member spheres `(centre, radius)` given in any frame.
    pub fn from_spheres(name: &str, spheres: &[(Vector3<f64>, f64)]) -> Result<Self, ShapeError> {
        check_values(spheres)?;
        let moments = if spheres.len() == 1 {
            UnionMoments::single_sphere(spheres[0].0, spheres[0].1)
        } else {
            UnionMoments::converged(spheres)
        };
        let com = moments.first / moments.volume;
        // Inertia about the centre of mass from the second moments about the origin.
        let second = moments.second - com * com.transpose() * moments.volume;
        let inertia = Matrix3::identity() * second.trace() - second;
        let (principal, axes) = principal_frame(&inertia);
        let to_principal = axes.inverse();
        let members: Vec<MemberSphere> = spheres
            .iter()
            .map(|(c, r)| MemberSphere {
                offset: to_principal * (c - com),
                radius: *r,
            })
            .collect();
        let bounding_radius = members
            .iter()
            .map(|m| m.offset.norm() + m.radius)
            .fold(0.0, f64::max);
        Ok(Self {
            name: name.to_string(),
            members,
            volume: moments.volume,
            principal_inertia_per_density: principal,
            inertia_per_density: inertia,
            principal_axes: axes,
            center_of_mass: com,
            bounding_radius,
        })
    }

    /// The same union scaled by `s` about its centre of mass: offsets and radii times `s`,
    /// the volume times `s^3`, the inertia per density times `s^5`, the frame kept (exact,
    /// no new integration; `s = 1` keeps every bit).
    pub fn scaled(&self, name: &str, s: f64) -> Self {
        let s5 = s.powi(5);
        Self {
            name: name.to_string(),
            members: self
                .members
                .iter()
                .map(|m| MemberSphere {
                    offset: m.offset * s,
                    radius: m.radius * s,
                })
                .collect(),
            volume: self.volume * s.powi(3),
            principal_inertia_per_density: self.principal_inertia_per_density * s5,
            inertia_per_density: self.inertia_per_density * s5,
            principal_axes: self.principal_axes,
            center_of_mass: self.center_of_mass * s,
            bounding_radius: self.bounding_radius * s,
        }
    }

    /// A single sphere, the clump of one.
    pub fn sphere(radius: f64) -> Result<Self, ShapeError> {
        Self::from_spheres("sphere", &[(Vector3::zeros(), radius)])
    }

    /// The study's grain, `jgs-tetra`. Its mass properties (a refined grid integration,
    /// about a second) are computed once per process.
    pub fn jgs_tetra() -> Self {
        static GRAIN: std::sync::OnceLock<ClumpTemplate> = std::sync::OnceLock::new();
        GRAIN
            .get_or_init(|| {
                let a = JGS_CLUMP_RADIUS - JGS_SPHERE_RADIUS;
                let spheres: Vec<_> = jgs_tetra_directions()
                    .iter()
                    .map(|d| (d * a, JGS_SPHERE_RADIUS))
                    .collect();
                Self::from_spheres("jgs-tetra", &spheres).expect("the study's grain is valid")
            })
            .clone()
    }

    /// A template by name (`jgs-tetra`; `sphere` is a single sphere of the grain's radius `r_clump`).
    pub fn named(name: &str) -> Result<Self, ShapeError> {
        match name {
            "jgs-tetra" => Ok(Self::jgs_tetra()),
            "sphere" => Self::sphere(JGS_CLUMP_RADIUS),
            _ => Err(ShapeError::Unknown(name.to_string())),
        }
    }

    /// Smallest member radius.
    pub fn min_radius(&self) -> f64 {
        self.members
            .iter()
            .map(|m| m.radius)
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest member radius.
    pub fn max_radius(&self) -> f64 {
        self.members.iter().map(|m| m.radius).fold(0.0, f64::max)
    }

    /// Whether a point of the principal frame lies inside any member sphere.
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        self.members
            .iter()
            .any(|m| (p - m.offset).norm_squared() <= m.radius * m.radius)
    }

    /// True when the principal moments agree within `rel` (the grain is then rotated as a sphere).
    pub fn is_isotropic(&self, rel: f64) -> bool {
        let i = self.principal_inertia_per_density;
        let (lo, hi) = (i.min(), i.max());
        hi - lo <= rel * hi
    }
}

/// Principal moments (ascending) and the rotation from the principal to the input frame.
/// A diagonal or (nearly) isotropic tensor keeps the input axes, so that the frame is well
/// defined and the template's members keep the coordinates they were given.
fn principal_frame(inertia: &Matrix3<f64>) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let diag = Vector3::new(inertia[(0, 0)], inertia[(1, 1)], inertia[(2, 2)]);
    let off = inertia[(0, 1)].abs() + inertia[(0, 2)].abs() + inertia[(1, 2)].abs();
    if off <= 1e-9 * diag.max() {
        return (diag, UnitQuaternion::identity());
    }
    let eig = SymmetricEigen::new(*inertia);
    let (lo, hi) = (eig.eigenvalues.min(), eig.eigenvalues.max());
    if hi - lo <= 1e-6 * hi {
        // Isotropic up to the integration error: every frame is principal, keep the input's.
        return (
            Vector3::repeat(inertia.trace() / 3.0),
            UnitQuaternion::identity(),
        );
    }
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let mut axes = Matrix3::zeros();
    for (col, &k) in order.iter().enumerate() {
        axes.set_column(col, &eig.eigenvectors.column(k));
    }
    if axes.determinant() < 0.0 {
        let flipped = -axes.column(2);
        axes.set_column(2, &flipped);
    }
    let moments = Vector3::new(
        eig.eigenvalues[order[0]],
        eig.eigenvalues[order[1]],
        eig.eigenvalues[order[2]],
    );
    let rot = nalgebra::Rotation3::from_matrix_unchecked(axes);
    (moments, UnitQuaternion::from_rotation_matrix(&rot))
}

/// Zeroth, first and second moments of a union of spheres about the origin.
struct UnionMoments {
    volume: f64,
    first: Vector3<f64>,
    second: Matrix3<f64>,
}

impl UnionMoments {
    fn single_sphere(c: Vector3<f64>, r: f64) -> Self {
        let volume = 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        // ∫ x x^T over a ball about its centre is (V r^2 / 5) I.
        let second = Matrix3::identity() * (volume * r * r / 5.0) + c * c.transpose() * volume;
        Self {
            volume,
            first: c * volume,
            second,
        }
    }

    /// Refines the column grid until volume and second moments change by less than 1e-6
    /// (relative) between two resolutions; the finer value is returned.
    fn converged(spheres: &[(Vector3<f64>, f64)]) -> Self {
        let mut n = 128;
        let mut prev = Self::on_grid(spheres, n);
        loop {
            n *= 2;
            let next = Self::on_grid(spheres, n);
            let dv = (next.volume - prev.volume).abs() / next.volume;
            let ds = (next.second - prev.second).norm() / next.second.norm();
            if (dv < 1e-6 && ds < 1e-6) || n >= 4096 {
                return next;
            }
            prev = next;
        }
    }

    /// Midpoint rule over an `n x n` grid of `(x, y)` columns with exact `z` integrals.
    fn on_grid(spheres: &[(Vector3<f64>, f64)], n: usize) -> Self {
        let lo = spheres
            .iter()
            .fold(Vector3::repeat(f64::INFINITY), |acc, (c, r)| {
                acc.inf(&(c - Vector3::repeat(*r)))
            });
        let hi = spheres
            .iter()
            .fold(Vector3::repeat(f64::NEG_INFINITY), |acc, (c, r)| {
                acc.sup(&(c + Vector3::repeat(*r)))
            });
        let (hx, hy) = ((hi.x - lo.x) / n as f64, (hi.y - lo.y) / n as f64);
        let cell = hx * hy;
        let mut m0 = 0.0;
        let mut m1 = Vector3::zeros();
        let mut m2 = Matrix3::zeros();
        let mut intervals: Vec<(f64, f64)> = Vec::with_capacity(spheres.len());
        for i in 0..n {
            let x = lo.x + (i as f64 + 0.5) * hx;
            for j in 0..n {
                let y = lo.y + (j as f64 + 0.5) * hy;
                intervals.clear();
                for (c, r) in spheres {
                    let d2 = (x - c.x).powi(2) + (y - c.y).powi(2);
                    if d2 < r * r {
                        let h = (r * r - d2).sqrt();
                        intervals.push((c.z - h, c.z + h));
                    }
                }
                if intervals.is_empty() {
                    continue;
                }
                intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
                // Merge overlapping intervals, then integrate 1, z and z^2 exactly.
                let (mut a, mut b) = intervals[0];
                let (mut l, mut sz, mut szz) = (0.0, 0.0, 0.0);
                for &(a2, b2) in &intervals[1..] {
                    if a2 > b {
                        l += b - a;
                        sz += (b * b - a * a) / 2.0;
                        szz += (b.powi(3) - a.powi(3)) / 3.0;
                        (a, b) = (a2, b2);
                    } else {
                        b = b.max(b2);
                    }
                }
                l += b - a;
                sz += (b * b - a * a) / 2.0;
                szz += (b.powi(3) - a.powi(3)) / 3.0;
                m0 += l * cell;
                m1 += Vector3::new(x * l, y * l, sz) * cell;
                m2 += Matrix3::new(
                    x * x * l,
                    x * y * l,
                    x * sz,
                    x * y * l,
                    y * y * l,
                    y * sz,
                    x * sz,
                    y * sz,
                    szz,
                ) * cell;
            }
        }
        Self {
            volume: m0,
            first: m1,
            second: m2,
        }
    }
}
