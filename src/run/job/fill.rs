//! Filling a job's defaults and checking it: each check names the key at fault.

use super::{
    AXISYMMETRIC_FACTOR_LIMIT, DEFAULT_DT_FRACTION, Grain, GrainSpec, Job, Model, WallSpeedFactor,
    limits,
};
use crate::dem::DampingRecipe;
use crate::measure::MeasureSettings;
use crate::scene::walls::Release;
use crate::scene::{DeviceGeometry, DeviceKind, Geometry};

impl Job {
    /// The job with every default filled in and checked; also the warnings it deserves.
    pub fn filled(&self) -> Result<(Job, Vec<String>), String> {
        let mut warnings = Vec::new();
        let mut job = self.clone();
        job.fill_grain()?;
        job.fill_size_and_speeds(&mut warnings)?;
        job.fill_time_step(&mut warnings)?;
        job.fill_contact(&mut warnings)?;
        job.fill_geometry()?;
        job.check_rules()?;
        Ok((job, warnings))
    }

    /// The grain must resolve and be of the job's model; the model's own grain named
    /// explicitly is the default, left out so that the job's key is the default's.
    fn fill_grain(&mut self) -> Result<(), String> {
        Grain::resolve(self.grain.as_ref(), self.model)?;
        self.mix_checked()?;
        if matches!(&self.grain, Some(GrainSpec::BuiltIn(n)) if n == self.model.default_grain()) {
            self.grain = None;
        }
        Ok(())
    }

    /// `n_part` (the device's reference count by default), `rho` and the wall speed.
    fn fill_size_and_speeds(&mut self, warnings: &mut Vec<String>) -> Result<(), String> {
        let n_part = self.n_part.unwrap_or_else(|| self.reference_count());
        if n_part == 0 {
            return Err("n_part must be at least 1, got 0".into());
        }
        if n_part > limits::MAX_GRAINS {
            return Err(format!(
                "n_part {n_part} is above the largest sample this program runs, {} grains (about 3 GB of memory in the kernel alone)",
                limits::MAX_GRAINS
            ));
        }
        self.n_part = Some(n_part);
        let (rho_lo, rho_hi) = limits::RHO;
        if !(self.rho.is_finite() && self.rho >= rho_lo && self.rho <= rho_hi) {
            return Err(format!(
                "rho must lie in [{rho_lo}, {rho_hi:e}] kg/m^3, got {:?}",
                self.rho
            ));
        }
        match self.wall_speed_factor {
            WallSpeedFactor::Factor(f) if !(f.is_finite() && f > 0.0) => {
                return Err(format!(
                    "wall_speed_factor must be positive or \"instant\", got {f}"
                ));
            }
            WallSpeedFactor::Factor(f)
                if self.device == DeviceKind::Axisymmetric && f > AXISYMMETRIC_FACTOR_LIMIT =>
            {
                warnings.push(format!(
                    "wall_speed_factor {f} is above {AXISYMMETRIC_FACTOR_LIMIT}: the study found the axisymmetric AOR dropping sharply between 10 and 100"
                ));
            }
            _ => {}
        }
        Ok(())
    }

    /// `dt` or `dt_fraction` (by default [`DEFAULT_DT_FRACTION`]).
    fn fill_time_step(&mut self, warnings: &mut Vec<String>) -> Result<(), String> {
        match (self.dt, self.dt_fraction) {
            (Some(_), Some(_)) => {
                return Err("give dt or dt_fraction, not both".into());
            }
            (Some(dt), None) if !(dt.is_finite() && dt > 0.0) => {
                return Err(format!("dt must be positive, got {dt}"));
            }
            (None, Some(f)) if !(f.is_finite() && f > 0.0) => {
                return Err(format!("dt_fraction must be positive, got {f}"));
            }
            (None, None) => self.dt_fraction = Some(DEFAULT_DT_FRACTION),
            _ => {}
        }
        if let Some(f) = self.dt_fraction.filter(|&f| f > 1.0) {
            warnings.push(format!(
                "dt_fraction {f} is above 1: expect the kernel to stop the run as unstable"
            ));
        }
        Ok(())
    }

