//! `aor-campaign shape NAME`: a template's mass properties and shape descriptors.

use crate::dem::ClumpTemplate;
use crate::dem::shape_metrics::ShapeMetrics;
use serde_json::json;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ShapeArgs {
    /// Template name (`jgs-tetra`, `sphere`).
    name: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &ShapeArgs) -> anyhow::Result<ExitCode> {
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
    if args.json {
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        for (k, v) in value.as_object().expect("an object") {
            println!("{k:<32} {v}");
        }
    }
    Ok(ExitCode::SUCCESS)
}
