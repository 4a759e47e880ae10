//! Grain files: a job's `grain` may name a JSON file (a path ending in `.json`), read
//! relative to the folder of the campaign or job file that names it and put into the job
//! in its place, so that a stored job carries its grain and its key changes with it.

use super::spec::GrainSpec;
use serde_json::Value;
use std::path::Path;

/// Whether a `grain` string names a file rather than a built-in.
pub fn is_file_name(s: &str) -> bool {
    s.ends_with(".json")
}

/// Replaces a `grain` that names a file, read relative to `folder`, with the grain it holds
/// (its `name` defaults to the file's stem), the job's own and each size class's
/// (`sizes.classes[i].grain`). Anything else is left as it is.
pub fn inline_grain_file(job: &mut Value, folder: &Path) -> Result<(), String> {
    inline_one(job, folder)?;
    if let Some(Value::Array(classes)) = job.pointer_mut("/sizes/classes") {
        for class in classes {
            inline_one(class, folder)?;
        }
    }
    Ok(())
}

fn inline_one(holder: &mut Value, folder: &Path) -> Result<(), String> {
    let Some(Value::String(name)) = holder.get("grain") else {
        return Ok(());
    };
    if !is_file_name(name) {
        return Ok(());
    }
    let spec = read_grain_file(&folder.join(name), name)?;
    holder["grain"] = spec.to_value();
    Ok(())
}

/// The grain of a file; `shown` is the path as written, for errors.
pub fn read_grain_file(path: &Path, shown: &str) -> Result<GrainSpec, String> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        format!(
            "grain: cannot read the grain file \"{shown}\" ({}): {e}",
            path.display()
        )
    })?;
    let at = format!("grain file {shown}");
    if let Some(key) = crate::json_keys::first_duplicate(&text) {
        return Err(format!(
            "{at}: {key}: {}",
            crate::json_keys::duplicate_message(&key)
        ));
    }
    let mut value: Value =
        serde_json::from_str(&text).map_err(|e| format!("{at}: not valid JSON: {e}"))?;
    if let Value::Object(o) = &mut value {
        // A file may say what the grain is; the job keeps the grain alone.
        if let Some(d) = o.remove("description")
            && !d.is_string()
        {
            return Err(format!("{at}: description must be a string, got {d}"));
        }
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or(shown);
        o.entry("name")
            .or_insert_with(|| Value::String(stem.to_string()));
    } else {
        return Err(format!("{at}: a grain file holds one grain object"));
    }
    GrainSpec::from_value(&value, &at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_file_is_read_beside_its_campaign_and_named_by_its_stem() {
        let dir = std::env::temp_dir().join(format!("aor-grain-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("dimer.json"),
            r#"{"description": "two", "spheres": [[0,0,0,0.001],[0,0,0.0015,0.001]]}"#,
        )
        .unwrap();
        let mut job = json!({"device": "plane-strain", "grain": "dimer.json"});
        inline_grain_file(&mut job, &dir).unwrap();
        assert_eq!(job["grain"]["name"], "dimer");
        assert_eq!(job["grain"]["spheres"][1][2], 0.0015);
        assert!(job["grain"].get("description").is_none());
        let mut missing = json!({"grain": "nowhere.json"});
        let e = inline_grain_file(&mut missing, &dir).unwrap_err();
        assert!(
            e.contains("cannot read the grain file \"nowhere.json\""),
            "{e}"
        );
        std::fs::write(
            dir.join("twice.json"),
            r#"{"name": "a", "name": "b", "spheres": [[0,0,0,1]]}"#,
        )
        .unwrap();
        let mut twice = json!({"grain": "twice.json"});
        let e = inline_grain_file(&mut twice, &dir).unwrap_err();
        assert!(e.contains("grain file twice.json"), "{e}");
        let mut builtin = json!({"grain": "jgs-tetra"});
        inline_grain_file(&mut builtin, &dir).unwrap();
        assert_eq!(builtin["grain"], "jgs-tetra");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
