//! Hertz–Mindlin (no slip), as LIGGGHTS' `model hertz tangential history` defines it
//! (docs/physics.md#hertz-mindlin): normal stiffness `4/3 E* a` and tangential `8 G* a` with
//! `a = sqrt(R* u_n)`, dashpots from the restitution coefficient, the tangential spring capped
//! at `mu F_n`.

use super::law::{Law, Local};
use super::linear::DampingRecipe;
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// One material's elastic constants.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Elastic {
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    pub poisson_ratio: f64,
}

impl Elastic {
    /// Shear modulus `E / (2 (1 + nu))`, Pa.
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Checks both constants; `name` prefixes the field in the message.
    pub fn validate(&self, name: &str) -> Result<(), String> {
        let e = self.youngs_modulus;
        if !(e.is_finite() && e > 0.0) {
            return Err(format!(
                "{name}.youngs_modulus must be a positive number of Pa, got {e}"
            ));
        }
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > -1.0 && nu < 0.5) {
            return Err(format!(
                "{name}.poisson_ratio must lie in (-1, 0.5), got {nu}"
            ));
        }
        Ok(())
    }

    /// The Rayleigh time of a sphere of radius `r` (m) and density `rho` (kg/m^3) of this
    /// material: `pi r sqrt(rho / G) / (0.1631 nu + 0.8766)`, s, the time a Rayleigh wave
    /// takes across it (the reference step of EDEM and LIGGGHTS users).
    pub fn rayleigh_time(&self, r: f64, rho: f64) -> f64 {
        std::f64::consts::PI * r * (rho / self.shear_modulus()).sqrt()
            / (0.1631 * self.poisson_ratio + 0.8766)
    }
}

/// The effective moduli of two materials in contact, Pa.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Moduli {
    /// `1 / E* = (1 - nu_a^2) / E_a + (1 - nu_b^2) / E_b`.
    pub e_star: f64,
    /// `1 / G* = 2 (2 - nu_a)(1 + nu_a) / E_a + 2 (2 - nu_b)(1 + nu_b) / E_b`.
    pub g_star: f64,
    /// The tangential dashpot over the normal one, `sqrt(S_t / S_n) = sqrt(4 G* / E*)`.
    tangent_damping: f64,
}

impl Moduli {
    pub fn of(a: &Elastic, b: &Elastic) -> Self {
        let compliance = |m: &Elastic| (1.0 - m.poisson_ratio.powi(2)) / m.youngs_modulus;
        let shear = |m: &Elastic| {
            2.0 * (2.0 - m.poisson_ratio) * (1.0 + m.poisson_ratio) / m.youngs_modulus
        };
        let e_star = 1.0 / (compliance(a) + compliance(b));
        let g_star = 1.0 / (shear(a) + shear(b));
        Self {
            e_star,
            g_star,
            tangent_damping: (4.0 * g_star / e_star).sqrt(),
        }
    }
}

/// The law's constants: the moduli of grain on grain and of grain on wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hertz {
    pub pair: Moduli,
    pub wall: Moduli,
}

impl Hertz {
    pub fn new(grain: &Elastic, wall: &Elastic) -> Self {
        Self {
            pair: Moduli::of(grain, grain),
            wall: Moduli::of(grain, wall),
        }
    }

    /// The damping a contact draws with restitution `e` and reduced mass `m_eff` (kg) by
    /// `recipe`: `eta sqrt(4/3 E* m_eff)`, so that the normal dashpot at overlap `u` is this
    /// times `a^{1/2} = (R* u)^{1/4}` and the force `K u^{3/2} + eta sqrt(m K) u^{1/4} du/dt`
    /// with `K = 4/3 E* sqrt(R*)` ([`damping_for_restitution`] gives `eta`).
    pub fn damping(&self, wall: bool, e: f64, m_eff: f64, recipe: DampingRecipe) -> f64 {
        let m = if wall { &self.wall } else { &self.pair };
        damping_for_restitution(e, recipe) * (4.0 / 3.0 * m.e_star * m_eff).sqrt()
    }
}

/// The dimensionless damping `eta` of `F = K u^{3/2} + eta sqrt(m K) u^{1/4} du/dt` that
/// gives restitution `e`: by `Ratio`, LIGGGHTS' (and EDEM's) `gamma_n = -2 sqrt(5/6) beta
/// sqrt(S_n m*)`, which is `eta = sqrt(5) |beta|` with `beta = ln e / sqrt(ln^2 e + pi^2)`;
/// by `Exact`, the `eta` whose impact, the force cut at zero, rebounds at `e` (the
/// restitution of this law depends on `eta` alone, not on the speed), from a table of
/// [`restitution_of_damping`].
pub fn damping_for_restitution(e: f64, recipe: DampingRecipe) -> f64 {
    // The linear law's damping ratio is |beta|, and its check of `e` is this one's.
    let beta = super::linear::damping_for_restitution(e, DampingRecipe::Ratio);
    match recipe {
        _ if e >= 1.0 => 0.0,
        DampingRecipe::Ratio => 5.0f64.sqrt() * beta,
        DampingRecipe::Exact => invert(e),
    }
}

