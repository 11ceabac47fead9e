//! `rtsl build`: binding, stage split and code generation.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use rtsl_compiler::backend::{artifacts, Artifact, Error};
use rtsl_compiler::{ir, Analysis};

use crate::render;
use rtsl_compiler::project;

/// `--target`: the compiler's artifacts, with their descriptions as help.
fn target_parser() -> impl clap::builder::TypedValueParser<Value = Artifact> {
    use clap::builder::TypedValueParser;
    let values = Artifact::ALL.map(|a| clap::builder::PossibleValue::new(a.name()).help(a.describe()));
    clap::builder::PossibleValuesParser::new(values).map(|s| Artifact::from_name(&s).unwrap_or(Artifact::Wgsl))
}

/// What to compile and with which bindings (shared by `build` and `cost`).
#[derive(clap::Args, Clone)]
pub struct BindArgs {
    /// The shader file.
    pub file: PathBuf,
    /// Bind a light (repeatable): `NAME[:position=[x,y,z,w],param=value,...]`,
    /// e.g. `simple_light:position=[0,0,5,1],lightcolor=[1,1,1,1],ac=1,al=0.01`.
    /// Without any, the lights of `rtsl.toml`, else the default headlight.
    #[arg(long = "light", value_name = "SPEC")]
    pub lights: Vec<String>,
    /// A file with light shaders to bind from (repeatable).
    #[arg(long = "light-file", value_name = "FILE")]
    pub light_files: Vec<PathBuf>,
    /// A deformation shader to bind: its result replaces `__position`.
    #[arg(long, value_name = "NAME")]
    pub deformation: Option<String>,
    /// The surface shader, when the file has several.
    #[arg(long, value_name = "NAME")]
    pub shader: Option<String>,
    /// Extra include directory (repeatable).
    #[arg(short = 'I', long = "include", value_name = "DIR")]
    pub include: Vec<PathBuf>,
    /// Read includes anywhere on disk, not only inside the project (the
    /// directory of `rtsl.toml`, else of the file) and the `-I` directories.
    #[arg(long)]
    pub allow_include_anywhere: bool,
}

#[derive(clap::Args)]
pub struct BuildArgs {
    #[command(flatten)]
    pub bind: BindArgs,
    /// What to produce.
    #[arg(long, value_parser = target_parser(), default_value = "wgsl")]
    target: Artifact,
    /// Write files into this directory instead of standard output.
    #[arg(short = 'o', long = "out-dir", value_name = "DIR")]
    out_dir: Option<PathBuf>,
}

fn fail(code: u8, msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

/// Loads, checks, binds and lowers; prints diagnostics on standard error.
/// On failure, the exit status to return.
pub fn prepare(args: &BindArgs) -> Result<(Analysis, ir::Program), ExitCode> {
    let text = match std::fs::read_to_string(&args.file) {
        Ok(t) => t,
        Err(e) => return Err(fail(2, format!("{}: {e}", args.file.display()))),
    };
    // The project file adds light files, include directories and, when no
    // --light is given, the lights to bind.
    let project_file = project::discover(&args.file);
    let project = match &project_file {
        Some(path) => match project::load(path) {
            Ok(p) => p,
            Err(e) => return Err(fail(2, e)),
        },
        None => project::Project::default(),
    };
    let over = project::Overrides {
        include: args.include.clone(),
        light_files: args.light_files.clone(),
        lights: args.lights.clone(),
        lights_label: "--light".to_string(),
        deformation: args.deformation.clone(),
        deformation_label: "--deformation".to_string(),
        ..project::Overrides::default()
    };
    let config = project::Config::new(&project, &over);
    let loader = project::loader(&args.file, project_file.as_deref(), &config, args.allow_include_anywhere);
    let bound = project::analyze_bound(&args.file, text, &loader, &config, None);
    let (mut a, lights, deformation, setup) = (bound.analysis, bound.lights, bound.deformation, bound.setup);
    let color = std::io::stderr().is_terminal();
    let show = |a: &rtsl_compiler::Analysis| {
        if !a.diagnostics.is_empty() {
            eprint!("{}", render::human::render(std::slice::from_ref(a), color));
        }
    };
    if a.errors() > 0 {
        show(&a);
        return Err(fail(1, format!("{}: {} error(s); nothing built", args.file.display(), a.errors())));
    }
    let shader = match a.select_shader(args.shader.as_deref()) {
        Ok(s) => s,
        Err(e) => return Err(fail(2, format!("{}: {e}", args.file.display()))),
    };
    if !setup.is_empty() {
        // Binding problems are problems with the command: exit status 2.
        a.diagnostics.extend(setup);
        show(&a);
        return Err(ExitCode::from(2));
    }
    let program = match a.lower_with(shader, &lights, deformation) {
        Ok(p) => p,
        Err(diags) => {
            a.diagnostics = diags;
            show(&a);
            return Err(fail(1, "the shader does not check with these lights"));
        }
    };
    let warnings = rtsl_compiler::lower::dead_parameters(&a, shader, &program);
    a.diagnostics.extend(warnings);
    show(&a);
    Ok((a, program))
}

/// `target-unsupported`: nothing is written and the exit status is 1.
fn not_expressible(mut a: Analysis, program: &ir::Program, target: Artifact, e: &Error) -> ExitCode {
    a.diagnostics = vec![rtsl_compiler::review::target_unsupported(&a, program, target.name(), e)];
    eprint!("{}", render::human::render(std::slice::from_ref(&a), std::io::stderr().is_terminal()));
    ExitCode::from(1)
}

pub fn run(args: &BuildArgs) -> ExitCode {
    let (a, program) = match prepare(&args.bind) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let outputs = match artifacts(&program, &a.sources, args.target) {
        Ok(o) => o,
        Err(e) => return not_expressible(a, &program, args.target, &e),
    };
    match &args.out_dir {
        None => {
            for (i, (name, text)) in outputs.iter().enumerate() {
                if i > 0 {
                    // A comment in the dialect of the next program.
                    let mark = if name.ends_with(".arbfp") || name.ends_with(".fp1") { "#" } else { "//" };
                    println!("{mark} ---- {name} ----");
                }
                print!("{text}");
            }
        }
        Some(dir) => {
            if let Err(e) = std::fs::create_dir_all(dir) {
                return fail(2, format!("{}: {e}", dir.display()));
            }
            for (name, text) in &outputs {
                let path = dir.join(name);
                if let Err(e) = std::fs::write(&path, text) {
                    return fail(2, format!("{}: {e}", path.display()));
                }
                eprintln!("wrote {}", path.display());
            }
        }
    }
    ExitCode::SUCCESS
}
