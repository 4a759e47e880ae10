//! The walls of each device (docs/physics.md#walls) and the schedule of its moving wall.
//!
//! Walls keep the same indices in generation and in the run (their index is part of each
//! wall contact's identity). Plane strain: floor, `x = 0`, `y = 0`, `y = W`, the ridge and
//! the moving plate. Axisymmetric: the base disc and the cylinder.

use super::device::DeviceGeometry;
use crate::dem::{Wall, WallShape, World};
use nalgebra::Vector3;

/// Which container the walls are built for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The tall, closed generation container.
    Generation,
    /// The real container, with the line contacts of the opening live.
    Run,
}

pub const PLATE: usize = 5;
pub const CYLINDER: usize = 1;

/// Index of the device's moving wall.
pub fn moving_wall_index(geom: &DeviceGeometry) -> usize {
    match geom {
        DeviceGeometry::PlaneStrain { .. } => PLATE,
        DeviceGeometry::Axisymmetric { .. } => CYLINDER,
    }
}

/// The walls of `geom`; fixed walls reach up to `height` (the generation container's).
pub fn device_walls(geom: &DeviceGeometry, height: f64, stage: Stage) -> Vec<Wall> {
    let run = stage == Stage::Run;
    match *geom {
        DeviceGeometry::PlaneStrain {
            l_par,
            w_par,
            ridge_height,
            side_wall_extension,
            ridge_thickness,
            ..
        } => {
            let device = PlaneStrainBox {
                l: l_par,
                w: w_par,
                hr: ridge_height,
                height,
                run,
            };
            // A ridge block (YADE's scene) in the run: its top face carries both line
            // contacts, the plate's own top edge goes quiet (one push per line).
            let block = ridge_thickness.filter(|&t| run && t > 0.0);
            // In the run the side walls may reach past the ridge (YADE's reference scene).
            let side_l = if run {
                l_par + side_wall_extension.unwrap_or(0.0)
            } else {
                l_par
            };
            let mut walls = device.walls(side_l, block.is_none());
            if let Some(t) = block {
                walls.extend(device.ridge_block(t));
            }
            walls
        }
        DeviceGeometry::Axisymmetric { r_cyl, h_cyl, .. } => {
            let base = WallShape::Disc {
                normal: Vector3::z(),
                radius: r_cyl,
                edge: true,
            };
            let cylinder = WallShape::Cylinder {
                radius: r_cyl,
                height: if run { h_cyl } else { height },
                top_edge: run,
            };
            vec![
                Wall::new("base", base, Vector3::zeros()),
                Wall::new("cylinder", cylinder, Vector3::zeros()),
            ]
        }
    }
}

/// The plane-strain box: length `l` to the ridge, width `w`, ridge height `hr`, fixed walls
/// up to `height`; `run`: the run's walls rather than the generation's.
struct PlaneStrainBox {
    l: f64,
    w: f64,
    hr: f64,
    height: f64,
    run: bool,
}

impl PlaneStrainBox {
    /// Floor, back wall, side walls (`side_l` long), ridge and plate, in this order; the
    /// ridge's top edge is a line contact in the run when `ridge_edge` (no ridge block).
    fn walls(&self, side_l: f64, ridge_edge: bool) -> Vec<Wall> {
        let (l, w, hr, run) = (self.l, self.w, self.hr, self.run);
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        let floor = WallShape::Rect {
            normal: z,
            u: x,
            half_u: l / 2.0,
            half_v: w / 2.0,
            edges: [false; 4],
        };
        // In the plane x = L, facing -x; u = z, so edge -u is the lower edge and +u the
        // top edge. Their line contacts are live only in the run: while the plate is
        // closed the two plates meet flush and a live seam would push twice.
        let ridge = WallShape::Rect {
            normal: -x,
            u: z,
            half_u: hr / 2.0,
            half_v: w / 2.0,
            edges: [false, run && ridge_edge, false, false],
        };
        let plate_h = self.height - hr;
        let plate = WallShape::Rect {
            normal: -x,
            u: z,
            half_u: plate_h / 2.0,
            half_v: w / 2.0,
            edges: [run, false, false, false],
        };
        vec![
            Wall::new("floor", floor, Vector3::new(l / 2.0, w / 2.0, 0.0)),
            Wall::new("x0", WallShape::Plane { normal: x }, Vector3::zeros()),
            self.side("y0", y, 0.0, side_l),
            self.side("y1", -y, w, side_l),
            Wall::new("ridge", ridge, Vector3::new(l, w / 2.0, hr / 2.0)),
            Wall::new("plate", plate, Vector3::new(l, w / 2.0, hr + plate_h / 2.0)),
        ]
    }

    /// A side wall from x = 0 to `side_l`. In the run its end edge (+u) is a line contact:
    /// a grain past the end (x > L, still before the loss line) that overlaps the side
    /// wall's plane is pushed off the edge, so a member sphere swinging back to x < L
    /// meets the face gradually instead of at a deep overlap (that jump once stopped a run
    /// as unstable).
    fn side(&self, name: &str, normal: Vector3<f64>, at_y: f64, side_l: f64) -> Wall {
        let shape = WallShape::Rect {
            normal,
            u: Vector3::x(),
            half_u: side_l / 2.0,
            half_v: self.height / 2.0,
            edges: [false, self.run, false, false],
        };
        Wall::new(
            name,
            shape,
            Vector3::new(side_l / 2.0, at_y, self.height / 2.0),
        )
    }

