//! Light bindings from the command line: `--light NAME[:key=value,...]`
//! where values are numbers or bracketed vectors (`lightcolor=[1,1,1,1]`)
//! and the key `position` is the light's eye-space position.

use crate::ir::build::LightBinding;
use crate::suggest::{self, Candidate};
use crate::syntax::ast::FnKind;
use crate::types::Type;
use crate::Analysis;

#[derive(Clone, Debug, PartialEq)]
pub struct LightSpec {
    pub shader: String,
    pub position: Option<[f64; 4]>,
    pub values: Vec<(String, Vec<f64>)>,
}

fn number(s: &str) -> Result<f64, String> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| format!("`{}` is not a number", s.trim()))
}

fn value(s: &str) -> Result<Vec<f64>, String> {
    let s = s.trim();
    match s.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
        Some(inner) => inner.split(',').map(number).collect(),
        None => Ok(vec![number(s)?]),
    }
}

/// Parses one `--light` argument.
pub fn parse_light(spec: &str) -> Result<LightSpec, String> {
    let (name, rest) = spec.split_once(':').unwrap_or((spec, ""));
    let name = name.trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(format!("bad light shader name `{name}` in `{spec}`"));
    }
    let mut out = LightSpec { shader: name.to_string(), position: None, values: Vec::new() };
    // Split at commas outside brackets.
    let (mut depth, mut start) = (0i32, 0usize);
    let mut items = Vec::new();
    for (i, c) in rest.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&rest[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    if depth != 0 {
        return Err(format!("unbalanced brackets in `{spec}`"));
    }
    items.push(&rest[start..]);
    for item in items.into_iter().filter(|s| !s.trim().is_empty()) {
        let (k, v) = item.split_once('=').ok_or_else(|| format!("expected `name=value`, found `{}`", item.trim()))?;
        let v = value(v)?;
        if k.trim() == "position" {
            let p: [f64; 4] = match v.as_slice() {
                [x, y, z] => [*x, *y, *z, 1.0],
                [x, y, z, w] => [*x, *y, *z, *w],
                _ => return Err(format!("`position` takes 3 or 4 numbers, found {}", v.len())),
            };
            out.position = Some(p);
        } else {
            out.values.push((k.trim().to_string(), v));
        }
    }
    Ok(out)
}

/// Resolves specs against the light shaders of an analysis. Errors carry a
/// stable `bind-*` code in their text.
pub fn resolve(a: &Analysis, specs: &[LightSpec]) -> Result<Vec<LightBinding>, Vec<String>> {
    let mut errors = Vec::new();
    let mut out = Vec::new();
    let lights = a.shaders(FnKind::LightShader);
    for spec in specs {
        let position = spec.position.unwrap_or([0.0, 0.0, 0.0, 1.0]);
        if spec.shader == "default_light" {
            out.push(LightBinding { shader: None, position, values: Vec::new() });
            continue;
        }
        let Some(&f) = lights.iter().find(|&&f| a.ast.function(f).name.name == spec.shader) else {
            let names: Vec<&str> = lights.iter().map(|&f| a.ast.function(f).name.name.as_str()).collect();
            let best = suggest::rank(&spec.shader, names.iter().map(|n| Candidate { name: n, fits: true }));
            let hint = best.first().map_or(String::new(), |b| format!("; did you mean `{b}`?"));
            errors.push(format!(
                "[bind-unknown-light] no light shader `{}`{hint} (light shaders: {})",
                spec.shader,
                if names.is_empty() { "none; add a file with --light-file".to_string() } else { names.join(", ") }
            ));
            continue;
        };
        let func = a.ast.function(f);
        for (k, v) in &spec.values {
            let Some(p) = func.params.iter().find(|p| p.name.name == *k) else {
                let names: Vec<&str> = func.params.iter().map(|p| p.name.name.as_str()).collect();
                errors.push(format!(
                    "[bind-unknown-parameter] light shader `{}` has no parameter `{k}` (parameters: {})",
                    spec.shader,
                    names.join(", ")
                ));
                continue;
            };
            let want = match p.ty {
                Some(Type::Float(n) | Type::Clampf(n)) => n as usize,
                Some(t) => {
                    errors.push(format!(
                        "[bind-value] parameter `{k}` of `{}` is a `{t}`; only float values can be bound",
                        spec.shader
                    ));
                    continue;
                }
                None => continue,
            };
            if v.len() != want {
                errors.push(format!(
                    "[bind-value] parameter `{k}` of `{}` takes {want} number(s), found {}",
                    spec.shader,
                    v.len()
                ));
            }
        }
        out.push(LightBinding { shader: Some(f), position, values: spec.values.clone() });
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_vectors_scalars_and_position() {
        let s = parse_light("simple_light:position=[0,0,5,1],lightcolor=[1,0.5,1,1],ac=1,al=0.01").unwrap();
        assert_eq!(s.shader, "simple_light");
        assert_eq!(s.position, Some([0.0, 0.0, 5.0, 1.0]));
        assert_eq!(
            s.values,
            vec![("lightcolor".into(), vec![1.0, 0.5, 1.0, 1.0]), ("ac".into(), vec![1.0]), ("al".into(), vec![0.01])]
        );
        assert_eq!(parse_light("l:position=[1,2,3]").unwrap().position, Some([1.0, 2.0, 3.0, 1.0]));
        assert_eq!(parse_light("default_light").unwrap().values, vec![]);
    }

    #[test]
    fn rejects_malformed_specs() {
        assert!(parse_light("l:c=[1,2").is_err());
        assert!(parse_light("l:c").is_err());
        assert!(parse_light("l:c=abc").is_err());
        assert!(parse_light("l:position=[1,2]").is_err());
        assert!(parse_light("l x:c=1").is_err());
        assert!(parse_light("l:c=inf").is_err());
    }
}