/// The table's dampings, steps of 0.01 up to `ETA_MAX`, where the restitution is 0.0047
/// (a restitution below it takes the last damping).
const ETA_STEPS: usize = 1600;
const ETA_MAX: f64 = 16.0;

/// `eta` for `e` by linear interpolation in the table of `(eta, e(eta))`, `e(eta)` falling
/// from 1; beyond the table's end, its last damping.
fn invert(e: f64) -> f64 {
    static TABLE: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    let t = TABLE.get_or_init(|| {
        (0..=ETA_STEPS)
            .map(|k| {
                let eta = ETA_MAX * k as f64 / ETA_STEPS as f64;
                (eta, restitution_of_damping(eta))
            })
            .collect()
    });
    // The first entry whose restitution is at or below e.
    let k = t.partition_point(|&(_, ek)| ek > e);
    if k == 0 {
        return 0.0;
    }
    if k == t.len() {
        return t[k - 1].0;
    }
    let ((a, ea), (b, eb)) = (t[k - 1], t[k]);
    a + (b - a) * (ea - e) / (ea - eb)
}

/// The restitution of `u'' = -max(0, u^{3/2} + eta u^{1/4} u')`, `u(0) = 0`, `u'(0) = 1`
/// (the Hertz impact with its dashpot, in units of its own overlap and time): the speed
/// at which the force falls to zero on the way out, when the bodies part.
pub fn restitution_of_damping(eta: f64) -> f64 {
    impact_restitution(eta, true)
}

/// The dimensionless impact's restitution, its force cut at zero (`cut`) or allowed to
/// pull until the overlap is gone. Fourth-order Runge–Kutta at a step of 1/4000 of the
/// undamped contact time (about 3.2 units).
fn impact_restitution(eta: f64, cut: bool) -> f64 {
    if eta <= 0.0 {
        return 1.0;
    }
    let force = |u: f64, v: f64| {
        let u = u.max(0.0);
        u.powf(1.5) + eta * u.powf(0.25) * v
    };
    let accel = |u: f64, v: f64| {
        let f = force(u, v);
        -(if cut { f.max(0.0) } else { f })
    };
    let h = 8e-4;
    let (mut u, mut v) = (0.0f64, 1.0f64);
    for _ in 0..200_000 {
        let (k1u, k1v) = (v, accel(u, v));
        let (k2u, k2v) = (
            v + 0.5 * h * k1v,
            accel(u + 0.5 * h * k1u, v + 0.5 * h * k1v),
        );
        let (k3u, k3v) = (
            v + 0.5 * h * k2v,
            accel(u + 0.5 * h * k2u, v + 0.5 * h * k2v),
        );
        let (k4u, k4v) = (v + h * k3v, accel(u + h * k3u, v + h * k3v));
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        // Parted: back at zero overlap, or (cut) on the way out with no force left, the
        // dashpot's pull cancelling the spring.
        if v < 0.0 && (u <= 0.0 || (cut && force(u, v) <= 0.0)) {
            return -v;
        }
    }
    0.0
}

impl Hertz {
    /// The duration of the shorter undamped impact of a grain of mass `m` (kg) whose
    /// smallest contact radius is `r` (m) landing at speed `v` (m/s) on a wall or on an equal
    /// grain at rest: Hertz's `2.8683 (m*^2 / (R* E*^2 v))^{1/5}`, `m* = m` and `R* = r` on
    /// the wall, `m / 2` and `r / 2` on the grain.
    pub fn shortest_contact(&self, m: f64, r: f64, v: f64) -> f64 {
        let t = |m: f64, r: f64, e: f64| 2.8683 * (m * m / (r * e * e * v)).powf(0.2);
        t(m, r, self.wall.e_star).min(t(0.5 * m, 0.5 * r, self.pair.e_star))
    }
}

impl Law for Hertz {
    #[inline(always)]
    fn local(&self, wall: bool, cn: f64, un: f64, r_eff: f64) -> Local {
        let m = if wall { &self.wall } else { &self.pair };
        let a = (r_eff * un).sqrt();
        let cn = cn * a.sqrt();
        Local {
            kn: 4.0 / 3.0 * m.e_star * a,
            kt: 8.0 * m.g_star * a,
            cn,
            ct: cn * m.tangent_damping,
        }
    }

