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

/// `jgs-tetra-pp` with one field changed, built field by field (as data is) so that
/// nothing is normalised on the way.
fn edited(edit: impl Fn(&mut PotentialShape)) -> PotentialShape {
    let mut s = PotentialShape::jgs_tetra_pp();
    edit(&mut s);
    s
}

#[test]
fn the_study_s_particle_is_valid() {
    assert_eq!(PotentialShape::jgs_tetra_pp().validate(), Ok(()));
}

#[test]
fn non_finite_and_non_positive_fields_are_named() {
    use aor_campaign::dem::potential::InvalidShape;
    let err = edited(|s| s.big_r = f64::INFINITY).validate().unwrap_err();
    assert!(err.to_string().starts_with("R must be finite"), "{err}");
    let err = edited(|s| s.planes[2].normal.y = f64::NAN)
        .validate()
        .unwrap_err();
    assert!(
        err.to_string()
            .starts_with("planes[2].normal[1] must be finite"),
        "{err}"
    );
    let err = edited(|s| s.planes[3].distance = f64::NAN)
        .validate()
        .unwrap_err();
    assert!(
        err.to_string()
            .starts_with("planes[3].distance must be finite"),
        "{err}"
    );
    let err = edited(|s| s.r = 0.0).validate().unwrap_err();
    assert_eq!(
        err,
        InvalidShape::NotPositive {
            field: "r".into(),
            value: 0.0
        }
    );
    assert_eq!(err.to_string(), "r must be positive, got 0");
    let err = edited(|s| s.big_r = -1e-3).validate().unwrap_err();
    assert!(err.to_string().starts_with("R must be positive"), "{err}");
}

#[test]
fn k_outside_zero_one_is_refused() {
    use aor_campaign::dem::potential::InvalidShape;
    for k in [0.0, -0.1, 1.0 + 1e-12] {
        let err = edited(|s| s.k = k).validate().unwrap_err();
        assert_eq!(err, InvalidShape::BadK(k));
        assert!(err.to_string().contains("(0, 1]"), "{err}");
    }
    assert_eq!(edited(|s| s.k = 1.0).validate(), Ok(()));
}

#[test]
fn fewer_than_four_planes_are_refused() {
    use aor_campaign::dem::potential::InvalidShape;
    let err = edited(|s| s.planes.truncate(3)).validate().unwrap_err();
    assert_eq!(err, InvalidShape::TooFewPlanes(3));
    assert!(err.to_string().contains("at least 4 planes"), "{err}");
}

#[test]
fn a_normal_off_unit_length_is_refused_not_normalised() {
    use aor_campaign::dem::potential::InvalidShape;
    // 1e-7 off unit length is rounding in a file: accepted.
    assert_eq!(
        edited(|s| s.planes[1].normal *= 1.0 + 1e-7).validate(),
        Ok(())
    );
    let err = edited(|s| s.planes[1].normal *= 1.0 + 1e-5)
        .validate()
        .unwrap_err();
    assert!(
        matches!(err, InvalidShape::NotUnit { index: 1, .. }),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .starts_with("planes[1].normal must be a unit vector"),
        "{err}"
    );
}

#[test]
fn a_face_through_or_behind_the_origin_is_refused() {
    use aor_campaign::dem::potential::InvalidShape;
    for d in [0.0, -1e-4] {
        let err = edited(|s| s.planes[0].distance = d).validate().unwrap_err();
        assert_eq!(
            err,
            InvalidShape::OriginNotInside {
                index: 0,
                distance: d
            }
        );
        assert!(
            err.to_string().contains("origin lies strictly inside"),
            "{err}"
        );
    }
}

#[test]
fn planes_that_leave_a_direction_open_are_refused() {
    use aor_campaign::dem::potential::InvalidShape;
    let open = |normals: &[Vector3<f64>]| {
        edited(|s| {
            s.planes = normals
                .iter()
                .map(|n| aor_campaign::dem::potential::Plane {
                    normal: n.normalize(),
                    distance: 1e-3,
                })
                .collect()
        })
        .validate()
        .unwrap_err()
    };
    // Four faces of a cube: nothing closes the prism along z.
    let err = open(&[Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y()]);
    let InvalidShape::Unbounded { direction } = err else {
        panic!("{err:?}")
    };
    assert!((direction[2].abs() - 1.0).abs() < 1e-9, "{direction:?}");
    assert!(err.to_string().contains("do not bound a region"), "{err}");
    // Five faces of a cube: the missing -z face leaves -z open (every n_i . u <= 0).
    let normals = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
    ];
    let InvalidShape::Unbounded { direction } = open(&normals) else {
        panic!("bounded")
    };
    let u = Vector3::from(direction);
    assert!(normals.iter().all(|n| n.dot(&u) <= 1e-9), "{u:?}");
    // Four normals in one half-space, none in the plane: the open side is found.
    let normals = [
        Vector3::new(1.0, 0.0, 0.2),
        Vector3::new(0.0, 1.0, 0.2),
        Vector3::new(-1.0, 0.0, 0.2),
        Vector3::new(0.0, -1.0, 0.3),
    ];
    let InvalidShape::Unbounded { direction } = open(&normals) else {
        panic!("bounded")
    };
    let u = Vector3::from(direction);
    assert!(
        normals.iter().all(|n| n.normalize().dot(&u) <= 1e-9),
        "{u:?}"
    );
    // The cube's six faces close.
    let cube = [
        Vector3::x(),
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y(),
        Vector3::z(),
        -Vector3::z(),
    ];
    assert_eq!(
        edited(|s| s.planes = cube
            .iter()
            .map(|n| aor_campaign::dem::potential::Plane {
                normal: *n,
                distance: 1e-3
            })
            .collect())
        .validate(),
        Ok(())
    );
}
