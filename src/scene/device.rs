//! The two devices of the study (docs/physics.md#devices) with their default lengths, and
//! the scaling of the container with the number of grains.

use serde::{Deserialize, Serialize};

/// Which device a run uses.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    Serialize,
    Deserialize,
    clap::ValueEnum,
    schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum DeviceKind {
    PlaneStrain,
    Axisymmetric,
}

impl DeviceKind {
    /// `N_part_ref`: the grain count the default lengths are given for.
    pub fn reference_count(self) -> usize {
        match self {
            Self::PlaneStrain => 2150,
            Self::Axisymmetric => 2468,
        }
    }

    /// `V_ref`, the moving wall's speed before the speed-up factor, m/s.
    pub fn reference_wall_speed(self) -> f64 {
        match self {
            Self::PlaneStrain => 4.3e-2,
            Self::Axisymmetric => 6.67e-4,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::PlaneStrain => "plane-strain",
            Self::Axisymmetric => "axisymmetric",
        }
    }
}

/// The device's lengths, m; a job may override any of them (`geometry`). Fields that do not
/// belong to the job's device are ignored and left out of the filled job.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Geometry {
    /// Plane strain: box length along the flow (the ridge is at `x = l_par`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub l_par: Option<f64>,
    /// Plane strain: box depth (not given by the study).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub w_par: Option<f64>,
    /// Plane strain: container height.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_par: Option<f64>,
    /// Plane strain: height of the fixed ridge under the moving plate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ridge_height: Option<f64>,
    /// Axisymmetric: radius of the base and of the cylinder.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub r_cyl: Option<f64>,
    /// Axisymmetric: initial height of the cylinder's top edge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub h_cyl: Option<f64>,
    /// Axisymmetric: height of the rim the cylinder stops at.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rim_height: Option<f64>,
    /// Most the moving wall may travel, m. Left out: the device's rule (the plate rises
    /// until it clears every grain, the cylinder goes down to the rim). `0` keeps the
    /// container closed (a control run: the sample stays a box).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wall_travel: Option<f64>,
    /// Fraction of the generation container's volume that the grains' circumscribed
    /// spheres fill in the initial random cloud (it sets the container's height).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cloud_fraction: Option<f64>,
    /// Plane strain: a grain is lost past `x > l_par + loss_margin` (default: `r_clump`,
    /// the study's rule; YADE's reference script uses 0.01 m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loss_margin: Option<f64>,
    /// Plane strain: how far the side walls reach past `x = l_par` in the run (default 0,
    /// the study's box; YADE's reference script's walls reach 0.01 m further).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side_wall_extension: Option<f64>,
    /// Plane strain: the ridge as a block this thick past `x = l_par` in the run (a top
    /// face with two live edges and a back face) instead of a thin plate with a live top
    /// edge (default: the plate; YADE's reference script's ridge is a 2 mm box).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ridge_thickness: Option<f64>,
}

/// Resolved lengths of one device, m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum DeviceGeometry {
    PlaneStrain {
        l_par: f64,
        w_par: f64,
        h_par: f64,
        ridge_height: f64,
        wall_travel: Option<f64>,
        cloud_fraction: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        loss_margin: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        side_wall_extension: Option<f64>,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ridge_thickness: Option<f64>,
    },
    Axisymmetric {
        r_cyl: f64,
        h_cyl: f64,
        rim_height: f64,
        wall_travel: Option<f64>,
        cloud_fraction: f64,
    },
}

/// Default random-cloud fraction: loose enough for random sequential placement to succeed
/// quickly, dense enough to keep the fall short.
pub const DEFAULT_CLOUD_FRACTION: f64 = 0.2;

impl DeviceGeometry {
    /// The study's lengths, the container's scaled by `(n_part / N_ref)^(1/3)` (not the ridge
    /// or the rim), then the overrides.
    pub fn resolve(kind: DeviceKind, n_part: usize, o: &Geometry) -> Self {
        Self::resolve_scaled(kind, n_part as f64 / kind.reference_count() as f64, o)
    }

    /// The lengths scaled by the cube root of `volume_ratio`, the sample's solid volume
    /// over the reference sample's.
    pub fn resolve_scaled(kind: DeviceKind, volume_ratio: f64, o: &Geometry) -> Self {
        let s = volume_ratio.cbrt();
        let cloud_fraction = o.cloud_fraction.unwrap_or(DEFAULT_CLOUD_FRACTION);
        match kind {
            DeviceKind::PlaneStrain => Self::PlaneStrain {
                l_par: o.l_par.unwrap_or(0.10 * s),
                w_par: o.w_par.unwrap_or(0.10 * s),
                h_par: o.h_par.unwrap_or(0.19 * s),
                ridge_height: o.ridge_height.unwrap_or(0.005),
                wall_travel: o.wall_travel,
                cloud_fraction,
                loss_margin: o.loss_margin,
                side_wall_extension: o.side_wall_extension,
                ridge_thickness: o.ridge_thickness,
            },
            DeviceKind::Axisymmetric => Self::Axisymmetric {
                r_cyl: o.r_cyl.unwrap_or(0.08 * s),
                h_cyl: o.h_cyl.unwrap_or(0.09 * s),
                rim_height: o.rim_height.unwrap_or(0.01),
                wall_travel: o.wall_travel,
                cloud_fraction,
            },
        }
    }

