//! Keyword arguments onto the library's settings. The settings are the
//! scene file's tables (`mesh`, `hemicube`, `solver`, `raycast`,
//! `render`); a keyword is a key of one of them (`threshold=1e-4`), or a
//! table's name given a dict (`render={"seed": 3}`), which is how a key
//! that two tables have (`seed`) is given. Unknown and ambiguous keys are
//! errors; values are checked by the same deserialisation and validation
//! as the scene file's; refusals are `twopass.Error`.

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{Map, Value};

use twopass::scene::settings::Settings;

/// `obj` as JSON, through Python's own `json` (so numpy scalars and
/// tuples are refused or converted exactly as `json.dumps` does).
pub(crate) fn to_json(obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let json = obj.py().import("json")?;
    let text: String = json.call_method1("dumps", (obj,))?.extract()?;
    serde_json::from_str(&text).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// A JSON value as the Python object `json.loads` makes of it.
pub(crate) fn from_json<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// `settings` as a dict of its tables.
pub(crate) fn to_dict<'py>(py: Python<'py>, settings: &Settings) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(settings).map_err(|e| PyValueError::new_err(e.to_string()))?;
    from_json(py, &v)
}

/// `settings` with `kwargs` applied, only the tables in `groups` (all of
/// them when empty) accepting keys; validated.
pub(crate) fn apply(
    settings: &Settings,
    kwargs: Option<&Bound<'_, PyDict>>,
    groups: &[&str],
) -> PyResult<Settings> {
    let Some(kwargs) = kwargs else {
        return Ok(*settings);
    };
    let mut v = serde_json::to_value(settings).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let tables = v
        .as_object_mut()
        .expect("the settings serialise as a table of tables");
    let allowed: Vec<String> = tables
        .keys()
        .filter(|g| groups.is_empty() || groups.contains(&g.as_str()))
        .cloned()
        .collect();
    for (key, value) in kwargs.iter() {
        let key: String = key.extract()?;
        let value = to_json(&value)?;
        if allowed.contains(&key) {
            let Value::Object(entries) = value else {
                return Err(PyTypeError::new_err(format!(
                    "{key}: give the table's settings as a dict, e.g. {key}={{\"seed\": 1}}"
                )));
            };
            for (k, x) in entries {
                set(tables, &key, &k, x)?;
            }
            continue;
        }
        let owners: Vec<&String> = allowed
            .iter()
            .filter(|g| tables[g.as_str()].get(&key).is_some())
            .collect();
        match owners.as_slice() {
            [one] => {
                let one = one.to_string();
                set(tables, &one, &key, value)?;
            }
            [] => {
                return Err(crate::Error::new_err(format!(
                    "unknown setting `{key}` (the settings are the keys of the tables {}; see docs/scene-format.md)",
                    allowed.join(", ")
                )))
            }
            many => {
                let names: Vec<&str> = many.iter().map(|s| s.as_str()).collect();
                return Err(crate::Error::new_err(format!(
                    "`{key}` is a setting of {}: give it as {}={{\"{key}\": ...}}",
                    names.join(" and "),
                    names[0]
                )));
            }
        }
    }
    let out: Settings = serde_json::from_value(v)
        .map_err(|e| crate::Error::new_err(format!("invalid setting: {e}")))?;
    out.validate().map_err(|e| crate::raise(kwargs.py(), e))?;
    Ok(out)
}

fn set(tables: &mut Map<String, Value>, group: &str, key: &str, value: Value) -> PyResult<()> {
    let table = tables[group]
        .as_object_mut()
        .expect("each settings table serialises as a table");
    if !table.contains_key(key) {
        return Err(crate::Error::new_err(format!(
            "unknown setting `{group}.{key}` (see docs/scene-format.md)"
        )));
    }
    table.insert(key.to_string(), value);
    Ok(())
}
