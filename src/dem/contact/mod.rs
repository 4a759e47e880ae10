//! The contact pipeline every pair of shapes goes through (ARCHITECTURE.md, the kernel's
//! step): a geometry function per kind of pair gives the same [`ContactGeometry`] (normal,
//! overlap, point) — sphere–sphere and sphere–wall here, potential particle pairs and
//! walls in `potential` —, the one evaluation ([`evaluate`]) turns it and the partners'
//! motion into a force and what it dissipated by the law ([`linear`], its properties drawn
//! by [`material`]), each contact store keeps that output, and the one gather
//! ([`gather`]) sums a body's outputs in a fixed order. A contact is named by its
//! [`ContactId`]; outside the kernel it is seen as a [`ContactView`].

pub mod distribution;
pub(crate) mod evaluate;
pub(crate) mod gather;
pub mod geometry;
pub mod hertz;
pub mod id;
pub mod law;
pub mod linear;
pub(crate) mod list;
pub mod material;
pub(crate) mod slots;
pub mod view;

pub use geometry::ContactGeometry;
pub use id::ContactId;
pub use view::{ContactView, Partner};

use crate::codec::{Reader, Writer};
use nalgebra::Vector3;

/// What a contact's law leaves for the gather.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ContactOut {
    /// Force on the partner that takes it as it is (the second body of a pair, the body of
    /// a wall contact), N.
    pub force: Vector3<f64>,
    pub point: Vector3<f64>,
}

impl ContactOut {
    /// As words of a saved world: the force, then the point.
    pub(crate) fn write(&self, w: &mut Writer) {
        w.vec3(&self.force);
        w.vec3(&self.point);
    }

    pub(crate) fn read(r: &mut Reader) -> Result<Self, String> {
        Ok(Self {
            force: r.vec3()?,
            point: r.vec3()?,
        })
    }
}

/// The output of a pair apart: no force (at a finite point, so that its torque is zero).
pub(crate) const NO_FORCE: ContactOut = ContactOut {
    force: Vector3::new(0.0, 0.0, 0.0),
    point: Vector3::new(0.0, 0.0, 0.0),
};