    /// The contact set, and the generation's friction (`phi_gen`, by default the mean of
    /// `phi_pp`; `phi_gen_wall`).
    fn fill_contact(&mut self, warnings: &mut Vec<String>) -> Result<(), String> {
        self.contact.validate()?;
        if self.model == Model::Potential && self.contact.damping != DampingRecipe::Ratio {
            warnings.push(
                "model \"potential\" with contact.damping \"exact\": the study's potential-particle runs use \"ratio\" (docs/physics.md#damping-recipes)".into(),
            );
        }
        let phi_gen = self.phi_gen.unwrap_or(self.contact.phi_pp.mean());
        if !(phi_gen.is_finite() && (0.0..90.0).contains(&phi_gen)) {
            return Err(format!(
                "phi_gen must lie in [0, 90) degrees, got {phi_gen}"
            ));
        }
        self.phi_gen = Some(phi_gen);
        if let Some(p) = self.phi_gen_wall
            && !(p.is_finite() && (0.0..90.0).contains(&p))
        {
            return Err(format!("phi_gen_wall must lie in [0, 90) degrees, got {p}"));
        }
        Ok(())
    }

    /// The grains of the reference sample: the device's count, or with `sizes` as many as
    /// have the solid volume of that many of the job's grains.
    fn reference_count(&self) -> usize {
        let n_ref = self.device.reference_count();
        if self.sizes.is_none() {
            return n_ref;
        }
        let grain = self.grain().volume();
        (n_ref as f64 * grain / self.mix().mean_volume()).round() as usize
    }

    /// The device's lengths for the filled `n_part`, as overrides: scaled by
    /// `(n_part / N_ref)^(1/3)`, with `sizes` by the cube root of the solid volume over the
    /// reference sample's (`N_ref` of the job's grain).
    fn fill_geometry(&mut self) -> Result<(), String> {
        reject_other_device_lengths(self.device, &self.geometry)?;
        let n_part = self.n_part.expect("filled above");
        let mean = self.mix().mean_volume();
        // A table of the grain alone has the grain's mean volume: it scales as without.
        let geometry = if self.sizes.is_some() && mean != self.grain().volume() {
            let solid = n_part as f64 * mean;
            let reference = self.device.reference_count() as f64 * self.grain().volume();
            DeviceGeometry::resolve_scaled(self.device, solid / reference, &self.geometry)
        } else {
            DeviceGeometry::resolve(self.device, n_part, &self.geometry)
        };
        validate_geometry(&geometry)?;
        self.geometry = geometry.as_overrides();
        Ok(())
    }

    /// The stopping, sleep, measurement and stability rules, and the step count they give.
    fn check_rules(&self) -> Result<(), String> {
        self.stop.validate()?;
        self.sleep.validate()?;
        if self.sleep.enabled && self.model == Model::Potential {
            return Err(
                "sleep.enabled is implemented for model \"clump\" only: potential-particle contacts cannot wake a sleeping grain yet".into(),
            );
        }
        if !self.contact.model.is_linear() && self.model == Model::Potential {
            return Err(format!(
                "contact.model \"{}\" is not defined for model \"potential\" (a potential particle has no contact radius for Hertz's springs yet): use \"linear\"",
                self.contact.model.name()
            ));
        }
        if !self.potential_solver.is_default() && self.model != Model::Potential {
            return Err(format!(
                "potential_solver {} applies to model \"potential\" only, the job's model is \"{}\"",
                serde_json::to_value(self.potential_solver).expect("plain data"),
                self.model.name()
            ));
        }
        validate_measure(&self.measure)?;
        self.stability.validate()?;
        self.check_step_count()
    }

    /// Refuses a filled job whose time limits, wall speed and step could need more than
    /// [`limits::MAX_STEPS`] steps: a tiny `dt` or wall speed, or an hour-long limit typed
    /// for a second.
    fn check_step_count(&self) -> Result<(), String> {
        let (dt, _) = self.time_step();
        // The plate clears every grain once it has risen the container's height.
        let g = self.device_geometry();
        let travel = g.max_wall_travel().min(g.container_height());
        let wall_time = match self.release() {
            Release::Speed(v) => travel / v,
            Release::Instant => 0.0,
        };
        let sim_time = self.stop.generation_max_time_s + wall_time + self.stop.repose_max_time_s;
        let steps = sim_time / dt;
        if steps.is_nan() || steps > limits::MAX_STEPS {
            return Err(format!(
                "this job could need {steps:.3e} steps (dt {dt:.3e} s; {:.3e} s of generation, {wall_time:.3e} s of wall travel and {:.3e} s of repose at their limits), above the {:e} this program runs: check dt, dt_fraction, rho, contact.kn, wall_speed_factor and stop.*_max_time_s",
                self.stop.generation_max_time_s,
                self.stop.repose_max_time_s,
                limits::MAX_STEPS
            ));
        }
        Ok(())
    }
}

