//! Mass properties and surface descriptors of the study's grain against docs/physics.md#the-grain.

use super::CaseResult;
use crate::dem::ClumpTemplate;
use crate::dem::shape_metrics::ShapeMetrics;

pub fn clump_volume() -> CaseResult {
    let t = ClumpTemplate::jgs_tetra();
    CaseResult::relative(
        "clump-volume",
        3.3304e-7,
        t.volume,
        5e-3,
        "volume of the union of the four spheres, m^3 (the sum of the spheres would be 4.9965e-7)"
            .into(),
    )
}

pub fn clump_inertia() -> CaseResult {
    let t = ClumpTemplate::jgs_tetra();
    let i = t.inertia_per_density;
    let mean = i.trace() / 3.0;
    let off = i[(0, 1)].abs().max(i[(0, 2)].abs()).max(i[(1, 2)].abs());
    let spread = t.principal_inertia_per_density.max() - t.principal_inertia_per_density.min();
    let expected = 2.584e-12;
    let mut r = CaseResult::relative(
        "clump-inertia",
        expected,
        mean,
        5e-3,
        format!(
            "mean principal inertia per density, m^5; principal moments {:.5e} {:.5e} {:.5e}, \
             largest off-diagonal {:.2e} (isotropic: spread and off-diagonal within the tolerance)",
            t.principal_inertia_per_density.x,
            t.principal_inertia_per_density.y,
            t.principal_inertia_per_density.z,
            off
        ),
    );
    r.pass &= spread <= 5e-3 * expected && off <= 5e-3 * expected;
    r
}

fn metrics() -> ShapeMetrics {
    ShapeMetrics::of(&ClumpTemplate::jgs_tetra()).expect("hull of the study's grain")
}

pub fn clump_surface() -> CaseResult {
    CaseResult::relative(
        "clump-surface",
        2.491e-4,
        metrics().surface_area,
        1e-2,
        "surface area of the union, m^2".into(),
    )
}

pub fn clump_convexity() -> CaseResult {
    CaseResult::relative(
        "clump-convexity",
        0.9488,
        metrics().convexity,
        1e-2,
        "volume / convex-hull volume (exact hull of the union; the study reports 0.954 from a mesh)"
            .into(),
    )
}

pub fn clump_sphericity() -> CaseResult {
    CaseResult::relative(
        "clump-sphericity",
        0.9328,
        metrics().sphericity,
        1e-2,
        "area of the equal-volume sphere / surface area".into(),
    )
}
