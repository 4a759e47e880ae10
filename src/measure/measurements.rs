//! Every measurement of one state, each with its own wall time, as a run stores them.

use super::aor::{
    LinearFit, QuadraticFit, ScanEntry, Window, linear_fit, quadratic_fit, scan_x_max,
};
use super::coordination::coordination;
use super::error::MeasureError;
use super::jgs::jgs_angle_deg;
use super::settings::{MeasureSettings, StateKind};
use super::snapshot::{Device, Snapshot};
use super::stress::{phi_mob_deg, stress_state};
use super::subvolume::{SubVolumeShape, subvolume_void_ratio};
use super::surface::{outer_surface, x_tilde_box};
use super::tetrahedra::tetrahedra_void_ratio;
use super::void_ratio::reference_void_ratio;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::time::Instant;

/// The measured quantities of a run (docs/physics.md#measurements). `measure_heap` fills
/// the `*_initial` fields for an initial sample and the others for a final heap;
/// [`Measurements::merged`] joins the two. A method that fails leaves its fields `None` and
/// says why in `errors`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Measurements {
    /// Linear-fit angle of repose, degrees.
    pub aor_deg: Option<f64>,
    /// `StD(alpha)`, degrees.
    pub aor_std_deg: Option<f64>,
    /// The whole linear fit (`a1`, `b1`, `StD(a1)`, points).
    pub aor_linear: Option<LinearFit>,
    pub aor_quad: Option<QuadraticFit>,
    /// The fit window `[x~_min, x~_max]`, m.
    pub aor_window: Option<Window>,
    /// The angle against `x~_max / x~_box`.
    pub aor_scan: Vec<ScanEntry>,
    pub aor_jgs_deg: Option<f64>,
    /// Points of the outer surface.
    pub surface_points: Option<usize>,
    /// The outer surface's points `(x~, y~)`, m, that the fits take (the heap's profile).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub aor_profile: Vec<[f64; 2]>,
    /// Sub-volume method on the initial sample (box sub-volume).
    pub void_ratio_initial: Option<f64>,
    /// Reference (bounding-box) method, box-shaped (plane-strain) initial samples only.
    pub void_ratio_initial_reference: Option<f64>,
    pub void_ratio_initial_tet: Option<f64>,
    /// Sub-volume method on the heap (half-parallelepiped or cone).
    pub void_ratio_final: Option<f64>,
    pub void_ratio_final_tet: Option<f64>,
    pub coordination_initial: Option<f64>,
    pub coordination_initial_pairs: Option<f64>,
    pub coordination_initial_no_rattlers: Option<f64>,
    pub coordination_final: Option<f64>,
    /// Each touching pair of grains once.
    pub coordination_final_pairs: Option<f64>,
    pub coordination_final_no_rattlers: Option<f64>,
    pub rattlers_final: Option<usize>,
    /// `sigma` (tension positive), Pa.
    pub stress_tensor_pa: Option<[[f64; 3]; 3]>,
    /// `p = tr(-sigma)/3`, Pa.
    pub mean_stress_pa: Option<f64>,
    /// Principal values of `-sigma`, largest first, Pa.
    pub principal_stresses_pa: Option<[f64; 3]>,
    pub phi_mob_deg: Option<f64>,
    /// Error of each failed method, keyed `"<state>.<method>"`.
    pub errors: BTreeMap<String, String>,
    /// Wall time of each method, seconds, keyed `"<state>.<method>"`.
    pub wall_time_s: BTreeMap<String, f64>,
}

/// Runs one method, recording its wall time, and its error if it fails.
struct Recorder<'a> {
    state: &'static str,
    out: &'a mut Measurements,
}

impl Recorder<'_> {
    fn run<T>(&mut self, method: &str, f: impl FnOnce() -> Result<T, MeasureError>) -> Option<T> {
        let start = Instant::now();
        let result = f();
        let key = format!("{}.{method}", self.state);
        self.out
            .wall_time_s
            .insert(key.clone(), start.elapsed().as_secs_f64());
        result
            .map_err(|e| self.out.errors.insert(key, e.to_string()))
            .ok()
    }
}

