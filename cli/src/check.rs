//! `rtsl check`: the linter for shader libraries.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use rayon::prelude::*;
use rtsl_compiler::{analyze, codes::Code, freqmap, Analysis, Options, Severity};

use crate::render;
use crate::{CheckArgs, Emit, Format};

const EXIT_CLEAN: u8 = 0;
const EXIT_FAILED: u8 = 1;
const EXIT_USAGE: u8 = 2;

pub fn run(args: &CheckArgs) -> ExitCode {
    if let Some(code) = &args.explain {
        return explain(code);
    }
    let mut files = Vec::new();
    for p in &args.paths {
        if let Err(e) = collect(p, &mut files) {
            eprintln!("error: {}: {e}", p.display());
            return ExitCode::from(EXIT_USAGE);
        }
    }
    let options = Options { include_dirs: args.include.clone(), ..Options::default() };
    if let Some(name) = &args.profile {
        if rtsl_compiler::backend::cost::profile(name).is_none() {
            let names = rtsl_compiler::backend::cost::profile_names().join(", ");
            eprintln!("error: unknown profile `{name}`; profiles: {names}");
            return ExitCode::from(EXIT_USAGE);
        }
    }
    for b in &args.budget {
        if let Err(e) = rtsl_compiler::review::parse_budget(b) {
            eprintln!("error: --budget {b}: {e}");
            return ExitCode::from(EXIT_USAGE);
        }
    }
    if let Some(Emit::Frequencies) = args.emit {
        return emit_frequencies(args, &files, &options);
    }
    let results: Vec<Result<Analysis, String>> = files
        .par_iter()
        .map(|path| {
            let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
            check_file(path, text, args)
        })
        .collect();
    let mut analyses = Vec::new();
    for r in results {
        match r {
            Ok(a) => analyses.push(a),
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(EXIT_USAGE);
            }
        }
    }
    once_per_included_file(&mut analyses);
    let color = args.format == Format::Human && std::io::stdout().is_terminal();
    let mut stdout = std::io::BufWriter::new(std::io::stdout().lock());
    let _ = match args.format {
        Format::Human => stdout.write_all(render::human::render(&analyses, color).as_bytes()),
        Format::Json => stdout.write_all(render::json::render(&analyses).as_bytes()),
        Format::Sarif => render::sarif::write(&analyses, &mut stdout),
        Format::Github => stdout.write_all(render::github::render(&analyses).as_bytes()),
    };
    let errors: usize = analyses.iter().map(|a| a.errors()).sum();
    let warnings: usize = analyses.iter().map(|a| a.diagnostics.len()).sum::<usize>() - errors;
    if matches!(args.format, Format::Human | Format::Github) {
        let _ = writeln!(stdout, "{}", render::summary(analyses.len(), errors, warnings));
    }
    if errors > 0 || (args.deny_warnings && warnings > 0) {
        ExitCode::from(EXIT_FAILED)
    } else {
        ExitCode::from(EXIT_CLEAN)
    }
}

/// Files named directly, or `.rtsl` files under a directory (sorted),
/// skipping hidden entries and not following directory links.
pub(crate) fn collect(path: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let meta = std::fs::metadata(path)?;
    if meta.is_file() {
        out.push(path.to_path_buf());
        return Ok(());
    }
    let mut entries: Vec<(PathBuf, std::fs::FileType)> =
        std::fs::read_dir(path)?.filter_map(|e| e.ok().and_then(|e| Some((e.path(), e.file_type().ok()?)))).collect();
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    for (p, ty) in entries {
        let hidden = p.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if hidden {
            continue;
        }
        // The entry's own type: a symbolic link to a directory is not
        // descended into (a link to `..` would otherwise loop), while a
        // link to a `.rtsl` file is checked like the file.
        if ty.is_dir() {
            collect(&p, out)?;
        } else if p.extension().is_some_and(|e| e == "rtsl") && (ty.is_file() || ty.is_symlink() && !p.is_dir()) {
            out.push(p);
        }
    }
    Ok(())
}