    pub fn kind(&self) -> DeviceKind {
        match self {
            Self::PlaneStrain { .. } => DeviceKind::PlaneStrain,
            Self::Axisymmetric { .. } => DeviceKind::Axisymmetric,
        }
    }

    /// The overrides block that reproduces these lengths (the filled job's `geometry`).
    pub fn as_overrides(&self) -> Geometry {
        match *self {
            Self::PlaneStrain {
                l_par,
                w_par,
                h_par,
                ridge_height,
                wall_travel,
                cloud_fraction,
                loss_margin,
                side_wall_extension,
                ridge_thickness,
            } => Geometry {
                l_par: Some(l_par),
                w_par: Some(w_par),
                h_par: Some(h_par),
                ridge_height: Some(ridge_height),
                wall_travel,
                cloud_fraction: Some(cloud_fraction),
                loss_margin,
                side_wall_extension,
                ridge_thickness,
                ..Geometry::default()
            },
            Self::Axisymmetric {
                r_cyl,
                h_cyl,
                rim_height,
                wall_travel,
                cloud_fraction,
            } => Geometry {
                r_cyl: Some(r_cyl),
                h_cyl: Some(h_cyl),
                rim_height: Some(rim_height),
                wall_travel,
                cloud_fraction: Some(cloud_fraction),
                ..Geometry::default()
            },
        }
    }

    /// Every length with its name, for validation.
    pub fn named_lengths(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Self::PlaneStrain {
                l_par,
                w_par,
                h_par,
                ridge_height,
                ..
            } => vec![
                ("l_par", l_par),
                ("w_par", w_par),
                ("h_par", h_par),
                ("ridge_height", ridge_height),
            ],
            Self::Axisymmetric {
                r_cyl,
                h_cyl,
                rim_height,
                ..
            } => vec![
                ("r_cyl", r_cyl),
                ("h_cyl", h_cyl),
                ("rim_height", rim_height),
            ],
        }
    }

    pub fn wall_travel(&self) -> Option<f64> {
        match *self {
            Self::PlaneStrain { wall_travel, .. } | Self::Axisymmetric { wall_travel, .. } => {
                wall_travel
            }
        }
    }

    /// The most the moving wall travels in the collapse, m: `wall_travel` where the job gives
    /// it, and the cylinder no further than down to the rim; the plate rises until it clears
    /// every grain, which has no bound here.
    pub fn max_wall_travel(&self) -> f64 {
        let device = match *self {
            Self::PlaneStrain { .. } => f64::INFINITY,
            Self::Axisymmetric {
                h_cyl, rim_height, ..
            } => h_cyl - rim_height,
        };
        self.wall_travel().unwrap_or(f64::INFINITY).min(device)
    }

    pub fn cloud_fraction(&self) -> f64 {
        match *self {
            Self::PlaneStrain { cloud_fraction, .. }
            | Self::Axisymmetric { cloud_fraction, .. } => cloud_fraction,
        }
    }

    /// Floor area of the container, m^2.
    pub fn base_area(&self) -> f64 {
        match *self {
            Self::PlaneStrain { l_par, w_par, .. } => l_par * w_par,
            Self::Axisymmetric { r_cyl, .. } => std::f64::consts::PI * r_cyl * r_cyl,
        }
    }

    /// Height of the real container (what the sample is cut to after generation).
    pub fn container_height(&self) -> f64 {
        match *self {
            Self::PlaneStrain { h_par, .. } => h_par,
            Self::Axisymmetric { h_cyl, .. } => h_cyl,
        }
    }

    /// The device as the measurements see it.
    pub fn measure_device(&self) -> crate::measure::snapshot::Device {
        use crate::measure::snapshot::Device;
        match *self {
            Self::PlaneStrain {
                l_par,
                w_par,
                h_par,
                ridge_height,
                ..
            } => Device::PlaneStrain {
                l_par,
                w_par,
                h_par,
                ridge_height,
            },
            Self::Axisymmetric {
                r_cyl,
                h_cyl,
                rim_height,
                ..
            } => Device::Axisymmetric {
                r_cyl,
                h_cyl,
                rim_height,
            },
        }
    }
}
