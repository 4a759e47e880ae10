//! Parameters of a campaign are addressed by dotted paths into the job JSON
//! (`n_part`, `contact.phi_pp`, `stop.repose_max_time_s`).

use serde_json::{Map, Value};

/// Sets `path` in `root` (an object), creating the intermediate objects.
pub fn set(root: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let mut node = root;
    let mut parts = path.split('.').peekable();
    while let Some(part) = parts.next() {
        if part.is_empty() {
            return Err(format!(
                "\"{path}\" is not a parameter path (use keys joined by dots, e.g. contact.phi_pp)"
            ));
        }
        let Some(object) = node.as_object_mut() else {
            return Err(format!(
                "\"{path}\": the job has no object above \"{part}\""
            ));
        };
        if parts.peek().is_none() {
            object.insert(part.to_string(), value);
            return Ok(());
        }
        node = object
            .entry(part.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
    }
    unreachable!("split yields at least one part")
}

/// The value at `path`, if any.
pub fn get<'a>(root: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(root, |node, part| node.get(part))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn sets_and_gets_nested_keys() {
        let mut v = json!({"device": "axisymmetric"});
        set(&mut v, "contact.phi_pp", json!({"fixed": 30})).unwrap();
        set(&mut v, "n_part", json!(300)).unwrap();
        assert_eq!(get(&v, "contact.phi_pp"), Some(&json!({"fixed": 30})));
        assert_eq!(get(&v, "n_part"), Some(&json!(300)));
        assert_eq!(get(&v, "contact.kn"), None);
        assert!(set(&mut v, "n_part.x", json!(1)).is_err());
        assert!(set(&mut v, "a..b", json!(1)).is_err());
    }
}