fn explain(name: &str) -> ExitCode {
    match Code::from_name(name) {
        Some(c) => {
            println!("{} ({})\n\n{}\n\n{}", c.as_str(), c.severity().as_str(), c.summary(), c.doc());
            ExitCode::from(EXIT_CLEAN)
        }
        None => {
            let best = rtsl_compiler::suggest::rank(
                name,
                Code::ALL.iter().map(|c| rtsl_compiler::suggest::Candidate { name: c.as_str(), fits: true }),
            );
            eprint!("error: unknown diagnostic code `{name}`");
            match best.first() {
                Some(b) => eprintln!("; did you mean `{b}`?"),
                None => eprintln!(),
            }
            ExitCode::from(EXIT_USAGE)
        }
    }
}

fn emit_frequencies(args: &CheckArgs, files: &[PathBuf], options: &Options) -> ExitCode {
    if !matches!(args.format, Format::Human | Format::Json) {
        eprintln!("error: --emit frequencies supports --format human or json");
        return ExitCode::from(EXIT_USAGE);
    }
    let [path] = files else {
        eprintln!("error: --emit frequencies takes exactly one file, got {}", files.len());
        return ExitCode::from(EXIT_USAGE);
    };
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let project = rtsl_compiler::project::discover(path);
    let config = rtsl_compiler::project::Config { options: options.clone(), ..Default::default() };
    let loader = rtsl_compiler::project::loader(path, project.as_deref(), &config, args.allow_include_anywhere);
    let a = analyze(path, text, &loader, options);
    let shader = match a.select_shader(args.shader.as_deref()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::from(EXIT_USAGE);
        }
    };
    let map = freqmap::build(&a, shader);
    match args.format {
        Format::Json => println!("{}", serde_json::to_string_pretty(&map).unwrap_or_default()),
        _ => print!("{}", render::human::frequency_table(&map)),
    }
    if a.errors() > 0 {
        eprintln!("note: {} has {} error(s); frequencies may be incomplete", path.display(), a.errors());
    }
    ExitCode::from(if a.diagnostics.iter().any(|d| d.severity == Severity::Error) { EXIT_FAILED } else { EXIT_CLEAN })
}

/// A problem in a file that several checked files include is reported with
/// the first of them only (a library's shared header, checked with each
/// shader, would otherwise repeat it once per shader).
fn once_per_included_file(analyses: &mut [Analysis]) {
    use rtsl_compiler::include::normalize;
    // A checked file's own problems are reported with it, not with its includers.
    let mut seen = std::collections::HashSet::new();
    for a in analyses.iter() {
        let path = normalize(&a.sources.get(a.root).path);
        for d in a.diagnostics.iter().filter(|d| d.primary.span.file == a.root) {
            seen.insert((path.clone(), d.primary.span.start, d.code, d.message.clone()));
        }
    }
    for a in analyses {
        let (root, sources) = (a.root, &a.sources);
        a.diagnostics.retain(|d| {
            let f = d.primary.span.file;
            f == root
                || sources.get(f).path.to_string_lossy().starts_with('<')
                || seen.insert((normalize(&sources.get(f).path), d.primary.span.start, d.code, d.message.clone()))
        });
    }
}

/// One file as its `rtsl.toml` and the flags configure it (the language
/// server does the same with its settings): the analysis, problems with the
/// project's lights, and the profile's limits and budgets.
fn check_file(path: &Path, text: String, args: &CheckArgs) -> Result<Analysis, String> {
    let project_file = rtsl_compiler::project::discover(path);
    let proj = match &project_file {
        Some(file) => rtsl_compiler::project::load(file)?,
        None => rtsl_compiler::project::Project::default(),
    };
    let over = rtsl_compiler::project::Overrides {
        include: args.include.clone(),
        profile: args.profile.clone(),
        budgets: args.budget.clone(),
        ..Default::default()
    };
    let config = rtsl_compiler::project::Config::new(&proj, &over);
    if let Some(p) = &config.problem {
        return Err(format!("{}: {p}", path.display()));
    }
    let loader = rtsl_compiler::project::loader(path, project_file.as_deref(), &config, args.allow_include_anywhere);
    let mut b = rtsl_compiler::project::analyze_bound(path, text, &loader, &config, None);
    let found = rtsl_compiler::project::review(&b, &config);
    let setup = std::mem::take(&mut b.setup);
    let mut a = b.analysis;
    a.diagnostics.extend(setup);
    a.diagnostics.extend(found);
    rtsl_compiler::diagnostic::sort_and_dedup(&mut a.diagnostics);
    Ok(a)
}
