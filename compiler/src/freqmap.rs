//! The machine-readable frequency map (`rtsl check --emit frequencies`),
//! schema `rtsl.frequencies/1` (documented in docs/json.md).

use serde::Serialize;

use crate::check::freq::DeclKind;
use crate::syntax::ast::{FnId, FnKind, Level};
use crate::Analysis;

pub const SCHEMA: &str = "rtsl.frequencies/1";

#[derive(Serialize, Debug)]
pub struct FrequencyMap {
    pub schema: &'static str,
    pub file: String,
    pub shader: String,
    pub binding: Binding,
    pub declarations: Vec<Declaration>,
}

#[derive(Serialize, Debug)]
pub struct Binding {
    pub name: &'static str,
    pub lights: Vec<Light>,
}

#[derive(Serialize, Debug)]
pub struct Light {
    pub shader: &'static str,
    pub position: [f64; 4],
}

#[derive(Serialize, Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Position {
    pub file: String,
    pub line: usize,
    pub column: usize,
}

#[derive(Serialize, Debug)]
pub struct Declaration {
    pub name: String,
    pub kind: &'static str,
    pub file: String,
    pub line: usize,
    pub column: usize,
    #[serde(rename = "type")]
    pub ty: String,
    /// `constant`, `primitive group`, `vertex`, `fragment`, or null.
    pub frequency: Option<&'static str>,
    pub perlight: Option<bool>,
    /// Enclosing function or shader; null for file-scope constants.
    pub function: Option<String>,
    /// The innermost call that instantiated this copy; null outside calls.
    pub call_site: Option<Position>,
    /// Every call from the shader down, outermost first.
    pub call_path: Vec<Position>,
}

/// The map for `shader` (a surface shader) under the default binding, plus
/// the file's light and deformation shaders, file-scope constants and
/// functions never called (frequency null).
pub fn build(a: &Analysis, shader: FnId) -> FrequencyMap {
    let pos = |span: crate::Span| {
        let (line, column) = a.sources.line_col(span);
        Position { file: a.sources.get(span.file).path.display().to_string(), line, column }
    };
    let mut decls = Vec::new();
    for (c, _) in a.ast.constants.iter().zip(0..) {
        let p = pos(c.name.span);
        decls.push(Declaration {
            name: c.name.name.clone(),
            kind: "constant",
            file: p.file,
            line: p.line,
            column: p.column,
            ty: c.ty.map_or("?", |t| t.name()).to_string(),
            frequency: Some(Level::Constant.as_str()),
            perlight: Some(false),
            function: None,
            call_site: None,
            call_path: Vec::new(),
        });
    }
    for e in &a.freq.entries {
        let keep = match e.shader {
            None => true,
            Some(s) => s == shader || a.ast.function(s).kind != FnKind::SurfaceShader,
        };
        if !keep {
            continue;
        }
        let p = pos(e.span);
        let path: Vec<Position> = e.call_path.iter().map(|&s| pos(s)).collect();
        decls.push(Declaration {
            name: e.name.clone(),
            kind: match e.kind {
                DeclKind::Variable => "variable",
                DeclKind::Parameter => "parameter",
            },
            file: p.file,
            line: p.line,
            column: p.column,
            ty: e.ty.map_or("?", |t| t.name()).to_string(),
            frequency: e.freq.map(|f| f.level.as_str()),
            perlight: e.freq.map(|f| f.perlight),
            function: Some(a.ast.function(e.function).name.name.clone()),
            call_site: path.last().cloned(),
            call_path: path,
        });
    }
    decls.sort_by(|x, y| (&x.file, x.line, x.column, &x.call_path).cmp(&(&y.file, y.line, y.column, &y.call_path)));
    FrequencyMap {
        schema: SCHEMA,
        file: a.sources.get(a.root).path.display().to_string(),
        shader: a.ast.function(shader).name.name.clone(),
        binding: Binding {
            name: "default",
            lights: vec![Light { shader: "default_light", position: [0.0, 0.0, 0.0, 1.0] }],
        },
        declarations: decls,
    }
}