/// Measures one state with the given settings.
pub fn measure_heap(
    snapshot: &Snapshot,
    settings: &MeasureSettings,
    kind: StateKind,
) -> Measurements {
    let mut out = Measurements::default();
    match kind {
        StateKind::Initial => measure_initial(snapshot, settings, &mut out),
        StateKind::Final => measure_final(snapshot, settings, &mut out),
    }
    out
}

/// The tetrahedra method, or an error that says it was not asked for.
fn tetrahedra_if_asked(
    bodies: &[super::snapshot::Body],
    settings: &MeasureSettings,
) -> Result<super::tetrahedra::TetrahedraResult, MeasureError> {
    if !settings.tetrahedra {
        return Err(MeasureError::Undefined {
            what: "tetrahedra void ratio",
            reason: "not asked for (measure.tetrahedra is false)".into(),
        });
    }
    tetrahedra_void_ratio(bodies, settings.tet_n_mc, settings.seed)
}

fn measure_initial(snapshot: &Snapshot, settings: &MeasureSettings, out: &mut Measurements) {
    let mut rec = Recorder {
        state: "initial",
        out,
    };
    let bodies = &snapshot.bodies;
    let reference = rec.run("void_ratio_reference", || match snapshot.device {
        Device::PlaneStrain { .. } => reference_void_ratio(bodies),
        Device::Axisymmetric { .. } => Err(MeasureError::Undefined {
            what: "reference void ratio",
            reason: "it is for box-shaped samples; the axisymmetric sample is a cylinder".into(),
        }),
    });
    let sub = rec.run("void_ratio_subvolume", || {
        subvolume_void_ratio(
            bodies,
            SubVolumeShape::Box,
            settings.subvolume_c,
            settings.n_mc,
            settings.seed,
        )
    });
    let tet = rec.run("void_ratio_tet", || tetrahedra_if_asked(bodies, settings));
    let z = rec.run("coordination", || coordination(snapshot));
    out.void_ratio_initial_reference = reference;
    out.void_ratio_initial = sub.map(|s| s.void_ratio);
    out.void_ratio_initial_tet = tet.map(|t| t.void_ratio);
    out.coordination_initial = z.as_ref().map(|z| z.z);
    out.coordination_initial_pairs = z.as_ref().map(|z| z.z_pairs);
    out.coordination_initial_no_rattlers = z.and_then(|z| z.z_no_rattlers);
}

fn measure_final(snapshot: &Snapshot, settings: &MeasureSettings, out: &mut Measurements) {
    let mut rec = Recorder {
        state: "final",
        out,
    };
    let bodies = &snapshot.bodies;
    let x_box = x_tilde_box(&snapshot.device);
    let window = Window {
        x_min: settings.x_min_clump_diameters * snapshot.grain_diameter,
        x_max: settings.x_max_frac * x_box,
    };
    let surface = rec.run("surface", || Ok(outer_surface(snapshot)));
    let points: Vec<(f64, f64)> = surface
        .iter()
        .flatten()
        .map(|p| (p.x_tilde, p.y_tilde))
        .collect();
    let linear = rec.run("aor_linear", || linear_fit(&points, window));
    let quad = rec.run("aor_quad", || quadratic_fit(&points, window));
    let scan = rec.run("aor_scan", || {
        Ok(scan_x_max(
            &points,
            window.x_min,
            x_box,
            &settings.scan_fractions,
        ))
    });
    let jgs = rec.run("aor_jgs", || {
        jgs_angle_deg(snapshot, settings.jgs_directions)
    });
    let shape = SubVolumeShape::for_state(&snapshot.device, StateKind::Final);
    let sub = rec.run("void_ratio_subvolume", || {
        subvolume_void_ratio(
            bodies,
            shape,
            settings.subvolume_c,
            settings.n_mc,
            settings.seed,
        )
    });
    let tet = rec.run("void_ratio_tet", || tetrahedra_if_asked(bodies, settings));
    let z = rec.run("coordination", || coordination(snapshot));
    let stress = rec.run("stress", || stress_state(snapshot));
    let phi = stress
        .as_ref()
        .and_then(|s| rec.run("phi_mob", || phi_mob_deg(s.principal[0], s.principal[2])));

    out.surface_points = surface.map(|s| s.len());
    out.aor_profile = points.iter().map(|&(x, y)| [x, y]).collect();
    out.aor_deg = linear.as_ref().map(|f| f.alpha_deg);
    out.aor_std_deg = linear.as_ref().map(|f| f.std_alpha_deg);
    out.aor_linear = linear;
    out.aor_quad = quad;
    out.aor_window = Some(window);
    out.aor_scan = scan.unwrap_or_default();
    out.aor_jgs_deg = jgs;
    out.void_ratio_final = sub.map(|s| s.void_ratio);
    out.void_ratio_final_tet = tet.map(|t| t.void_ratio);
    out.coordination_final = z.as_ref().map(|z| z.z);
    out.coordination_final_pairs = z.as_ref().map(|z| z.z_pairs);
    out.coordination_final_no_rattlers = z.as_ref().and_then(|z| z.z_no_rattlers);
    out.rattlers_final = z.map(|z| z.rattlers);
    out.stress_tensor_pa = stress.as_ref().map(|s| s.sigma);
    out.mean_stress_pa = stress.as_ref().map(|s| s.mean_stress);
    out.principal_stresses_pa = stress.map(|s| s.principal);
    out.phi_mob_deg = phi;
}

