//! Exact point-in-particle tests for clumps (inside any member sphere), bounding boxes, and
//! a cell grid over the member spheres so that a point is tested against its neighbours
//! only.

use super::snapshot::Body;
use nalgebra::{Point3, Vector3};

/// Axis-aligned box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    pub min: Point3<f64>,
    pub max: Point3<f64>,
}

impl Aabb {
    pub fn empty() -> Self {
        Self {
            min: Point3::from(Vector3::repeat(f64::INFINITY)),
            max: Point3::from(Vector3::repeat(f64::NEG_INFINITY)),
        }
    }

    pub fn grow(&mut self, other: &Aabb) {
        self.min = self.min.inf(&other.min);
        self.max = self.max.sup(&other.max);
    }

    pub fn extent(&self) -> Vector3<f64> {
        self.max - self.min
    }

    pub fn volume(&self) -> f64 {
        self.extent().product()
    }

    pub fn corners(&self) -> [Point3<f64>; 8] {
        std::array::from_fn(|i| {
            Point3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }

    pub fn intersects(&self, other: &Aabb) -> bool {
        (0..3).all(|k| self.min[k] <= other.max[k] && other.min[k] <= self.max[k])
    }
}

/// The bounding box of a grain (of its member spheres).
pub fn body_aabb(body: &Body) -> Aabb {
    let mut b = Aabb::empty();
    for s in &body.spheres {
        let r = Vector3::repeat(s.radius);
        b.grow(&Aabb {
            min: s.center - r,
            max: s.center + r,
        });
    }
    b
}

/// The bounding box of all grains.
pub fn bodies_aabb(bodies: &[Body]) -> Aabb {
    let mut b = Aabb::empty();
    for body in bodies {
        b.grow(&body_aabb(body));
    }
    b
}

/// Is `p` inside the grain (inside any member sphere)?
pub fn body_contains(body: &Body, p: &Point3<f64>) -> bool {
    body.spheres
        .iter()
        .any(|s| (s.center - p).norm_squared() <= s.radius * s.radius)
}

/// Member spheres binned by centre into cubic cells at least one largest diameter wide: a
/// point inside a sphere is then in the sphere's cell or a neighbouring one.
pub struct SphereGrid {
    origin: Point3<f64>,
    cell: f64,
    dims: [usize; 3],
    /// Start of each cell's spheres in `spheres` (CSR layout, `dims` product + 1 entries).
    starts: Vec<usize>,
    /// `(centre, radius^2)` of the spheres, grouped by cell.
    spheres: Vec<(Point3<f64>, f64)>,
}

impl SphereGrid {
    pub fn new(bodies: &[Body]) -> Self {
        let all: Vec<(Point3<f64>, f64)> = bodies
            .iter()
            .flat_map(|b| b.spheres.iter().map(|s| (s.center, s.radius)))
            .collect();
        let max_r = all.iter().map(|s| s.1).fold(0.0_f64, f64::max);
        let cell = if max_r > 0.0 { 2.0 * max_r } else { 1.0 };
        let bounds = bodies_aabb(bodies);
        let origin = if all.is_empty() {
            Point3::origin()
        } else {
            bounds.min
        };
        let dims: [usize; 3] = std::array::from_fn(|k| {
            if all.is_empty() {
                1
            } else {
                ((bounds.max[k] - origin[k]) / cell).floor() as usize + 1
            }
        });
        let index_of = |c: &Point3<f64>| -> usize {
            let i: [usize; 3] =
                std::array::from_fn(|k| (((c[k] - origin[k]) / cell) as usize).min(dims[k] - 1));
            (i[2] * dims[1] + i[1]) * dims[0] + i[0]
        };
        let n_cells = dims.iter().product::<usize>();
        let mut counts = vec![0usize; n_cells + 1];
        for s in &all {
            counts[index_of(&s.0) + 1] += 1;
        }
        for i in 0..n_cells {
            counts[i + 1] += counts[i];
        }
        let starts = counts.clone();
        let mut fill = counts;
        let mut spheres = vec![(Point3::origin(), 0.0); all.len()];
        for s in &all {
            let c = index_of(&s.0);
            spheres[fill[c]] = (s.0, s.1 * s.1);
            fill[c] += 1;
        }
        Self {
            origin,
            cell,
            dims,
            starts,
            spheres,
        }
    }

    /// Is `p` inside any member sphere of any grain?
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        let f: [f64; 3] = std::array::from_fn(|k| ((p[k] - self.origin[k]) / self.cell).floor());
        let lo: [i64; 3] = std::array::from_fn(|k| (f[k] as i64 - 1).max(0));
        let hi: [i64; 3] = std::array::from_fn(|k| (f[k] as i64 + 1).min(self.dims[k] as i64 - 1));
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    let c = ((z as usize * self.dims[1]) + y as usize) * self.dims[0] + x as usize;
                    let cell = &self.spheres[self.starts[c]..self.starts[c + 1]];
                    if cell.iter().any(|(s, r2)| (s - p).norm_squared() <= *r2) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::snapshot::Sphere;
    use rand::{RngExt, SeedableRng};

    fn grain(center: Point3<f64>, offsets: &[Vector3<f64>], r: f64) -> Body {
        Body {
            id: 0,
            center,
            mass: 1.0,
            volume: 1.0,
            spheres: offsets
                .iter()
                .map(|o| Sphere {
                    center: center + o,
                    radius: r,
                })
                .collect(),
        }
    }

    #[test]
    fn grid_agrees_with_brute_force() {
        // Random overlapping two-sphere grains: the grid must answer exactly as a scan of
        // every grain does, for points anywhere in (and around) the cloud.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let bodies: Vec<Body> = (0..200)
            .map(|_| {
                let c = Point3::new(rng.random(), rng.random(), rng.random());
                grain(c, &[Vector3::zeros(), Vector3::new(0.03, 0.0, 0.02)], 0.04)
            })
            .collect();
        let grid = SphereGrid::new(&bodies);
        for _ in 0..20_000 {
            let p = Point3::new(
                rng.random_range(-0.1..1.1),
                rng.random_range(-0.1..1.1),
                rng.random_range(-0.1..1.1),
            );
            let brute = bodies.iter().any(|b| body_contains(b, &p));
            assert_eq!(grid.contains(&p), brute, "at {p}");
        }
    }
}
