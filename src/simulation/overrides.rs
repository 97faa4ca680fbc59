//! Keys of a scenario set from outside its file: `mobman run SCENARIO --set KEY=VALUE` and
//! Python's `Scenario.load(path, KEY=VALUE, overrides={...})` both go through [`apply`].
//!
//! A key is `table.key` (`rapier.solver_substeps`, `controller.k1`), or a bare key found once in
//! the file (`mu`), or one of `[simulation]`'s keys (the scenario loader gives them:
//! `SimulationConfig::KEYS`) even where the file leaves it out. The result is the scenario's text with the keys set, which the scenario
//! loader then checks as it checks any file: an override can set nothing a file could not.

/// The longest override key, characters.
pub const MAX_OVERRIDE_KEY: usize = 256;
/// The deepest an override may reach: tables in its key plus the nesting of its value (a key
/// of 30 000 dots would nest 30 000 tables and overflow the stack of the TOML writer).
pub const MAX_OVERRIDE_DEPTH: usize = 32;

/// One key set from outside the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// `table.key` or a bare key.
    pub key: String,
    /// Its value.
    pub value: toml::Value,
}

/// Why an override cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OverrideError {
    /// The scenario's text is not TOML.
    #[error("{0}")]
    Toml(String),
    /// `--set` without `KEY=VALUE`.
    #[error("--set '{0}': give KEY=VALUE, as in --set rapier.solver_substeps=4")]
    NotAnAssignment(String),
    /// An empty key or an empty part of a dotted one.
    #[error("override '{0}': an empty key or table name")]
    EmptyKey(String),
    /// A key longer than [`MAX_OVERRIDE_KEY`].
    #[error(
        "override '{shown}…' has a key of {length} characters, over the limit of \
         {MAX_OVERRIDE_KEY}: name a key of the scenario"
    )]
    KeyTooLong {
        /// Its first 40 characters.
        shown: String,
        /// Its length, characters.
        length: usize,
    },
    /// A key and value that nest deeper than [`MAX_OVERRIDE_DEPTH`].
    #[error(
        "override '{shown}' reaches {reach} levels deep, over the limit of \
         {MAX_OVERRIDE_DEPTH}: a scenario's tables are a few levels deep"
    )]
    TooDeep {
        /// Its first 40 characters.
        shown: String,
        /// Tables in its key plus the nesting of its value.
        reach: usize,
    },
    /// A bare key that is not in the file.
    #[error(
        "override '{key}': no key of that name in the file{hint}; to set a key the file leaves \
         out, name its table, as in rapier.solver_substeps"
    )]
    Unknown {
        /// The key.
        key: String,
        /// `, did you mean 'plant_step'?`, or empty.
        hint: String,
    },
    /// A bare key found in more than one table.
    #[error("override '{key}' is ambiguous: the file has {}; name one, as in {}", places.join(" and "), places[0])]
    Ambiguous {
        /// The key.
        key: String,
        /// Where it is (`slip.mu`, `rapier.mu`); at least two.
        places: Vec<String>,
    },
    /// A dotted key passes through a key that is not a table.
    #[error("override {key}: '{name}' is not a table")]
    NotATable {
        /// The key.
        key: String,
        /// The part that is a value, not a table.
        name: String,
    },
}

