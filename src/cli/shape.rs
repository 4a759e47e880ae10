//! `aor-campaign shape NAME`: a template's mass properties and shape descriptors.

use crate::dem::ClumpTemplate;
use crate::dem::potential::PotentialGrain;
use crate::dem::shape_metrics::ShapeMetrics;
use serde_json::json;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ShapeArgs {
    /// Template name (`jgs-tetra`, `sphere`) or potential shape (`jgs-tetra-pp`).
    name: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &ShapeArgs) -> anyhow::Result<ExitCode> {
    if args.name == "jgs-tetra-pp" {
        return print(args, potential(PotentialGrain::jgs_tetra_pp()));
    }
    let t = ClumpTemplate::named(&args.name)?;
    let m = ShapeMetrics::of(&t).map_err(anyhow::Error::msg)?;
    let i = t.inertia_per_density;
    let rows: Vec<[f64; 3]> = (0..3).map(|r| [i[(r, 0)], i[(r, 1)], i[(r, 2)]]).collect();
    let value = json!({
        "name": t.name,
        "members": t.members.len(),
        "volume": t.volume,
        "inertia_per_density": rows,
        "principal_inertia_per_density": [t.principal_inertia_per_density.x, t.principal_inertia_per_density.y, t.principal_inertia_per_density.z],
        "bounding_radius": t.bounding_radius,
        "surface_area": m.surface_area,
        "convex_hull_volume": m.convex_hull_volume,
        "convexity": m.convexity,
        "sphericity": m.sphericity,
    });
    print(args, value)
}

/// A potential particle's properties (convex by construction: convexity 1).
fn potential(g: PotentialGrain) -> serde_json::Value {
    let (m, i) = (&g.mass, g.mass.inertia_per_density);
    let rows: Vec<[f64; 3]> = (0..3).map(|r| [i[(r, 0)], i[(r, 1)], i[(r, 2)]]).collect();
    json!({
        "name": g.shape.name,
        "model": "potential",
        "planes": g.shape.planes.len(),
        "r": g.shape.r,
        "big_r": g.shape.big_r,
        "k": g.shape.k,
        "volume": m.volume,
        "inertia_per_density": rows,
        "principal_inertia_per_density": [g.template.principal_inertia_per_density.x, g.template.principal_inertia_per_density.y, g.template.principal_inertia_per_density.z],
        "bounding_radius": m.bounding_radius,
        "surface_area": m.surface_area,
        "convexity": 1.0,
        "sphericity": m.sphericity,
        "quadrature_polar_nodes": m.grid,
        "volume_change_last_refinement": m.volume_change,
        "tracking_points": g.template.members.len(),
        "tracking_radius": g.template.members[0].radius,
    })
}

fn print(args: &ShapeArgs, value: serde_json::Value) -> anyhow::Result<ExitCode> {
    if args.json {
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        for (k, v) in value.as_object().expect("an object") {
            println!("{k:<32} {v}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
