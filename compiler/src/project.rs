//! `rtsl.toml`: a project file beside the shaders, found by walking up from
//! the shader's directory. It names light files, include directories and the
//! lights `rtsl build` binds when no `--light` is given.
//!
//! ```toml
//! light_files = ["lights/common.rtsl"]
//! include = ["include"]
//! deformation = "ripple"
//! profile = "arb"
//!
//! [budget.fragment]
//! instructions = 120
//!
//! [[light]]
//! shader = "simple_light"
//! position = [0, 0, 5, 1]
//! values = { lightcolor = [1, 1, 1, 1], ac = 1, al = 0.01 }
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

pub const FILE_NAME: &str = "rtsl.toml";

#[derive(Deserialize, Default, Debug)]
#[serde(deny_unknown_fields)]
struct Raw {
    #[serde(default)]
    light_files: Vec<PathBuf>,
    #[serde(default)]
    include: Vec<PathBuf>,
    #[serde(default)]
    light: Vec<RawLight>,
    deformation: Option<String>,
    /// The hardware profile for `cost` and budgets (default `nv30`).
    profile: Option<String>,
    /// `[budget]` with `[budget.fragment]` style tables: counter = max.
    #[serde(default)]
    budget: BTreeMap<String, BTreeMap<String, u32>>,
    /// `[format]`: `width = 100`.
    #[serde(default)]
    format: RawFormat,
}

#[derive(Deserialize, Debug, Default)]
#[serde(deny_unknown_fields)]
struct RawFormat {
    width: Option<usize>,
}

/// The line widths `[format] width` may set.
pub const FORMAT_WIDTHS: std::ops::RangeInclusive<usize> = 40..=400;

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RawLight {
    shader: String,
    position: Option<Vec<f64>>,
    #[serde(default)]
    values: BTreeMap<String, Value>,
}

#[derive(Deserialize, Debug)]
#[serde(untagged)]
enum Value {
    One(f64),
    Many(Vec<f64>),
}

/// A loaded project file, paths resolved against its directory.
#[derive(Clone, Debug, Default)]
pub struct Project {
    pub light_files: Vec<PathBuf>,
    pub include: Vec<PathBuf>,
    /// Lights, as `--light` spec text.
    pub lights: Vec<String>,
    /// The deformation shader `rtsl build` binds when `--deformation` is not given.
    pub deformation: Option<String>,
    /// Budgets as `stage.counter=max`.
    pub budget: Vec<String>,
    /// The hardware profile named by the project, if any.
    pub profile: Option<String>,
    /// `rtsl fmt`'s line width (`[format] width`), if set.
    pub format_width: Option<usize>,
}

/// The nearest `rtsl.toml` at or above `start`'s directory.
pub fn discover(start: &Path) -> Option<PathBuf> {
    // An editor's unsaved buffer has no file yet: start from its directory.
    let abs = match std::fs::canonicalize(start) {
        Ok(p) => p,
        Err(_) => std::fs::canonicalize(start.parent()?).ok()?,
    };
    let mut dir = if abs.is_dir() { abs.as_path() } else { abs.parent()? };
    loop {
        let candidate = dir.join(FILE_NAME);
        if candidate.is_file() {
            return Some(candidate);
        }
        dir = dir.parent()?;
    }
}