    /// The ridge block `t` thick: its top face (both edges line contacts) and its back.
    fn ridge_block(&self, t: f64) -> [Wall; 2] {
        let (l, w, hr) = (self.l, self.w, self.hr);
        let top = WallShape::Rect {
            normal: Vector3::z(),
            u: Vector3::x(),
            half_u: t / 2.0,
            half_v: w / 2.0,
            edges: [true, true, false, false],
        };
        let back = WallShape::Rect {
            normal: Vector3::x(),
            u: Vector3::z(),
            half_u: hr / 2.0,
            half_v: w / 2.0,
            edges: [false; 4],
        };
        [
            Wall::new("ridge_top", top, Vector3::new(l + t / 2.0, w / 2.0, hr)),
            Wall::new("ridge_back", back, Vector3::new(l + t, w / 2.0, hr / 2.0)),
        ]
    }
}

/// How the moving wall is driven: at a speed, or removed at once.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Release {
    Speed(f64),
    Instant,
}

/// The moving wall's schedule during the collapse (kept whole in a checkpoint).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct WallDrive {
    index: usize,
    release: Release,
    /// Plane strain: rises until it clears the grains; axisymmetric: goes down to the rim.
    rises: bool,
    #[serde(with = "crate::codec::f64_bits")]
    max_travel: f64,
    #[serde(with = "crate::codec::f64_bits")]
    start_z: f64,
    finished_at: Option<f64>,
    /// Whether the wall left the scene (the plate once clear) rather than stopped.
    removed: bool,
}

impl WallDrive {
    pub fn new(geom: &DeviceGeometry, release: Release, world: &World) -> Self {
        let index = moving_wall_index(geom);
        let rises = matches!(geom, DeviceGeometry::PlaneStrain { .. });
        let max_travel = geom.max_wall_travel();
        Self {
            index,
            release,
            rises,
            max_travel,
            start_z: world.walls()[index].position.z,
            finished_at: None,
            removed: false,
        }
    }

    /// Simulated time at which the wall finished its schedule.
    pub fn finished_at(&self) -> Option<f64> {
        self.finished_at
    }

    /// Whether the wall opened the container at all.
    pub fn opened(&self) -> bool {
        self.max_travel > 0.0
    }

    pub fn removed(&self) -> bool {
        self.removed
    }

    /// Distance travelled so far, m.
    pub fn travelled(&self, world: &World) -> f64 {
        (world.walls()[self.index].position.z - self.start_z).abs()
    }

    /// Sets the wall's motion for the next step. Touches `walls_mut` (which invalidates the
    /// contact lists) only when the motion changes.
    pub fn before_step(&mut self, world: &mut World) {
        if self.finished_at.is_some() {
            return;
        }
        let now = world.time();
        if self.rises && self.clears_grains(world) {
            let w = &mut world.walls_mut()[self.index];
            w.active = false;
            w.velocity = Vector3::zeros();
            self.removed = true;
            self.finished_at = Some(now);
            return;
        }
        let travelled = self.travelled(world);
        let remaining = self.max_travel - travelled;
        let sign = if self.rises { 1.0 } else { -1.0 };
        if remaining <= 1e-12 {
            let w = &mut world.walls_mut()[self.index];
            w.velocity = Vector3::zeros();
            self.finished_at = Some(now);
            return;
        }
        let dt = world.params().dt;
        match self.release {
            Release::Instant => {
                if self.rises && self.max_travel.is_infinite() {
                    let w = &mut world.walls_mut()[self.index];
                    w.active = false;
                    self.removed = true;
                } else {
                    let w = &mut world.walls_mut()[self.index];
                    w.position.z += sign * remaining;
                }
                self.finished_at = Some(now);
            }
            Release::Speed(v) => {
                // The last step goes exactly to the end of the travel.
                let speed = if v * dt > remaining {
                    remaining / dt
                } else {
                    v
                };
                let target = Vector3::new(0.0, 0.0, sign * speed);
                if world.walls()[self.index].velocity != target {
                    world.walls_mut()[self.index].velocity = target;
                }
            }
        }
    }

    /// When the wall will have finished at its speed (an estimate for progress), s.
    pub fn expected_finish_s(&self, world: &mut World) -> Option<f64> {
        if let Some(t) = self.finished_at {
            return Some(t);
        }
        let Release::Speed(v) = self.release else {
            return Some(world.time());
        };
        let mut remaining = self.max_travel - self.travelled(world);
        if self.rises {
            remaining = remaining.min(self.gap_to_clear(world).max(0.0));
        }
        Some(world.time() + remaining / v)
    }

    /// The plate's lower edge is above the highest point of every grain.
    fn clears_grains(&self, world: &mut World) -> bool {
        self.gap_to_clear(world) < 0.0
    }

    /// Highest point of the grains minus the plate's lower edge, m.
    fn gap_to_clear(&self, world: &mut World) -> f64 {
        let wall = &world.walls()[self.index];
        let lower_edge = match wall.shape {
            WallShape::Rect { half_u, .. } => wall.position.z - half_u,
            _ => return f64::INFINITY,
        };
        let s = world.spheres();
        let top = s
            .position
            .iter()
            .zip(&s.radius)
            .map(|(p, r)| p.z + r)
            .fold(f64::NEG_INFINITY, f64::max);
        top - lower_edge
    }
}
