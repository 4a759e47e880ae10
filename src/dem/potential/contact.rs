//! Geometry of a contact between two potential particles
//! (docs/physics.md#potential-particle-contact): the minimax point `x*` of `max(f_A, f_B)`,
//! the normal from the two gradients there, and the overlap as the length of the chord
//! through `x*` along the normal between the two surfaces (each end a bracketed root of a
//! convex function of one variable).

use super::minimax::{Minimax, NotConverged, Potential, Start, minimise_max};
use super::shape::{Posed, bracketed_root};
use crate::dem::contact::ContactGeometry;
use nalgebra::Vector3;

/// What detection found between two particles.
#[derive(Clone, Copy, Debug)]
pub struct Detection {
    pub minimax: Minimax,
    /// `None` when `max(f_A, f_B) >= 0` at the optimum: the particles are apart.
    pub touch: Option<ContactGeometry>,
}

/// Detects the contact of `a` and `b`, starting the solver at `start`.
pub fn detect(a: &Posed, b: &Posed, start: Start) -> Result<Detection, NotConverged> {
    let scale = a.shape.big_r.min(b.shape.big_r);
    let minimax = minimise_max(a, b, start, scale)?;
    if minimax.value >= 0.0 {
        return Ok(Detection {
            minimax,
            touch: None,
        });
    }
    let x = minimax.point;
    let (ga, gb) = (a.eval(&x).grad, b.eval(&x).grad);
    // At the optimum the gradients are opposite; their normalised difference averages the
    // small misalignment the solver's tolerance leaves.
    let normal = (ga / ga.norm() - gb / gb.norm()).normalize();
    let reach = 2.0 * (a.shape.big_r + b.shape.big_r);
    let s_a = exit_distance(a, &x, &normal, reach);
    let s_b = exit_distance(b, &x, &(-normal), reach);
    Ok(Detection {
        minimax,
        touch: Some(ContactGeometry {
            normal,
            overlap: s_a + s_b,
            point: x + normal * (0.5 * (s_a - s_b)),
        }),
    })
}

/// Distance from `x` (inside, `f(x) < 0`) to the surface of `p` along the unit `dir`.
pub fn exit_distance(p: &impl Potential, x: &Vector3<f64>, dir: &Vector3<f64>, reach: f64) -> f64 {
    let mut hi = reach;
    while p.value(&(x + dir * hi)) < 0.0 {
        hi *= 2.0;
    }
    bracketed_root(
        |s| {
            let e = p.eval(&(x + dir * s));
            (e.f, e.grad.dot(dir))
        },
        0.0,
        hi,
    )
}