pub fn load(path: &Path) -> Result<Project, String> {
    // A project file is read only if it is a regular file in its own
    // directory: one that links elsewhere (`rtsl.toml -> /etc/passwd` in a
    // checked-out repository) would be quoted in the parse error.
    let dir = path.parent().map(|d| if d.as_os_str().is_empty() { Path::new(".") } else { d });
    let inside = match (std::fs::canonicalize(path), dir.map(std::fs::canonicalize)) {
        (Ok(file), Some(Ok(dir))) => file.parent() == Some(dir.as_path()) && file.is_file(),
        _ => false,
    };
    if !inside {
        return Err(format!(
            "{}: not read: it is not a regular file in its own directory (a link elsewhere?)",
            path.display()
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let raw: Raw = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut lights = Vec::new();
    for l in raw.light {
        let position = match l.position.as_deref() {
            None => None,
            Some([x, y, z]) => Some([*x, *y, *z, 1.0]),
            Some([x, y, z, w]) => Some([*x, *y, *z, *w]),
            Some(p) => {
                return Err(format!(
                    "{}: light `{}`: `position` takes 3 or 4 numbers, found {}",
                    path.display(),
                    l.shader,
                    p.len()
                ))
            }
        };
        let list = |v: &[f64]| format!("[{}]", v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(","));
        let mut items: Vec<String> = position.iter().map(|p| format!("position={}", list(p))).collect();
        for (k, v) in l.values {
            items.push(match v {
                Value::One(x) => format!("{k}={x}"),
                Value::Many(v) => format!("{k}={}", list(&v)),
            });
        }
        lights.push(if items.is_empty() { l.shader } else { format!("{}:{}", l.shader, items.join(",")) });
    }
    if let Some(w) = raw.format.width.filter(|w| !FORMAT_WIDTHS.contains(w)) {
        return Err(format!(
            "{}: `[format] width = {w}`: the width must be {} to {}",
            path.display(),
            FORMAT_WIDTHS.start(),
            FORMAT_WIDTHS.end()
        ));
    }
    Ok(Project {
        format_width: raw.format.width,
        light_files: raw.light_files.into_iter().map(|p| base.join(p)).collect(),
        include: raw.include.into_iter().map(|p| base.join(p)).collect(),
        lights,
        deformation: raw.deformation,
        profile: raw.profile,
        budget: raw
            .budget
            .into_iter()
            .flat_map(|(stage, counters)| counters.into_iter().map(move |(c, max)| format!("{stage}.{c}={max}")))
            .collect(),
    })
}

/// The profile to use for `file`: the flag, else its project's, else `nv30`.
pub fn profile_name(flag: Option<&str>, file: &Path) -> Result<String, String> {
    if let Some(f) = flag {
        return Ok(f.to_string());
    }
    let from_project = match discover(file) {
        Some(path) => load(&path)?.profile,
        None => None,
    };
    Ok(from_project.unwrap_or_else(|| "nv30".to_string()))
}

/// What the caller adds to a project: command-line flags or editor
/// settings. Lists are added to the project's; a non-empty `lights` and a
/// given `deformation` or `profile` replace the project's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pub include: Vec<PathBuf>,
    pub light_files: Vec<PathBuf>,
    /// `--light` specs, and what to call them in diagnostics (`--light`).
    pub lights: Vec<String>,
    pub lights_label: String,
    /// A deformation shader, and what to call it (`--deformation`).
    pub deformation: Option<String>,
    pub deformation_label: String,
    pub profile: Option<String>,
    /// `stage.counter=max`.
    pub budgets: Vec<String>,
}

/// Everything a file is analysed, bound and measured with.
#[derive(Clone, Debug, Default)]
pub struct Config {
    pub options: crate::Options,
    /// (where it comes from, `--light` spec).
    pub lights: Vec<(String, String)>,
    /// (where it comes from, shader name).
    pub deformation: Option<(String, String)>,
    pub profile: String,
    pub budgets: Vec<crate::review::Budget>,
    /// An unknown profile or a malformed budget.
    pub problem: Option<String>,
    /// `[format] width`, if the project sets it.
    pub format_width: Option<usize>,
}

impl Config {
    pub fn new(project: &Project, over: &Overrides) -> Config {
        let mut c = Config { format_width: project.format_width, ..Config::default() };
        c.options.include_dirs = over.include.iter().chain(&project.include).cloned().collect();
        c.options.light_files = over.light_files.iter().chain(&project.light_files).cloned().collect();
        c.lights = if over.lights.is_empty() {
            project.lights.iter().map(|l| ("rtsl.toml light".to_string(), l.clone())).collect()
        } else {
            over.lights.iter().map(|l| (over.lights_label.clone(), l.clone())).collect()
        };
        c.deformation = match (&over.deformation, &project.deformation) {
            (Some(d), _) => Some((over.deformation_label.clone(), d.clone())),
            (None, Some(d)) => Some(("rtsl.toml deformation".to_string(), d.clone())),
            (None, None) => None,
        };
        c.profile = over.profile.clone().or_else(|| project.profile.clone()).unwrap_or_else(|| "nv30".to_string());
        if rtsl_backend::cost::profile(&c.profile).is_none() {
            let names = rtsl_backend::cost::profile_names().join(", ");
            c.problem = Some(format!("unknown profile `{}`; profiles: {names}", c.profile));
        }
        for b in over.budgets.iter().chain(&project.budget) {
            match crate::review::parse_budget(b) {
                Ok(b) => c.budgets.push(b),
                Err(e) => c.problem = Some(format!("budget `{b}`: {e}")),
            }
        }
        c
    }
}

/// The loader the command-line tools read a file's includes with: the
/// project's directory (of `project_file`, else of `path`), the include
/// directories and the light files' directories; anywhere when allowed.
pub fn loader(path: &Path, project_file: Option<&Path>, config: &Config, anywhere: bool) -> crate::ProjectLoader {
    let home = project_file.or(Some(path)).and_then(Path::parent).map(Path::to_path_buf);
    let home = home.map(|h| if h.as_os_str().is_empty() { PathBuf::from(".") } else { h });
    let roots = home
        .into_iter()
        .chain(config.options.include_dirs.iter().cloned())
        .chain(config.options.light_files.iter().filter_map(|f| f.parent().map(Path::to_path_buf)))
        .map(|d| if d.as_os_str().is_empty() { PathBuf::from(".") } else { d });
    crate::ProjectLoader::new(roots, anywhere)
}

/// A file analysed with its configuration, its lights and deformation bound.
pub struct Bound {
    pub analysis: crate::Analysis,
    /// The configured lights, or the default headlight (also when binding
    /// them failed: that is in `setup`, and the file is still analysed).
    pub lights: Vec<crate::lower::LightBinding>,
    pub deformation: Option<crate::syntax::ast::FnId>,
    /// Binding problems (spans in the `<bindings>` pseudo-file).
    pub setup: Vec<crate::Diagnostic>,
}

/// Analyses `text` under `config` and binds its lights and deformation,
/// reusing what an earlier analysis kept when given (see [`crate::analyze_reusing`]).
pub fn analyze_bound(
    path: &Path,
    text: String,
    loader: &dyn crate::Loader,
    config: &Config,
    reuse: Option<&mut crate::Reuse>,
) -> Bound {
    let mut a = crate::analyze_reusing(path, text, loader, &config.options, reuse);
    let before = a.diagnostics.len();
    let lights = if config.lights.is_empty() { None } else { crate::binding::bind_lights(&mut a, &config.lights) };
    let deformation =
        config.deformation.as_ref().and_then(|(label, d)| crate::binding::bind_deformation(&mut a, label, d));
    let setup = a.diagnostics.split_off(before);
    let lights = lights.unwrap_or_else(|| vec![crate::lower::LightBinding::default_light()]);
    Bound { analysis: a, lights, deformation, setup }
}

/// What compiling a bound file finds ([`crate::review::review`]), on its
/// profile.
pub fn review(b: &Bound, config: &Config) -> Vec<crate::Diagnostic> {
    let prof = rtsl_backend::cost::profile(&config.profile);
    crate::review::review(&b.analysis, prof.as_ref(), &config.budgets, &b.lights, b.deformation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_lights_and_resolves_paths() {
        let dir = std::env::temp_dir().join(format!("rtsl-project-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        let file = dir.join(FILE_NAME);
        std::fs::write(
            &file,
            "light_files = [\"lights.rtsl\"]\n[[light]]\nshader = \"simple_light\"\nposition = [0, 0, 5]\nvalues = { lightcolor = [1, 1, 1, 1], ac = 1 }\n",
        )
        .unwrap();
        assert_eq!(discover(&dir.join("sub")), Some(std::fs::canonicalize(&file).unwrap()));
        let p = load(&file).unwrap();
        assert_eq!(p.light_files, vec![dir.join("lights.rtsl")]);
        assert_eq!(p.lights[0], "simple_light:position=[0,0,5,1],ac=1,lightcolor=[1,1,1,1]");
        std::fs::write(&file, "lights = 1\n").unwrap();
        assert!(load(&file).unwrap_err().contains("unknown field"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
