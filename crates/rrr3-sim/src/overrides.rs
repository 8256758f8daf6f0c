//! One dotted key of a scenario set from outside the file (`controller.k_nm = 150`), through
//! the same parser and range checks as the file, so that an error names the key.
//!
//! The scenario is written out as a TOML value tree, the key is set in the tree, and the tree
//! is parsed again by [`Scenario::from_toml`]. There is no second list of keys to keep in step
//! with the structs: a key the file would reject is rejected here too, with the same message.

use crate::{Scenario, SimError};

/// The keys of a dotted path (`"controller.k_nm"` → `["controller", "k_nm"]`).
fn segments(key: &str) -> Result<Vec<&str>, SimError> {
    let parts: Vec<&str> = key.split('.').collect();
    if key.is_empty() || parts.iter().any(|p| p.trim().is_empty() || *p != p.trim()) {
        return Err(SimError::Parse {
            key: key.to_string(),
            message: "not a dotted key such as `controller.k_nm`".into(),
        });
    }
    Ok(parts)
}

impl Scenario {
    /// The scenario as a TOML value tree (what [`Scenario::to_toml`] writes).
    ///
    /// # Errors
    /// [`SimError::Serialize`].
    pub fn to_toml_value(&self) -> Result<toml::Table, SimError> {
        toml::Table::try_from(self).map_err(|e| SimError::Serialize {
            what: "scenario TOML",
            message: e.to_string(),
        })
    }

    /// The value at a dotted key (`"controller.k_nm"`), or `None` where the scenario leaves
    /// it unset (an optional key such as `controller.kv`) or the key does not exist.
    ///
    /// # Errors
    /// [`SimError::Serialize`], and [`SimError::Parse`] for a malformed key.
    pub fn get(&self, key: &str) -> Result<Option<toml::Value>, SimError> {
        let parts = segments(key)?;
        let tree = self.to_toml_value()?;
        let mut node = &tree;
        for (n, part) in parts.iter().enumerate() {
            match node.get(*part) {
                Some(v) if n + 1 == parts.len() => return Ok(Some(v.clone())),
                Some(toml::Value::Table(t)) => node = t,
                _ => return Ok(None),
            }
        }
        Ok(None)
    }

    /// Sets the dotted key `key` (`"controller.k_nm"`, `"run.duration_s"`, `"path.kind"`) to
    /// `value` and parses the whole scenario again, exactly as if the file had said
    /// `key = value`. On an error the scenario is left unchanged.
    ///
    /// ```
    /// use rrr3_sim::{Scenario, SimError};
    /// let mut sc = Scenario::paper();
    /// sc.set("controller.k_nm", toml::Value::Integer(150))?;
    /// assert_eq!(sc.controller.k_nm, 150.0);
    /// let err = sc.set("controller.k_mn", toml::Value::Float(1.0)).unwrap_err();
    /// assert!(err.to_string().contains("controller.k_mn"));
    /// # Ok::<(), SimError>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::Parse`] naming the key for an unknown key, a wrong type, or a key below
    /// something that is not a table; [`SimError::OutOfRange`] from the range checks (naming
    /// the key they concern, which may be another key that the new value makes invalid).
    pub fn set(&mut self, key: &str, value: toml::Value) -> Result<(), SimError> {
        *self = self.with_set(key, value)?;
        Ok(())
    }

    /// Removes the dotted key `key`, so that it takes its default (for an optional key such
    /// as `controller.kv`: unset, i.e. `2√kp`), and parses the scenario again.
    ///
    /// # Errors
    /// As [`Scenario::set`].
    pub fn unset(&mut self, key: &str) -> Result<(), SimError> {
        *self = self.edited(key, None)?;
        Ok(())
    }

    /// As [`Scenario::set`], returning the changed copy.
    ///
    /// # Errors
    /// As [`Scenario::set`].
    pub fn with_set(&self, key: &str, value: toml::Value) -> Result<Scenario, SimError> {
        self.edited(key, Some(value))
    }

