//! Duplicate keys in a JSON text, at any depth. `serde_json` keeps the last of two equal
//! keys of an object read as a `Value` (a file's `base`), so `"rho": 10000, "rho": 5`
//! would silently mean 5: the files people write are walked once for them first.

use serde::de::{DeserializeSeed, Deserializer, Error as _, MapAccess, SeqAccess, Visitor};
use std::cell::RefCell;
use std::collections::HashSet;
use std::fmt;

/// The first key given twice in one object of `text`, as its JSON path (`base.rho`,
/// `vary[0].values[1].x`). `None` when every object's keys are distinct, and also when
/// `text` is not JSON at all: the file's own parse then says where it is broken.
pub fn first_duplicate(text: &str) -> Option<String> {
    let found = RefCell::new(None);
    let mut de = serde_json::Deserializer::from_str(text);
    let seed = Walk {
        path: String::new(),
        found: &found,
    };
    let _ = seed.deserialize(&mut de);
    found.into_inner()
}

/// The error message for a duplicate found at `path`.
pub fn duplicate_message(path: &str) -> String {
    let key = path.rsplit(['.', ']']).next().unwrap_or(path);
    format!(
        "the key \"{key}\" is given twice: give each key once (the JSON would keep only the last)"
    )
}

/// Walks one value at `path`, recording the first duplicate key into `found` (and then
/// stopping the walk with an error).
struct Walk<'a> {
    path: String,
    found: &'a RefCell<Option<String>>,
}

impl Walk<'_> {
    fn child(&self, path: String) -> Self {
        Walk {
            path,
            found: self.found,
        }
    }
}

impl<'de> DeserializeSeed<'de> for Walk<'_> {
    type Value = ();

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_bool<E>(self, _: bool) -> Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> Result<(), E> {
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        let mut i = 0;
        while seq
            .next_element_seed(self.child(format!("{}[{i}]", self.path)))?
            .is_some()
        {
            i += 1;
        }
        Ok(())
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            let path = if self.path.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", self.path)
            };
            if !seen.insert(key) {
                *self.found.borrow_mut() = Some(path);
                return Err(A::Error::custom("duplicate key"));
            }
            map.next_value_seed(self.child(path))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_duplicates_at_every_depth() {
        assert_eq!(first_duplicate(r#"{"a": 1, "b": {"c": 2}}"#), None);
        assert_eq!(first_duplicate(r#"{"a": 1, "a": 2}"#).as_deref(), Some("a"));
        assert_eq!(
            first_duplicate(r#"{"base": {"rho": 10000, "rho": 5}}"#).as_deref(),
            Some("base.rho")
        );
        assert_eq!(
            first_duplicate(r#"{"vary": [{"values": [1, {"x": 1, "x": 2}]}]}"#).as_deref(),
            Some("vary[0].values[1].x")
        );
        // The same key in two different objects is no duplicate.
        assert_eq!(first_duplicate(r#"[{"a": 1}, {"a": 2}]"#), None);
        assert_eq!(first_duplicate("{not json"), None);
        assert_eq!(
            duplicate_message("base.contact.kn"),
            "the key \"kn\" is given twice: give each key once (the JSON would keep only the last)"
        );
    }
}
