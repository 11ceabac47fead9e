//! Light and deformation bindings from the command line and `rtsl.toml`:
//! `--light NAME[:key=value,...]`, where values are numbers or bracketed
//! vectors (`lightcolor=[1,1,1,1]`) and the key `position` is the light's
//! eye-space position. Problems are diagnostics (`bind-*`) whose spans point
//! into the binding text, shown as a file named `<bindings>`.

use std::ops::Range;

use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::lower::LightBinding;
use crate::source::{FileId, Span};
use crate::suggest::{self, Candidate};
use crate::syntax::ast::{FnId, FnKind};
use crate::Analysis;
use rtsl_ir::types::Type;

#[derive(Clone, Debug, PartialEq)]
pub struct LightSpec {
    pub shader: String,
    pub position: Option<[f64; 4]>,
    pub values: Vec<(String, Vec<f64>)>,
    /// Byte ranges in the spec text: the name, and each value's key.
    pub name_at: Range<usize>,
    pub keys_at: Vec<Range<usize>>,
}

impl LightSpec {
    /// A spec from structured data (a project file): no source ranges.
    pub fn new(shader: String, position: Option<[f64; 4]>, values: Vec<(String, Vec<f64>)>) -> LightSpec {
        let keys_at = vec![0..0; values.len()];
        LightSpec { shader, position, values, name_at: 0..0, keys_at }
    }
}

/// A parse error and where in the spec text it is.
#[derive(Clone, Debug, PartialEq)]
pub struct SpecError {
    pub message: String,
    pub at: Range<usize>,
}

fn number(s: &str, at: Range<usize>) -> Result<f64, SpecError> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| SpecError { message: format!("`{}` is not a number", s.trim()), at })
}

fn value(s: &str, start: usize) -> Result<Vec<f64>, SpecError> {
    let t = s.trim();
    let at = start..start + s.len();
    match t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
        Some(inner) => inner.split(',').map(|x| number(x, at.clone())).collect(),
        None => Ok(vec![number(t, at)?]),
    }
}

/// Parses one `--light` argument.
pub fn parse_light(spec: &str) -> Result<LightSpec, SpecError> {
    let (name, rest, rest_at) = match spec.find(':') {
        Some(i) => (&spec[..i], &spec[i + 1..], i + 1),
        None => (spec, "", spec.len()),
    };
    let lead = name.len() - name.trim_start().len();
    let name_at = lead..lead + name.trim().len();
    let name = name.trim();
    if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        return Err(SpecError { message: format!("bad light shader name `{name}`"), at: 0..spec.len().max(1) });
    }
    let mut out =
        LightSpec { shader: name.to_string(), position: None, values: Vec::new(), name_at, keys_at: Vec::new() };
    // Split at commas outside brackets.
    let (mut depth, mut start) = (0i32, 0usize);
    let mut items = Vec::new();
    for (i, c) in rest.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            ',' if depth == 0 => {
                items.push((start, &rest[start..i]));
                start = i + 1;
            }
            _ => {}
        }
    }
    if depth != 0 {
        return Err(SpecError { message: "unbalanced brackets".to_string(), at: rest_at..spec.len() });
    }
    items.push((start, &rest[start..]));
    for (off, item) in items.into_iter().filter(|(_, s)| !s.trim().is_empty()) {
        let at = rest_at + off;
        let Some(eq) = item.find('=') else {
            return Err(SpecError {
                message: format!("expected `name=value`, found `{}`", item.trim()),
                at: at..at + item.len(),
            });
        };
        let (k, v) = (&item[..eq], &item[eq + 1..]);
        let v = value(v, at + eq + 1)?;
        let k_lead = k.len() - k.trim_start().len();
        let key_at = at + k_lead..at + k_lead + k.trim().len();
        if k.trim() == "position" {
            let p: [f64; 4] = match v.as_slice() {
                [x, y, z] => [*x, *y, *z, 1.0],
                [x, y, z, w] => [*x, *y, *z, *w],
                _ => {
                    return Err(SpecError {
                        message: format!("`position` takes 3 or 4 numbers, found {}", v.len()),
                        at: key_at.start..at + item.len(),
                    })
                }
            };
            out.position = Some(p);
        } else {
            out.values.push((k.trim().to_string(), v));
            out.keys_at.push(key_at);
        }
    }
    Ok(out)
}

/// The binding text as a source file: one `label spec` line per binding.
struct BindingFile {
    file: FileId,
    /// Byte offset of each spec's text in the file.
    starts: Vec<usize>,
}

impl BindingFile {
    fn span(&self, i: usize, r: &Range<usize>) -> Span {
        let s = self.starts[i];
        Span::new(self.file, s + r.start, s + r.end.max(r.start))
    }
}

fn binding_file(a: &mut Analysis, bindings: &[(String, String)]) -> BindingFile {
    let mut text = String::new();
    let mut starts = Vec::new();
    for (label, spec) in bindings {
        text.push_str(label);
        text.push(' ');
        starts.push(text.len());
        text.push_str(spec);
        text.push('\n');
    }
    let file = a.sources.add("<bindings>", text);
    BindingFile { file, starts }
}