impl Override {
    /// `KEY=VALUE` as the command line gives it: the value is read as a TOML value (`4`,
    /// `0.5`, `true`, `[25, 25, 25]`, `"pd"`), or else taken as a string (`platform=pd`).
    pub fn parse(assignment: &str) -> Result<Self, OverrideError> {
        let (key, text) = assignment
            .split_once('=')
            .ok_or_else(|| OverrideError::NotAnAssignment(assignment.to_string()))?;
        let (key, text) = (key.trim(), text.trim());
        let value = toml::from_str::<toml::Table>(&format!("v = {text}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(text.to_string()));
        Ok(Self {
            key: key.to_string(),
            value,
        })
    }

    /// Refuses a key longer than [`MAX_OVERRIDE_KEY`] or reaching deeper than
    /// [`MAX_OVERRIDE_DEPTH`], before anything is built from it.
    fn check_size(&self) -> Result<(), OverrideError> {
        fn depth(v: &toml::Value) -> usize {
            match v {
                toml::Value::Array(a) => 1 + a.iter().map(depth).max().unwrap_or(0),
                toml::Value::Table(t) => 1 + t.values().map(depth).max().unwrap_or(0),
                _ => 0,
            }
        }
        let shown: String = self.key.chars().take(40).collect();
        let length = self.key.chars().count();
        if length > MAX_OVERRIDE_KEY {
            return Err(OverrideError::KeyTooLong { shown, length });
        }
        let reach = self.key.split('.').count() + depth(&self.value);
        if reach > MAX_OVERRIDE_DEPTH {
            return Err(OverrideError::TooDeep { shown, reach });
        }
        Ok(())
    }
}

/// A scenario's `text` with `overrides` set, in order (a later one wins over an earlier one);
/// `simulation_keys` may be named bare even where the file leaves them out.
pub fn apply(
    text: &str,
    overrides: &[Override],
    simulation_keys: &[&str],
) -> Result<String, OverrideError> {
    let mut table: toml::Table =
        toml::from_str(text).map_err(|e| OverrideError::Toml(e.message().to_string()))?;
    for o in overrides {
        o.check_size()?;
        let path = path_of(&table, &o.key, simulation_keys)?;
        set_path(&mut table, &path, o.value.clone())?;
    }
    toml::to_string(&table).map_err(|e| OverrideError::Toml(e.to_string()))
}

/// Where `key` is: its dotted parts, or the one place a bare key is found, or `[simulation]`.
fn path_of(
    table: &toml::Table,
    key: &str,
    simulation_keys: &[&str],
) -> Result<Vec<String>, OverrideError> {
    if key.contains('.') {
        let path: Vec<String> = key.split('.').map(str::to_string).collect();
        if path.iter().any(String::is_empty) {
            return Err(OverrideError::EmptyKey(key.to_string()));
        }
        return Ok(path);
    }
    if key.is_empty() {
        return Err(OverrideError::EmptyKey(key.to_string()));
    }
    let mut found = Vec::new();
    find_key(table, key, &mut Vec::new(), &mut found);
    match found.len() {
        1 => Ok(found.remove(0)),
        0 if simulation_keys.contains(&key) => Ok(vec!["simulation".to_string(), key.to_string()]),
        0 => {
            let mut names = Vec::new();
            all_keys(table, &mut names);
            names.extend(simulation_keys.iter().map(|k| k.to_string()));
            Err(OverrideError::Unknown {
                key: key.to_string(),
                hint: crate::diagnostics::closest(key, names.iter().map(String::as_str)),
            })
        }
        _ => Err(OverrideError::Ambiguous {
            key: key.to_string(),
            places: found.iter().map(|p| p.join(".")).collect(),
        }),
    }
}

fn find_key(table: &toml::Table, key: &str, at: &mut Vec<String>, found: &mut Vec<Vec<String>>) {
    for (k, v) in table {
        at.push(k.clone());
        if k == key {
            found.push(at.clone());
        }
        if let toml::Value::Table(t) = v {
            find_key(t, key, at, found);
        }
        at.pop();
    }
}

fn all_keys(table: &toml::Table, out: &mut Vec<String>) {
    for (k, v) in table {
        out.push(k.clone());
        if let toml::Value::Table(t) = v {
            all_keys(t, out);
        }
    }
}

fn set_path(
    table: &mut toml::Table,
    path: &[String],
    value: toml::Value,
) -> Result<(), OverrideError> {
    let Some((last, tables)) = path.split_last() else {
        return Err(OverrideError::EmptyKey(String::new()));
    };
    let mut current = table;
    for name in tables {
        let entry = current
            .entry(name.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            _ => {
                return Err(OverrideError::NotATable {
                    key: path.join("."),
                    name: name.clone(),
                })
            }
        };
    }
    current.insert(last.clone(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "name = \"x\"\n[simulation]\nduration = 1.0\n[slip]\nmu = 0.5\n\
                        [rapier]\nfriction = 0.8\n[controller]\nkind = \"io\"\nk1 = [1.0]\n";

    fn set(assignments: &[&str]) -> Result<toml::Table, OverrideError> {
        let o: Vec<Override> = assignments
            .iter()
            .map(|a| Override::parse(a))
            .collect::<Result<_, _>>()?;
        let keys = crate::simulation::scenario::SimulationConfig::KEYS;
        Ok(toml::from_str(&apply(TEXT, &o, &keys)?).expect("TOML"))
    }

    #[test]
    fn keys_are_found_by_table_bare_or_as_simulation_keys() {
        let t = set(&[
            "rapier.solver_substeps=4",
            "mu=0.25",
            "plant_step=5e-4",
            "controller.k1=[2.0, 3.0]",
            "controller.kind=pd",
        ])
        .expect("applied");
        assert_eq!(t["rapier"]["solver_substeps"].as_integer(), Some(4));
        assert_eq!(t["slip"]["mu"].as_float(), Some(0.25));
        assert_eq!(t["simulation"]["plant_step"].as_float(), Some(5e-4));
        assert_eq!(t["controller"]["k1"].as_array().map(Vec::len), Some(2));
        assert_eq!(t["controller"]["kind"].as_str(), Some("pd"));
    }

    #[test]
    fn a_bad_override_is_a_typed_error() {
        assert!(matches!(
            set(&["plant_stepp=1"]),
            Err(OverrideError::Unknown { hint, .. }) if hint.contains("plant_step")
        ));
        assert!(matches!(
            set(&["name.x=1"]),
            Err(OverrideError::NotATable { name, .. }) if name == "name"
        ));
        assert!(matches!(
            set(&["rapier"]),
            Err(OverrideError::NotAnAssignment(_))
        ));
        assert!(matches!(set(&["a..b=1"]), Err(OverrideError::EmptyKey(_))));
        let deep = format!("a{}=1", ".b".repeat(40));
        assert!(matches!(set(&[&deep]), Err(OverrideError::TooDeep { .. })));
        let long = format!("{}=1", "k".repeat(300));
        assert!(matches!(
            set(&[&long]),
            Err(OverrideError::KeyTooLong { length: 300, .. })
        ));
        let both = "[a]\nmu = 1\n[b]\nmu = 2\n";
        let ambiguous = apply(both, &[Override::parse("mu=3").expect("parsed")], &[]);
        assert!(matches!(
            ambiguous,
            Err(OverrideError::Ambiguous { places, .. }) if places == ["a.mu", "b.mu"]
        ));
    }
}
