//! Geometry of a contact between two potential particles
//! (docs/physics.md#potential-particle-contact): the minimax point `x*` of `max(f_A, f_B)`,
//! the normal from the two gradients there, and the overlap as the length of the chord
//! through `x*` along the normal between the two surfaces (each end a bracketed root of a
//! convex function of one variable).

use super::minimax::{Minimax, NotConverged, Potential, Solver, Start, minimise_max_by};
use super::placed::Placed;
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

/// Detects the contact of `a` and `b`, starting `solver` at `start`. The Newton solver
/// works on the particles placed in the world (`Placed`: faces turned once, the chord's
/// ends exact); the interior-point solver, and the Newton solver for shapes of more faces
/// than a placed particle holds, on the posed particles.
pub fn detect(
    a: &Posed,
    b: &Posed,
    start: Start,
    solver: Solver,
) -> Result<Detection, NotConverged> {
    let scale = a.shape.big_r.min(b.shape.big_r);
    let reach = 2.0 * (a.shape.big_r + b.shape.big_r);
    if solver == Solver::Newton
        && let (Some(pa), Some(pb)) = (Placed::of(a), Placed::of(b))
    {
        return detect_with(&pa, &pb, start, (solver, scale), |p, x, dir| {
            p.ray_exit(x, dir)
        });
    }
    detect_with(a, b, start, (solver, scale), |p, x, dir| {
        exit_distance(p, x, dir, reach)
    })
}

/// The detection on either form of the particles: the minimax point, the normal from the
/// two gradients there, the chord's ends by `exit`.
fn detect_with<P: Potential>(
    a: &P,
    b: &P,
    start: Start,
    (solver, scale): (Solver, f64),
    exit: impl Fn(&P, &Vector3<f64>, &Vector3<f64>) -> f64,
) -> Result<Detection, NotConverged> {
    let minimax = minimise_max_by(solver, a, b, start, scale)?;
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
    let (s_a, s_b) = (exit(a, &x, &normal), exit(b, &x, &(-normal)));
    Ok(Detection {
        minimax,
        touch: Some(ContactGeometry {
            normal,
            overlap: s_a + s_b,
            point: x + normal * (0.5 * (s_a - s_b)),
        }),
    })
}

/// Distance from `x` (inside) to the surface of `p` along the unit `dir`: exactly with the
/// Newton solver (for a shape a placed particle holds), by bracketed roots (within `reach`
/// or doubling it) otherwise.
pub fn chord_end(
    solver: Solver,
    p: &Posed,
    x: &Vector3<f64>,
    dir: &Vector3<f64>,
    reach: f64,
) -> f64 {
    match (solver == Solver::Newton).then(|| Placed::of(p)).flatten() {
        Some(placed) => placed.ray_exit(x, dir),
        None => exit_distance(p, x, dir, reach),
    }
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
