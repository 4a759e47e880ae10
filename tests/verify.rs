//! The kernel's verification cases (`aor-campaign verify`), one test each. Tolerances are
//! in each case's code and in its `detail`.

use aor_campaign::verify::run_case;

fn check(name: &str) {
    let r = run_case(name).unwrap_or_else(|| panic!("no case `{name}`"));
    assert!(
        r.pass,
        "{}: expected {:e}, measured {:e}, tolerance {:e}: {}",
        r.case, r.expected, r.measured, r.tolerance, r.detail
    );
}

macro_rules! cases {
    ($($test:ident => $name:literal),* $(,)?) => {
        $(#[test] fn $test() { check($name); })*

        #[test]
        fn every_case_has_a_test() {
            let tested = [$($name),*];
            for (name, _) in aor_campaign::verify::CASES {
                assert!(tested.contains(name), "case `{name}` has no test");
            }
        }
    };
}

cases! {
    clump_volume => "clump-volume",
    clump_inertia => "clump-inertia",
    clump_surface => "clump-surface",
    clump_convexity => "clump-convexity",
    clump_sphericity => "clump-sphericity",
    restitution_exact => "restitution-exact",
    restitution_ratio => "restitution-ratio",
    contact_duration => "contact-duration",
    elastic_energy => "elastic-energy",
    hertz_impact_spheres => "hertz-impact-spheres",
    hertz_impact_plane => "hertz-impact-plane",
    hertz_restitution => "hertz-restitution",
    hertz_oblique_resultant => "hertz-oblique-resultant",
    hertz_oblique_normal => "hertz-oblique-normal",
    rest_overlap => "rest-overlap",
    incline_stick_slip => "incline-stick-slip",
    clump_collision_rotation => "clump-collision-rotation",
    dense_packing_drift => "dense-packing-drift",
    free_rotation => "free-rotation",
    energy_balance => "energy-balance",
    determinism => "determinism",
    unstable_step => "unstable-step",
    pp_sphere_collision => "pp-sphere-collision",
    pp_minimax_brute_force => "pp-minimax-brute-force",
    pp_solver_failures => "pp-solver-failures",
}