impl Measurements {
    /// The fields of `self`, completed by those of `other` (e.g. an initial and a final
    /// measurement of one run); `self` wins where both have a value.
    pub fn merged(self, other: Measurements) -> Measurements {
        let mut errors = other.errors;
        errors.extend(self.errors);
        let mut wall_time_s = other.wall_time_s;
        wall_time_s.extend(self.wall_time_s);
        Measurements {
            aor_deg: self.aor_deg.or(other.aor_deg),
            aor_std_deg: self.aor_std_deg.or(other.aor_std_deg),
            aor_linear: self.aor_linear.or(other.aor_linear),
            aor_quad: self.aor_quad.or(other.aor_quad),
            aor_window: self.aor_window.or(other.aor_window),
            aor_scan: if self.aor_scan.is_empty() {
                other.aor_scan
            } else {
                self.aor_scan
            },
            aor_jgs_deg: self.aor_jgs_deg.or(other.aor_jgs_deg),
            surface_points: self.surface_points.or(other.surface_points),
            aor_profile: if self.aor_profile.is_empty() {
                other.aor_profile
            } else {
                self.aor_profile
            },
            void_ratio_initial: self.void_ratio_initial.or(other.void_ratio_initial),
            void_ratio_initial_reference: self
                .void_ratio_initial_reference
                .or(other.void_ratio_initial_reference),
            void_ratio_initial_tet: self.void_ratio_initial_tet.or(other.void_ratio_initial_tet),
            void_ratio_final: self.void_ratio_final.or(other.void_ratio_final),
            void_ratio_final_tet: self.void_ratio_final_tet.or(other.void_ratio_final_tet),
            coordination_initial: self.coordination_initial.or(other.coordination_initial),
            coordination_initial_pairs: self
                .coordination_initial_pairs
                .or(other.coordination_initial_pairs),
            coordination_initial_no_rattlers: self
                .coordination_initial_no_rattlers
                .or(other.coordination_initial_no_rattlers),
            coordination_final: self.coordination_final.or(other.coordination_final),
            coordination_final_pairs: self
                .coordination_final_pairs
                .or(other.coordination_final_pairs),
            coordination_final_no_rattlers: self
                .coordination_final_no_rattlers
                .or(other.coordination_final_no_rattlers),
            rattlers_final: self.rattlers_final.or(other.rattlers_final),
            stress_tensor_pa: self.stress_tensor_pa.or(other.stress_tensor_pa),
            mean_stress_pa: self.mean_stress_pa.or(other.mean_stress_pa),
            principal_stresses_pa: self.principal_stresses_pa.or(other.principal_stresses_pa),
            phi_mob_deg: self.phi_mob_deg.or(other.phi_mob_deg),
            errors,
            wall_time_s,
        }
    }
}
