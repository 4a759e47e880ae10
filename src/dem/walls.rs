//! Rigid walls (docs/physics.md#walls). Faces are one-sided: they push along their normal,
//! toward the inside of the container, and a sphere whose centre has passed the face's
//! plane no longer touches it. Edges marked live are line contacts from every side.

use nalgebra::Vector3;

#[derive(Clone, Debug, PartialEq)]
pub enum WallShape {
    /// Infinite plane through the wall's position.
    Plane { normal: Vector3<f64> },
    /// Rectangle centred on the wall's position, spanned by `u` and `v = normal x u`,
    /// `|s| <= half_u`, `|t| <= half_v`. `edges` says which edges are line contacts, in the
    /// order `-u`, `+u`, `-v`, `+v`.
    Rect {
        normal: Vector3<f64>,
        u: Vector3<f64>,
        half_u: f64,
        half_v: f64,
        edges: [bool; 4],
    },
    /// Disc of `radius` centred on the wall's position; `edge` makes its rim a line contact.
    Disc {
        normal: Vector3<f64>,
        radius: f64,
        edge: bool,
    },
    /// Inner surface of a vertical tube of `radius`, from the wall's position (on the axis,
    /// at the bottom) up `height`; `top_edge` makes its top circle a line contact.
    Cylinder {
        radius: f64,
        height: f64,
        top_edge: bool,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    pub name: String,
    pub shape: WallShape,
    pub position: Vector3<f64>,
    /// Prescribed translation velocity; it enters the contacts.
    pub velocity: Vector3<f64>,
    /// A removed wall (e.g. the plate once lifted) stays in the list, touching nothing.
    pub active: bool,
}

/// Geometry of a sphere–wall contact.
pub struct WallTouch {
    /// Unit normal from the wall toward the sphere centre.
    pub normal: Vector3<f64>,
    pub overlap: f64,
}

impl Wall {
    pub fn new(name: &str, shape: WallShape, position: Vector3<f64>) -> Self {
        let shape = match shape {
            WallShape::Plane { normal } => WallShape::Plane {
                normal: normal.normalize(),
            },
            WallShape::Rect {
                normal,
                u,
                half_u,
                half_v,
                edges,
            } => {
                let n = normal.normalize();
                let u = (u - n * n.dot(&u)).normalize();
                WallShape::Rect {
                    normal: n,
                    u,
                    half_u,
                    half_v,
                    edges,
                }
            }
            WallShape::Disc {
                normal,
                radius,
                edge,
            } => WallShape::Disc {
                normal: normal.normalize(),
                radius,
                edge,
            },
            s @ WallShape::Cylinder { .. } => s,
        };
        Self {
            name: name.to_string(),
            shape,
            position,
            velocity: Vector3::zeros(),
            active: true,
        }
    }

    /// Distance from `p` to the wall's unbounded support surface (plane or infinite tube):
    /// a sphere farther than its radius from it cannot touch the wall.
    pub fn support_distance(&self, p: &Vector3<f64>) -> f64 {
        let d = p - self.position;
        match &self.shape {
            WallShape::Plane { normal }
            | WallShape::Rect { normal, .. }
            | WallShape::Disc { normal, .. } => d.dot(normal).abs(),
            WallShape::Cylinder { radius, .. } => ((d.x * d.x + d.y * d.y).sqrt() - radius).abs(),
        }
    }

    /// How far the support surface moves when the wall is displaced by `shift`
    /// (a plate sliding in its own plane does not move its support).
    pub fn support_shift(&self, shift: &Vector3<f64>) -> f64 {
        match &self.shape {
            WallShape::Plane { normal }
            | WallShape::Rect { normal, .. }
            | WallShape::Disc { normal, .. } => shift.dot(normal).abs(),
            WallShape::Cylinder { .. } => (shift.x * shift.x + shift.y * shift.y).sqrt(),
        }
    }

    /// Contact of a sphere of centre `p` and radius `r` with this wall, if any.
    #[inline]
    pub fn touch(&self, p: &Vector3<f64>, r: f64) -> Option<WallTouch> {
        if !self.active {
            return None;
        }
        let d = p - self.position;
        match &self.shape {
            WallShape::Plane { normal } => face(d.dot(normal), *normal, r),
            WallShape::Rect {
                normal,
                u,
                half_u,
                half_v,
                edges,
            } => {
                let v = normal.cross(u);
                let (s, t, h) = (d.dot(u), d.dot(&v), d.dot(normal));
                if s.abs() <= *half_u && t.abs() <= *half_v {
                    return face(h, *normal, r);
                }
                let (sc, tc) = (s.clamp(-half_u, *half_u), t.clamp(-half_v, *half_v));
                // The nearest boundary point lies on the edge(s) the clamping hit.
                let live = (s < -half_u && edges[0])
                    || (s > *half_u && edges[1])
                    || (t < -half_v && edges[2])
                    || (t > *half_v && edges[3]);
                if !live {
                    return None;
                }
                edge_point(d - (u * sc + v * tc), r)
            }
            WallShape::Disc {
                normal,
                radius,
                edge,
            } => {
                let h = d.dot(normal);
                let radial = d - normal * h;
                let rho = radial.norm();
                if rho <= *radius {
                    return face(h, *normal, r);
                }
                if !edge {
                    return None;
                }
                edge_point(d - radial * (radius / rho), r)
            }
            WallShape::Cylinder {
                radius,
                height,
                top_edge,
            } => {
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                if d.z > *height {
                    if !top_edge || rho == 0.0 {
                        return None;
                    }
                    let rim = Vector3::new(d.x * radius / rho, d.y * radius / rho, *height);
                    return edge_point(d - rim, r);
                }
                if d.z < 0.0 || rho > *radius || rho == 0.0 {
                    return None;
                }
                let inward = -Vector3::new(d.x, d.y, 0.0) / rho;
                face(radius - rho, inward, r)
            }
        }
    }
}

/// An open-topped box `[0, l] x [0, l]` with its floor at `z = 0`: five one-sided planes
/// facing in (`floor`, `x0`, `x1`, `y0`, `y1`).
pub fn open_box(l: f64) -> Vec<Wall> {
    [
        ("floor", Vector3::z(), Vector3::zeros()),
        ("x0", Vector3::x(), Vector3::zeros()),
        ("x1", -Vector3::x(), Vector3::new(l, 0.0, 0.0)),
        ("y0", Vector3::y(), Vector3::zeros()),
        ("y1", -Vector3::y(), Vector3::new(0.0, l, 0.0)),
    ]
    .into_iter()
    .map(|(name, normal, at)| Wall::new(name, WallShape::Plane { normal }, at))
    .collect()
}

/// One-sided face: the centre must be on the normal's side, closer than `r`.
#[inline]
fn face(h: f64, normal: Vector3<f64>, r: f64) -> Option<WallTouch> {
    (h >= 0.0 && h < r).then_some(WallTouch {
        normal,
        overlap: r - h,
    })
}

/// Line or point contact: `gap` goes from the nearest wall point to the centre.
#[inline]
fn edge_point(gap: Vector3<f64>, r: f64) -> Option<WallTouch> {
    let dist = gap.norm();
    (dist < r && dist > 0.0).then(|| WallTouch {
        normal: gap / dist,
        overlap: r - dist,
    })
}