/// A length of the other device is a mistake in the job, not something to ignore.
fn reject_other_device_lengths(device: DeviceKind, g: &Geometry) -> Result<(), String> {
    let foreign: &[(&str, Option<f64>)] = match device {
        DeviceKind::PlaneStrain => &[
            ("r_cyl", g.r_cyl),
            ("h_cyl", g.h_cyl),
            ("rim_height", g.rim_height),
        ],
        DeviceKind::Axisymmetric => &[
            ("l_par", g.l_par),
            ("w_par", g.w_par),
            ("h_par", g.h_par),
            ("ridge_height", g.ridge_height),
            ("loss_margin", g.loss_margin),
            ("side_wall_extension", g.side_wall_extension),
            ("ridge_thickness", g.ridge_thickness),
        ],
    };
    match foreign.iter().find(|(_, v)| v.is_some()) {
        Some((name, _)) => Err(format!(
            "geometry.{name} is not a length of the {} device",
            device.name()
        )),
        None => Ok(()),
    }
}

fn validate_geometry(g: &DeviceGeometry) -> Result<(), String> {
    for (name, v) in g.named_lengths() {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!(
                "geometry.{name} must be a positive length, got {v}"
            ));
        }
        if v > limits::MAX_LENGTH_M {
            return Err(format!(
                "geometry.{name} is {v:?} m, above the {} m this program runs (the study's containers are 0.1-0.2 m)",
                limits::MAX_LENGTH_M
            ));
        }
    }
    if let DeviceGeometry::PlaneStrain {
        loss_margin,
        side_wall_extension,
        ridge_thickness,
        ..
    } = *g
    {
        for (name, v) in [
            ("loss_margin", loss_margin),
            ("side_wall_extension", side_wall_extension),
            ("ridge_thickness", ridge_thickness),
        ] {
            if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!("geometry.{name} must be a length >= 0, got {v}"));
            }
        }
    }
    match *g {
        DeviceGeometry::PlaneStrain {
            h_par,
            ridge_height,
            ..
        } if ridge_height >= h_par => {
            return Err(format!(
                "geometry.ridge_height ({ridge_height}) must be below geometry.h_par ({h_par})"
            ));
        }
        DeviceGeometry::Axisymmetric {
            h_cyl, rim_height, ..
        } if rim_height >= h_cyl => {
            return Err(format!(
                "geometry.rim_height ({rim_height}) must be below geometry.h_cyl ({h_cyl})"
            ));
        }
        _ => {}
    }
    if let Some(t) = g.wall_travel().filter(|t| !(t.is_finite() && *t >= 0.0)) {
        return Err(format!(
            "geometry.wall_travel must be a length >= 0, got {t}"
        ));
    }
    let c = g.cloud_fraction();
    if !(c > 0.0 && c <= 0.35) {
        return Err(format!(
            "geometry.cloud_fraction must lie in (0, 0.35] (random placement jams near 0.38), got {c}"
        ));
    }
    Ok(())
}

fn validate_measure(m: &MeasureSettings) -> Result<(), String> {
    if !(m.subvolume_c > 0.5 && m.subvolume_c <= 1.0) {
        return Err(format!(
            "measure.subvolume_c must lie in (0.5, 1], got {}",
            m.subvolume_c
        ));
    }
    if !(m.x_max_frac.is_finite() && m.x_max_frac > 0.0) {
        return Err(format!(
            "measure.x_max_frac must be positive, got {}",
            m.x_max_frac
        ));
    }
    if m.n_mc == 0 || m.tet_n_mc == 0 {
        return Err("measure.n_mc and measure.tet_n_mc must be at least 1".into());
    }
    Ok(())
}
