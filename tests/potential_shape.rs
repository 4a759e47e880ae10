//! The potential particle's shape (docs/physics.md#the-potential-particle): derivatives,
//! mass properties against the reference values given there, and the k = 1 sphere.

use aor_campaign::dem::potential::{PotentialGrain, PotentialMass, PotentialShape};
use nalgebra::Vector3;
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The reference values are given to 4-5 digits; 0.5 % is their tolerance.
const REF_TOL: f64 = 5e-3;

#[test]
fn jgs_tetra_pp_mass_properties_match_the_study() {
    let g = PotentialGrain::jgs_tetra_pp();
    let m = &g.mass;
    assert!(rel(m.volume, 3.9248e-7) < REF_TOL, "volume {:e}", m.volume);
    let i = m.inertia_per_density;
    for k in 0..3 {
        assert!(
            rel(i[(k, k)], 3.286e-12) < REF_TOL,
            "I_{k}{k} {:e}",
            i[(k, k)]
        );
    }
    // Isotropic: off-diagonal terms are quadrature noise (1e-6 of the diagonal).
    assert!(i[(0, 1)].abs().max(i[(0, 2)].abs()).max(i[(1, 2)].abs()) < 1e-5 * i[(0, 0)]);
    assert!(
        rel(m.surface_area, 2.632e-4) < REF_TOL,
        "area {:e}",
        m.surface_area
    );
    assert!(
        rel(m.sphericity, 0.9849) < REF_TOL,
        "sphericity {}",
        m.sphericity
    );
    // The bounding sphere's radius is given as about 5.09e-3 m, to 3 digits.
    assert!(
        rel(m.bounding_radius, 5.09e-3) < 2e-3,
        "bound {:e}",
        m.bounding_radius
    );
    assert!(
        m.volume_change < 1e-5,
        "not converged: {:e}",
        m.volume_change
    );
}

#[test]
fn tracking_spheres_reach_the_surface_and_keep_the_clump_centres() {
    let g = PotentialGrain::jgs_tetra_pp();
    let clump = aor_campaign::dem::ClumpTemplate::jgs_tetra();
    assert_eq!(g.template.members.len(), 4);
    for (m, c) in g.template.members.iter().zip(&clump.members) {
        // The clump's members sit about its integrated centre of mass (1e-9 m of quadrature noise).
        assert!(
            (m.offset - c.offset).norm() < 1e-8,
            "tracking point off the clump centre: {:e}",
            (m.offset - c.offset).norm()
        );
        let tip = m.offset * ((m.offset.norm() + m.radius) / m.offset.norm());
        assert!(g.shape.value(&tip).abs() < 1e-9, "tip not on the surface");
    }
}

#[test]
fn k_one_is_a_sphere_of_radius_big_r() {
    let s = PotentialShape::jgs_tetra_pp();
    let sphere = PotentialShape::new(
        "k1",
        &s.planes
            .iter()
            .map(|p| (p.normal, p.distance))
            .collect::<Vec<_>>(),
        s.r,
        s.big_r,
        1.0,
    )
    .unwrap();
    let m = PotentialMass::of(&sphere);
    let v = 4.0 / 3.0 * PI * s.big_r.powi(3);
    // A sphere's ray integrals are exact on any grid: 1e-12 is rounding.
    assert!(rel(m.volume, v) < 1e-12);
    assert!(rel(m.surface_area, 4.0 * PI * s.big_r.powi(2)) < 1e-12);
    assert!(rel(m.inertia_per_density[(0, 0)], 0.4 * v * s.big_r.powi(2)) < 1e-12);
    for u in [Vector3::x(), Vector3::new(1.0, -2.0, 0.5).normalize()] {
        assert!(rel(sphere.ray_distance(&u), s.big_r) < 1e-13);
    }
}

/// Finite differences of f and of the gradient (central, h = 1e-8 m: truncation ~h^2 f''',
/// rounding ~1e-16 / h) agree with the analytic gradient and Hessian to 1e-5 relative,
/// away from the plane kinks where the Hessian jumps.
#[test]
fn gradient_and_hessian_match_finite_differences() {
    let s = PotentialShape::jgs_tetra_pp();
    let h = 1e-8;
    for p in [
        Vector3::new(1e-3, 2e-3, -3e-3),
        Vector3::new(-2e-3, 0.5e-3, 4e-3),
        Vector3::new(3e-3, -3e-3, 1e-3),
    ] {
        let e = s.eval(&p);
        for k in 0..3 {
            let dk = Vector3::ith(k, h);
            let (ep, em) = (s.eval(&(p + dk)), s.eval(&(p - dk)));
            let g_fd = (ep.f - em.f) / (2.0 * h);
            assert!((g_fd - e.grad[k]).abs() < 1e-5 * e.grad.norm(), "grad {k}");
            let h_fd = (ep.grad - em.grad) / (2.0 * h);
            assert!(
                (h_fd - e.hess.column(k)).norm() < 1e-5 * e.hess.norm(),
                "hess {k}"
            );
        }
        assert!((e.f - s.value(&p)).abs() < 1e-15);
    }
}

#[test]
fn invalid_shapes_are_refused() {
    assert!(PotentialShape::new("x", &[], 1.0, 1.0, 0.0).is_err());
    assert!(PotentialShape::new("x", &[], -1.0, 1.0, 0.5).is_err());
    // Origin outside: a plane at negative distance with a weak sphere term.
    assert!(PotentialShape::new("x", &[(Vector3::x(), -2.0)], 0.1, 10.0, 0.01).is_err());
}
