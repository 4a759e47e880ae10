//! A contact as seen from outside the kernel (measurements, stress, the views of tests).

use nalgebra::Vector3;

/// A touching contact as seen from outside the kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactView {
    /// Body index of the first partner.
    pub body_a: usize,
    pub member_a: u32,
    /// The other partner.
    pub other: Partner,
    pub point: Vector3<f64>,
    /// Force on `body_a`, N.
    pub force_on_a: Vector3<f64>,
    pub overlap: f64,
    pub normal_force: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Partner {
    Body { index: usize, member: u32 },
    Wall(usize),
}