/// Parses and resolves light bindings, each given as (label, spec text), e.g.
/// `("--light", "simple_light:ac=1")`. On any problem the diagnostics are
/// added to `a.diagnostics` and `None` is returned.
pub fn bind_lights(a: &mut Analysis, bindings: &[(String, String)]) -> Option<Vec<LightBinding>> {
    let mut specs = Vec::new();
    let mut errors = Vec::new();
    for (i, (_, text)) in bindings.iter().enumerate() {
        match parse_light(text) {
            Ok(s) => specs.push((i, s)),
            Err(e) => errors.push((i, Code::BindSyntax, e.message, e.at, Vec::new())),
        }
    }
    let mut out = Vec::new();
    for (i, spec) in &specs {
        match resolve_one(a, spec) {
            Ok(l) => out.push(l),
            Err(es) => errors.extend(es.into_iter().map(|(c, m, at, notes)| (*i, c, m, at, notes))),
        }
    }
    if errors.is_empty() {
        return Some(out);
    }
    let f = binding_file(a, bindings);
    for (i, code, message, at, notes) in errors {
        let mut d = Diagnostic::new(code, f.span(i, &at), message).label("in this binding");
        for n in notes {
            d = d.note(n);
        }
        a.diagnostics.push(d);
    }
    None
}

type Problem = (Code, String, Range<usize>, Vec<String>);

fn resolve_one(a: &Analysis, spec: &LightSpec) -> Result<LightBinding, Vec<Problem>> {
    let position = spec.position.unwrap_or([0.0, 0.0, 0.0, 1.0]);
    if spec.shader == "default_light" {
        return Ok(LightBinding { shader: None, position, values: Vec::new() });
    }
    let lights = a.shaders(FnKind::LightShader);
    let Some(&f) = lights.iter().find(|&&f| a.ast.function(f).name.name == spec.shader) else {
        let names: Vec<&str> = lights.iter().map(|&f| a.ast.function(f).name.name.as_str()).collect();
        let best = suggest::rank(&spec.shader, names.iter().map(|n| Candidate { name: n, fits: true }));
        let hint = best.first().map_or(String::new(), |b| format!("; did you mean `{b}`?"));
        let list = if names.is_empty() { "none: add a file with --light-file".to_string() } else { names.join(", ") };
        return Err(vec![(
            Code::BindUnknownLight,
            format!("no light shader `{}`{hint}", spec.shader),
            spec.name_at.clone(),
            vec![format!("light shaders: {list}; `default_light` is the built-in headlight")],
        )]);
    };
    let func = a.ast.function(f);
    let mut problems = Vec::new();
    for ((k, v), at) in spec.values.iter().zip(&spec.keys_at) {
        let Some(p) = func.params.iter().find(|p| p.name.name == *k) else {
            let names: Vec<&str> = func.params.iter().map(|p| p.name.name.as_str()).collect();
            problems.push((
                Code::BindUnknownParameter,
                format!("light shader `{}` has no parameter `{k}`", spec.shader),
                at.clone(),
                vec![format!("parameters: {}", names.join(", "))],
            ));
            continue;
        };
        match p.ty {
            Some(Type::Float(n) | Type::Clampf(n)) if v.len() != n as usize => problems.push((
                Code::BindValue,
                format!("parameter `{k}` of `{}` takes {n} number(s), found {}", spec.shader, v.len()),
                at.clone(),
                Vec::new(),
            )),
            Some(Type::Float(_) | Type::Clampf(_)) | None => {}
            Some(t) => problems.push((
                Code::BindValue,
                format!("parameter `{k}` of `{}` is a `{t}`; only float values can be bound", spec.shader),
                at.clone(),
                Vec::new(),
            )),
        }
    }
    if problems.is_empty() {
        Ok(LightBinding { shader: Some(f), position, values: spec.values.clone() })
    } else {
        Err(problems)
    }
}

/// Resolves already parsed specs (from a project file or tests).
pub fn resolve(a: &Analysis, specs: &[LightSpec]) -> Result<Vec<LightBinding>, Vec<String>> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for s in specs {
        match resolve_one(a, s) {
            Ok(l) => out.push(l),
            Err(es) => errors.extend(es.into_iter().map(|(c, m, _, _)| format!("[{c}] {m}"))),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// Finds the deformation shader `name`; on failure adds a diagnostic.
pub fn bind_deformation(a: &mut Analysis, label: &str, name: &str) -> Option<FnId> {
    let found = a.shaders(FnKind::DeformationShader).into_iter().find(|&f| a.ast.function(f).name.name == name);
    if found.is_none() {
        let names: Vec<String> =
            a.shaders(FnKind::DeformationShader).iter().map(|&f| a.ast.function(f).name.name.clone()).collect();
        let f = binding_file(a, &[(label.to_string(), name.to_string())]);
        let d = Diagnostic::new(
            Code::BindUnknownDeformation,
            f.span(0, &(0..name.len())),
            format!("no deformation shader `{name}`"),
        )
        .label("in this binding")
        .note(format!("deformation shaders: {}", if names.is_empty() { "none".to_string() } else { names.join(", ") }));
        a.diagnostics.push(d);
    }
    found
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
        assert_eq!(s.keys_at[1], 55..57, "the key `ac`");
        assert_eq!(parse_light("l:position=[1,2,3]").unwrap().position, Some([1.0, 2.0, 3.0, 1.0]));
        assert_eq!(parse_light("default_light").unwrap().values, vec![]);
    }

    #[test]
    fn rejects_malformed_specs_with_ranges() {
        assert!(parse_light("l:c=[1,2").is_err());
        assert_eq!(parse_light("l:c").unwrap_err().at, 2..3);
        assert!(parse_light("l:c=abc").is_err());
        assert!(parse_light("l:position=[1,2]").is_err());
        assert!(parse_light("l x:c=1").is_err());
        assert!(parse_light("l:c=inf").is_err());
    }
}