    /// Sets (`Some`) or removes (`None`) several dotted keys in one tree and parses the
    /// scenario once, as if the file had said all of them: a design's candidate sets every
    /// design variable at once, and replacing `manipulator.base_m` by
    /// `manipulator.base_side_m` is one edit of two keys. An error names the key it concerns.
    ///
    /// # Errors
    /// As [`Scenario::set`].
    pub fn with_edits(&self, edits: &[(&str, Option<toml::Value>)]) -> Result<Scenario, SimError> {
        let mut tree = self.to_toml_value()?;
        for (key, value) in edits {
            edit_tree(&mut tree, key, value.clone())?;
        }
        let text = toml::to_string(&tree).map_err(|e| SimError::Serialize {
            what: "scenario TOML",
            message: e.to_string(),
        })?;
        Scenario::from_toml(&text).map_err(|e| match e {
            // The parser names where it stopped; at the root or above a key set (an unknown
            // key is reported at its table), the key that was set is the better name.
            SimError::Parse { key: at, message } => {
                let set = edits
                    .iter()
                    .map(|(k, _)| *k)
                    .find(|k| at == "." || k.starts_with(&format!("{at}.")));
                SimError::Parse {
                    key: set.map_or(at, str::to_string),
                    message,
                }
            }
            other => other,
        })
    }

    fn edited(&self, key: &str, value: Option<toml::Value>) -> Result<Scenario, SimError> {
        self.with_edits(&[(key, value)])
    }
}

/// Sets or removes one dotted key of a scenario's TOML tree.
fn edit_tree(
    tree: &mut toml::Table,
    key: &str,
    value: Option<toml::Value>,
) -> Result<(), SimError> {
    let parts = segments(key)?;
    let (last, parents) = parts.split_last().expect("segments are never empty");
    let mut node = tree;
    for (n, part) in parents.iter().enumerate() {
        let entry = node
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        node = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(SimError::Parse {
                    key: key.to_string(),
                    message: format!("`{}` is not a table", parts[..=n].join(".")),
                });
            }
        };
    }
    match value {
        Some(v) => {
            node.insert(last.to_string(), v);
        }
        None => {
            node.remove(*last);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use toml::Value;

    #[test]
    fn set_goes_through_the_parser_and_its_range_checks() {
        let mut sc = Scenario::paper();
        sc.set("controller.k_nm", Value::Float(150.0)).unwrap();
        assert_eq!(sc.controller.k_nm, 150.0);
        // An integer where the file takes a float, as in a TOML file.
        sc.set("run.duration_s", Value::Integer(1)).unwrap();
        assert_eq!(sc.run.duration_s, 1.0);
        sc.set("controller.kv", Value::Float(40.0)).unwrap();
        assert_eq!(sc.controller.kv, Some(40.0));
        sc.unset("controller.kv").unwrap();
        assert_eq!(sc.controller.kv, None);
        sc.set("start.position_m", Value::try_from([0.23, 0.2]).unwrap())
            .unwrap();
        assert_eq!(sc.start.position_m, Some([0.23, 0.2]));
        sc.set("path.kind", Value::String("line".into()))
            .unwrap_err();
    }

    #[test]
    fn errors_name_the_key_and_leave_the_scenario_alone() {
        let mut sc = Scenario::paper();
        let before = sc.clone();
        for (key, value, named) in [
            ("controller.k_mn", Value::Float(1.0), "controller.k_mn"),
            ("controler.k_nm", Value::Float(1.0), "controler.k_nm"),
            ("controller.kp", Value::Float(-1.0), "controller.kp"),
            ("controller.kp", Value::String("x".into()), "controller.kp"),
            ("controller.kp.x", Value::Float(1.0), "controller.kp.x"),
            ("path.kind", Value::String("line".into()), "path."),
            ("run..duration_s", Value::Float(1.0), "run..duration_s"),
        ] {
            let err = sc.set(key, value).unwrap_err();
            assert!(err.to_string().contains(named), "{key}: {err}");
            assert_eq!(sc, before);
        }
    }

    #[test]
    fn get_reads_the_tree() {
        let sc = Scenario::paper();
        assert_eq!(
            sc.get("controller.k_nm").unwrap(),
            Some(Value::Float(115.0))
        );
        assert_eq!(sc.get("controller.kv").unwrap(), None);
        assert_eq!(sc.get("nothing.here").unwrap(), None);
    }
}
