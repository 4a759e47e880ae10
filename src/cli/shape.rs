//! `aor-campaign shape NAME`: a template's mass properties and shape descriptors.

use crate::dem::ClumpTemplate;
use crate::dem::potential::PotentialGrain;
use crate::dem::shape_metrics::ShapeMetrics;
use crate::scene::grain::{Grain, GrainSpec, is_file_name, read_grain_file};
use serde_json::json;
use std::path::Path;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct ShapeArgs {
    /// A built-in grain (`jgs-tetra`, `sphere`, `jgs-tetra-pp`) or a grain file (`.json`).
    name: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &ShapeArgs) -> anyhow::Result<ExitCode> {
    let spec = if is_file_name(&args.name) {
        read_grain_file(Path::new(&args.name), &args.name).map_err(anyhow::Error::msg)?
    } else {
        GrainSpec::from_value(&serde_json::Value::String(args.name.clone()), "shape")
            .map_err(anyhow::Error::msg)?
    };
    let grain = Grain::resolve(Some(&spec), spec.model()).map_err(anyhow::Error::msg)?;
    let mut value = match grain.potential() {
        Some(g) => potential(g.clone()),
        None => clump(grain.template())?,
    };
    value["name"] = serde_json::Value::String(grain.name().to_string());
    value["hash"] = serde_json::Value::String(grain.hash().to_string());
    // The indices a run records (convexity at most 1: a sphere's sampled hull is a hair
    // smaller than the sphere).
    let indices = grain.indices().map_err(anyhow::Error::msg)?;
    let o = value.as_object_mut().expect("an object");
    o.insert("convexity".into(), json!(indices.convexity));
    o.insert("sphericity".into(), json!(indices.sphericity));
    o.insert("box_dims".into(), json!(indices.box_dims));
    o.insert("elongation".into(), json!(indices.elongation));
    o.insert("flatness".into(), json!(indices.flatness));
    o.insert("aspect_ratio".into(), json!(indices.aspect_ratio));
    print(args, value)
}

/// A clump template's properties.
fn clump(t: &ClumpTemplate) -> anyhow::Result<serde_json::Value> {
    let m = ShapeMetrics::of(t).map_err(anyhow::Error::msg)?;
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
    });
    Ok(value)
}

/// A potential particle's properties (convex by construction: convexity 1).
fn potential(g: PotentialGrain) -> serde_json::Value {
    let (m, i) = (&g.mass, g.mass.inertia_per_density);
    let rows: Vec<[f64; 3]> = (0..3).map(|r| [i[(r, 0)], i[(r, 1)], i[(r, 2)]]).collect();
    let value = json!({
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
        "quadrature_polar_nodes": m.grid,
        "volume_change_last_refinement": m.volume_change,
        "tracking_points": g.template.members.len(),
        "tracking_radius": g.template.members[0].radius,
    });
    value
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
