//! Writing the values set in the window back into the scene file, keeping
//! its layout and comments: `params` of an object, a light's `position` and
//! `params`.

use std::path::Path;

use rtsl_compiler::ir::numerics::Value;
use toml_edit::{Array, DocumentMut, Item};

/// A value set in the window, with where it goes in the scene file.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// `object[object].params.name`.
    Param { object: usize, name: String, value: Vec<f64> },
    /// `light[light].position`.
    LightPosition { light: usize, position: [f64; 4] },
    /// `light[light].params.name`.
    LightParam { light: usize, name: String, value: Vec<f64> },
}

impl Edit {
    /// Whether both write the same place of the scene file.
    pub fn same_place(&self, other: &Edit) -> bool {
        match (self, other) {
            (Edit::LightPosition { light: x, .. }, Edit::LightPosition { light: y, .. }) => x == y,
            (Edit::LightParam { light: x, name: n, .. }, Edit::LightParam { light: y, name: m, .. }) => {
                x == y && n == m
            }
            (Edit::Param { object: x, name: n, .. }, Edit::Param { object: y, name: m, .. }) => x == y && n == m,
            _ => false,
        }
    }
}

/// The numbers of a float value, as the scene file writes them.
pub fn numbers(v: &Value) -> Option<Vec<f64>> {
    match v {
        Value::Float(x) => Some(x.as_slice().to_vec()),
        _ => None,
    }
}

fn number_item(xs: &[f64]) -> Item {
    match xs {
        [x] => toml_edit::value(*x),
        _ => toml_edit::value(xs.iter().copied().collect::<Array>()),
    }
}

/// `text` (a scene file) with `edits` applied.
pub fn apply(text: &str, edits: &[Edit]) -> Result<String, String> {
    let mut doc: DocumentMut = text.parse().map_err(|e| format!("the scene file no longer parses: {e}"))?;
    for e in edits {
        let (array, index) = match e {
            Edit::Param { object, .. } => ("object", *object),
            Edit::LightPosition { light, .. } | Edit::LightParam { light, .. } => ("light", *light),
        };
        let table = doc
            .get_mut(array)
            .and_then(Item::as_array_of_tables_mut)
            .and_then(|a| a.get_mut(index))
            .ok_or_else(|| format!("the scene file has no `{array}` entry {}", index + 1))?;
        match e {
            Edit::Param { name, value, .. } | Edit::LightParam { name, value, .. } => {
                let params = table.entry("params").or_insert_with(|| toml_edit::value(toml_edit::InlineTable::new()));
                let params = params.as_table_like_mut().ok_or("`params` is not a table")?;
                params.insert(name, number_item(value));
            }
            Edit::LightPosition { position, .. } => {
                table.insert("position", number_item(position));
            }
        }
    }
    Ok(doc.to_string())
}

/// Applies `edits` to the scene file at `path`.
pub fn save(path: &Path, edits: &[Edit]) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let out = apply(&text, edits)?;
    std::fs::write(path, out).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_go_where_they_belong_and_the_rest_of_the_file_stays() {
        let text = "schema = \"rtsl.scene/1\"\n# the light\n[[light]]\nshader = \"l.rtsl\"\n\n[[object]]\nshape = \"quad\"\nshader = \"a.rtsl\"\nparams = { uv = \"uv\", k = 0.5 } # tuned\n\n[[object]]\nshape = \"sphere\"\nshader = \"b.rtsl\"\n";
        let out = apply(
            text,
            &[
                Edit::Param { object: 0, name: "k".into(), value: vec![0.75] },
                Edit::Param { object: 1, name: "c".into(), value: vec![1.0, 0.5, 0.25] },
                Edit::LightPosition { light: 0, position: [1.0, 2.0, 3.0, 1.0] },
            ],
        )
        .unwrap();
        assert!(out.contains("# the light") && out.contains("# tuned"), "{out}");
        assert!(out.contains("k = 0.75") && out.contains("uv = \"uv\""), "{out}");
        let parsed: toml::Value = toml::from_str(&out).unwrap();
        assert_eq!(parsed["object"][1]["params"]["c"].as_array().unwrap().len(), 3);
        assert_eq!(parsed["light"][0]["position"].as_array().unwrap()[2].as_float(), Some(3.0));
        let e = apply(text, &[Edit::Param { object: 5, name: "k".into(), value: vec![1.0] }]).unwrap_err();
        assert!(e.contains("no `object` entry 6"), "{e}");
    }
}
