//! Legacy ASCII `.vtk` files that ParaView opens: the member spheres (radius, body id,
//! velocity of the sphere's centre) and the walls as polygons, one pair of files per frame.

use crate::dem::{WallShape, World};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::io;
use std::path::{Path, PathBuf};

/// Writes `particles_NNNNN.vtk` and `walls_NNNNN.vtk` for frame `frame` into `dir`.
pub fn write_frame(dir: &Path, frame: usize, world: &mut World) -> io::Result<[PathBuf; 2]> {
    std::fs::create_dir_all(dir)?;
    let particles = dir.join(format!("particles_{frame:05}.vtk"));
    let walls = dir.join(format!("walls_{frame:05}.vtk"));
    std::fs::write(&particles, particles_vtk(world))?;
    std::fs::write(&walls, walls_vtk(world))?;
    Ok([particles, walls])
}

fn particles_vtk(world: &mut World) -> String {
    let s = world.spheres().clone();
    let b = world.bodies();
    let n = s.len();
    let mut out = format!(
        "# vtk DataFile Version 3.0\nmember spheres t={:.6} s\nASCII\nDATASET POLYDATA\nPOINTS {n} double\n",
        world.time()
    );
    for p in &s.position {
        let _ = writeln!(out, "{} {} {}", p.x, p.y, p.z);
    }
    let _ = writeln!(out, "VERTICES {n} {}", 2 * n);
    for i in 0..n {
        let _ = writeln!(out, "1 {i}");
    }
    let _ = writeln!(
        out,
        "POINT_DATA {n}\nSCALARS radius double 1\nLOOKUP_TABLE default"
    );
    for r in &s.radius {
        let _ = writeln!(out, "{r}");
    }
    let _ = writeln!(out, "SCALARS body_id int 1\nLOOKUP_TABLE default");
    for &k in &s.body {
        let _ = writeln!(out, "{}", b.uid[k as usize]);
    }
    let _ = writeln!(out, "VECTORS velocity double");
    for i in 0..n {
        let k = s.body[i] as usize;
        let arm = b.member_arm(world.templates(), k, s.member[i]);
        let v = b.velocity[k] + b.angular_velocity[k].cross(&arm);
        let _ = writeln!(out, "{} {} {}", v.x, v.y, v.z);
    }
    out
}

/// Each active wall as one or more polygons (planes as a 0.3 m square patch).
fn wall_polygons(world: &World) -> Vec<Vec<Vector3<f64>>> {
    const SEGMENTS: usize = 48;
    let ring = |c: Vector3<f64>, r: f64| -> Vec<Vector3<f64>> {
        (0..SEGMENTS)
            .map(|i| {
                let a = std::f64::consts::TAU * i as f64 / SEGMENTS as f64;
                c + Vector3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect()
    };
    let mut polys = Vec::new();
    for w in world.walls().iter().filter(|w| w.active) {
        let p = w.position;
        match &w.shape {
            WallShape::Plane { normal } => {
                let u = normal
                    .cross(&Vector3::z())
                    .try_normalize(1e-9)
                    .unwrap_or(Vector3::x());
                let v = normal.cross(&u);
                let h = 0.15;
                polys.push(quad(p, u * h, v * h));
            }
            WallShape::Rect {
                normal,
                u,
                half_u,
                half_v,
                ..
            } => polys.push(quad(p, u * *half_u, normal.cross(u) * *half_v)),
            WallShape::Disc { radius, .. } => polys.push(ring(p, *radius)),
            WallShape::Cylinder { radius, height, .. } => {
                let (lo, hi) = (ring(p, *radius), ring(p + Vector3::z() * *height, *radius));
                for i in 0..SEGMENTS {
                    let j = (i + 1) % SEGMENTS;
                    polys.push(vec![lo[i], lo[j], hi[j], hi[i]]);
                }
            }
        }
    }
    polys
}

fn quad(c: Vector3<f64>, u: Vector3<f64>, v: Vector3<f64>) -> Vec<Vector3<f64>> {
    vec![c - u - v, c + u - v, c + u + v, c - u + v]
}

fn walls_vtk(world: &World) -> String {
    let polys = wall_polygons(world);
    let n_points: usize = polys.iter().map(Vec::len).sum();
    let mut out = format!(
        "# vtk DataFile Version 3.0\nwalls t={:.6} s\nASCII\nDATASET POLYDATA\nPOINTS {n_points} double\n",
        world.time()
    );
    for p in polys.iter().flatten() {
        let _ = writeln!(out, "{} {} {}", p.x, p.y, p.z);
    }
    let _ = writeln!(out, "POLYGONS {} {}", polys.len(), n_points + polys.len());
    let mut at = 0;
    for poly in &polys {
        let ids: Vec<String> = (at..at + poly.len()).map(|i| i.to_string()).collect();
        let _ = writeln!(out, "{} {}", poly.len(), ids.join(" "));
        at += poly.len();
    }
    out
}