    #[inline(always)]
    fn damps_tangent(&self) -> bool {
        true
    }

    #[inline(always)]
    fn normal_energy_factor(&self) -> f64 {
        0.4
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Glass on glass (E 48 GPa, nu 0.2): E* = E / (2 (1 - nu^2)) = 25 GPa and
    /// G* = E / (4 (2 - nu)(1 + nu)) = 5.556 GPa, exact to rounding.
    #[test]
    fn moduli_of_one_material_on_itself() {
        let glass = Elastic {
            youngs_modulus: 4.8e10,
            poisson_ratio: 0.2,
        };
        let m = Moduli::of(&glass, &glass);
        assert!((m.e_star / 2.5e10 - 1.0).abs() < 1e-14);
        assert!((m.g_star / (4.8e10 / (4.0 * 1.8 * 1.2)) - 1.0).abs() < 1e-14);
        // 2 mm glass at 2800 kg/m^3: pi r sqrt(rho/G) / (0.1631 nu + 0.8766), G = 20 GPa.
        let t = glass.rayleigh_time(2e-3, 2800.0);
        let expected = std::f64::consts::PI * 2e-3 * (2800.0f64 / 2e10).sqrt() / 0.90922;
        assert!((t / expected - 1.0).abs() < 1e-14);
    }

    /// The restitution falls from 1 with the damping, and the table gives back each
    /// damping's restitution: the recipe's `eta` for e rebounds at e within 2e-4 (the
    /// table's linear interpolation over steps of 0.01 in eta).
    #[test]
    fn the_exact_recipe_inverts_the_restitution() {
        assert_eq!(restitution_of_damping(0.0), 1.0);
        let mut last = 1.0;
        for k in 1..40 {
            let e = restitution_of_damping(0.1 * k as f64);
            assert!(e < last && e > 0.0, "{k}: {e}");
            last = e;
        }
        for e in [0.01, 0.05, 0.2, 0.4, 0.6, 0.8, 0.95, 0.99] {
            let eta = damping_for_restitution(e, DampingRecipe::Exact);
            let back = restitution_of_damping(eta);
            assert!((back - e).abs() < 2e-4, "e {e}: eta {eta} gives {back}");
        }
        // LIGGGHTS' coefficient damps less than the exact one at low restitution when the
        // force is cut at zero.
        let ratio = damping_for_restitution(0.2, DampingRecipe::Ratio);
        assert!(restitution_of_damping(ratio) > 0.3);
    }

    /// Tsuji, Tanaka & Ishida (1992, Powder Technol. 71:239) fitted the damping of this
    /// law, the force allowed to pull, as a polynomial `alpha(e)`, which LAMMPS' `damping
    /// tsuji` applies as `eta = sqrt(2) alpha` in this form. The integration without the
    /// cut gives back `e` within 2e-3 (the fit's own accuracy) at that damping: an
    /// independent check of the integration the exact recipe inverts.
    #[test]
    fn the_impact_without_the_cut_matches_tsujis_fit() {
        let alpha = |e: f64| {
            1.2728 - 4.2783 * e + 11.087 * e.powi(2) - 22.348 * e.powi(3) + 27.467 * e.powi(4)
                - 18.022 * e.powi(5)
                + 4.8218 * e.powi(6)
        };
        for e in [0.2, 0.4, 0.6, 0.8, 0.9] {
            let back = impact_restitution(2.0f64.sqrt() * alpha(e), false);
            assert!((back - e).abs() < 2e-3, "e {e}: {back}");
        }
    }

    #[test]
    fn constants_outside_their_ranges_are_refused_by_name() {
        let bad = |e: f64, nu: f64| {
            Elastic {
                youngs_modulus: e,
                poisson_ratio: nu,
            }
            .validate("contact.grain")
        };
        assert!(bad(1e7, 0.3).is_ok());
        assert!(bad(1e7, -0.99).is_ok());
        for (e, nu, field) in [
            (0.0, 0.3, "youngs_modulus"),
            (-1.0, 0.3, "youngs_modulus"),
            (f64::NAN, 0.3, "youngs_modulus"),
            (1e7, 0.5, "poisson_ratio"),
            (1e7, -1.0, "poisson_ratio"),
            (1e7, f64::INFINITY, "poisson_ratio"),
        ] {
            let err = bad(e, nu).unwrap_err();
            assert!(err.contains(&format!("contact.grain.{field}")), "{err}");
        }
    }
}
