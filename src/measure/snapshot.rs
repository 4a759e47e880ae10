//! A plain, kernel-independent picture of a state: what every measurement works on.
//!
//! The kernel (`dem`) and the run code build one of these; the measurement methods
//! only read it, so each method can be tested on synthetic data whose answer is known.

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

/// The container the state sits in, with the lengths the measurements need.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Device {
    /// Box `x in [0, l_par]`, `y in [0, w_par]`, floor `z = 0`; the open side (ridge) is `x = l_par`.
    PlaneStrain {
        l_par: f64,
        w_par: f64,
        h_par: f64,
        ridge_height: f64,
    },
    /// Base disc of radius `r_cyl` at `z = 0` centred on `x = y = 0`; rim of height `rim_height`.
    Axisymmetric {
        r_cyl: f64,
        h_cyl: f64,
        rim_height: f64,
    },
}

/// A member sphere, in world coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    pub center: Point3<f64>,
    pub radius: f64,
}

/// A grain: a rigid clump of member spheres (one sphere for a plain sphere).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Stable identifier of the grain within its run.
    pub id: u32,
    /// Centre of mass.
    pub center: Point3<f64>,
    pub mass: f64,
    /// Volume of the union of the member spheres.
    pub volume: f64,
    pub spheres: Vec<Sphere>,
}

/// What a contact touches besides body `a`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Other {
    /// Index into `Snapshot::bodies`.
    Body(usize),
    /// Wall id (index into the scene's walls).
    Wall(u32),
}

/// One touching sphere pair (or sphere–wall pair). Two grains touching through two sphere
/// pairs appear as two contacts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Index into `Snapshot::bodies`.
    pub a: usize,
    pub b: Other,
    /// Contact point.
    pub point: Point3<f64>,
    /// Force exerted on body `a` by `b` (by the wall, for a wall contact), N.
    pub force_on_a: Vector3<f64>,
}

/// A state to measure: grains, contacts with their forces, and the device.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub device: Device,
    /// Gravity vector, m/s^2 (`(0, 0, -9.81)`).
    pub gravity: Vector3<f64>,
    /// Diameter of the circumscribed sphere of one grain (`d_clump`, 1e-2 m for the study).
    pub grain_diameter: f64,
    pub bodies: Vec<Body>,
    pub contacts: Vec<Contact>,
}
