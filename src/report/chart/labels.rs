//! Axis labels with units for the known parameters and metrics.

/// A readable label with units; unknown names are shown as they are.
pub fn label(name: &str) -> String {
    match name {
        "aor_deg" => "angle of repose α (°)",
        "aor_jgs_deg" => "angle of repose, JGS method (°)",
        "aor_std_deg" => "StD of the AOR fit (°)",
        "void_ratio_initial" => "initial void ratio e₀ (–)",
        "void_ratio_final" => "final void ratio e (–)",
        "void_ratio_initial_tet" => "initial void ratio e₀, tetrahedra (–)",
        "void_ratio_final_tet" => "final void ratio e, tetrahedra (–)",
        "coordination_initial" => "initial coordination number Z (–)",
        "coordination_final" => "final coordination number Z (–)",
        "mean_stress_pa" => "mean stress p (Pa)",
        "phi_mob_deg" => "mobilised friction angle φ_mob (°)",
        "wall_s_total" => "wall time per run (s)",
        "wall_s_collapse" => "collapse wall time per run (s)",
        "steps_collapse" => "collapse steps per run (–)",
        "steps_generation" => "generation steps per run (–)",
        "lost_particles" => "lost particles (–)",
        "cundall_number" => "Cundall number N_C (1/s)",
        "steps_per_s" => "steps per second (1/s)",
        "n_part" => "number of particles N (–)",
        "rho" => "density ρ (kg/m³)",
        "wall_speed_factor" => "wall speed factor V/V_ref (–)",
        "dt_fraction" => "time step Δt / t_ref (–)",
        "phi_gen" => "generation friction φ_gen (°)",
        "contact.phi_pp.normal.mean" | "contact.phi_pp.fixed" => {
            "particle–particle friction φ_pp (°)"
        }
        "contact.phi_pw.normal.mean" | "contact.phi_pw.fixed" => "particle–wall friction φ_pw (°)",
        "grain_convexity" => "grain convexity V / V_hull (–)",
        "grain_sphericity" => "grain sphericity (–)",
        "grain_elongation" => "grain elongation (–)",
        "grain_flatness" => "grain flatness (–)",
        "grain_aspect_ratio" => "grain aspect ratio (–)",
        "measure.n_mc" => "sub-volume N_mc (–)",
        "measure.tet_n_mc" => "tetrahedra N_mc (–)",
        "measure.subvolume_c" => "sub-volume factor C (–)",
        other => return other.to_string(),
    }
    .to_string()
}

/// Parameters the study varies over decades: always drawn on a log axis.
pub fn decades(name: &str) -> bool {
    matches!(name, "wall_speed_factor" | "rho")
}

/// The label without its units, for titles.
pub fn name(param: &str) -> String {
    let l = label(param);
    match l.rfind(" (") {
        Some(i) if l.ends_with(')') => l[..i].to_string(),
        _ => l,
    }
}
