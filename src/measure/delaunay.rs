//! Delaunay tetrahedralisation and Delaunay (convex-hull) volume of point sets, through Qhull.

use super::error::MeasureError;
use nalgebra::Point3;
use qhull_enhanced::Qh;

/// A tetrahedron's signed-free volume.
pub fn tetrahedron_volume(v: &[Point3<f64>; 4]) -> f64 {
    (v[1] - v[0])
        .cross(&(v[2] - v[0]))
        .dot(&(v[3] - v[0]))
        .abs()
        / 6.0
}

/// The Delaunay tetrahedra of `points`, as vertex indices. Qhull triangulates cospherical
/// points (lattices) with some flat tetrahedra; those whose volume is below `1e-10` of the
/// mean tetrahedron volume of the hull are dropped. Returns the kept tetrahedra and how
/// many were dropped.
pub fn delaunay_tetrahedra(
    points: &[Point3<f64>],
) -> Result<(Vec<[usize; 4]>, usize), MeasureError> {
    if points.len() < 4 {
        return Err(MeasureError::Delaunay(format!(
            "{} points, at least 4 needed",
            points.len()
        )));
    }
    let qh = Qh::new_delaunay(points.iter().map(|p| [p.x, p.y, p.z]))
        .map_err(|e| MeasureError::Delaunay(e.to_string()))?;
    let mut all = Vec::new();
    for facet in qh.simplices().filter(|f| !f.upper_delaunay()) {
        let vertices = facet
            .vertices()
            .ok_or_else(|| MeasureError::Delaunay("a simplex without vertices".into()))?;
        let idx: Vec<usize> = vertices.iter().filter_map(|v| v.index(&qh)).collect();
        let tet: [usize; 4] = idx.try_into().map_err(|idx: Vec<usize>| {
            MeasureError::Delaunay(format!("a simplex with {} vertices", idx.len()))
        })?;
        all.push(tet);
    }
    let volumes: Vec<f64> = all
        .iter()
        .map(|t| tetrahedron_volume(&t.map(|i| points[i])))
        .collect();
    let mean = volumes.iter().sum::<f64>() / volumes.len().max(1) as f64;
    let kept: Vec<[usize; 4]> = all
        .iter()
        .zip(&volumes)
        .filter(|(_, v)| **v > 1e-10 * mean)
        .map(|(t, _)| *t)
        .collect();
    if kept.is_empty() {
        return Err(MeasureError::Delaunay(
            "the points are coplanar: no tetrahedron has a volume".into(),
        ));
    }
    let dropped = all.len() - kept.len();
    Ok((kept, dropped))
}

/// The Delaunay volume of `points`: the sum of their Delaunay tetrahedra, which is the
/// volume of their convex hull.
pub fn delaunay_volume(points: &[Point3<f64>]) -> Result<f64, MeasureError> {
    let (tets, _) = delaunay_tetrahedra(points)?;
    Ok(tets
        .iter()
        .map(|t| tetrahedron_volume(&t.map(|i| points[i])))
        .sum())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube_lattice(n: usize) -> Vec<Point3<f64>> {
        let mut pts = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    pts.push(Point3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        pts
    }

    #[test]
    fn lattice_tetrahedra_fill_the_hull() {
        // A cubic lattice is fully cospherical: the kept tetrahedra must still tile the
        // (n-1)^3 cube exactly (to rounding) and none may be flat.
        let pts = cube_lattice(5);
        let (tets, _dropped) = delaunay_tetrahedra(&pts).unwrap();
        let total: f64 = tets
            .iter()
            .map(|t| tetrahedron_volume(&t.map(|i| pts[i])))
            .sum();
        assert!((total - 64.0).abs() < 1e-9, "total {total}");
        assert!((delaunay_volume(&pts).unwrap() - 64.0).abs() < 1e-9);
    }

    #[test]
    fn too_few_points_is_an_error() {
        assert!(delaunay_tetrahedra(&cube_lattice(1)).is_err());
    }
}
