//! `rtsl fmt`: rewrites shaders in the one layout of `rtsl_compiler::format`.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use rayon::prelude::*;
use rtsl_compiler::format::{format_with, Options};

use crate::check::collect;

const EXIT_CLEAN: u8 = 0;
const EXIT_CHANGED: u8 = 1;
const EXIT_FAILED: u8 = 2;

#[derive(clap::Args)]
pub struct FmtArgs {
    /// Files or directories (searched recursively for `.rtsl`); `-` formats
    /// standard input to standard output.
    #[arg(required_unless_present = "stdin", conflicts_with = "stdin")]
    paths: Vec<PathBuf>,
    /// Write nothing: list the files that would change, and exit 1 if any would.
    #[arg(long)]
    check: bool,
    /// Format standard input to standard output.
    #[arg(long)]
    stdin: bool,
}

pub fn run(args: &FmtArgs) -> ExitCode {
    let dash = Path::new("-");
    if args.stdin || args.paths.iter().any(|p| p == dash) {
        if args.paths.len() > 1 {
            eprintln!("error: `-` cannot be combined with other paths");
            return ExitCode::from(EXIT_FAILED);
        }
        return stdin(args.check);
    }
    let mut failed = false;
    let mut files = Vec::new();
    for p in &args.paths {
        if let Err(e) = collect(p, &mut files) {
            eprintln!("error: {}: {e}", p.display());
            failed = true;
        }
    }
    // Formatting runs in parallel; reports and writes go in file order.
    let results: Vec<Result<Option<String>, String>> = files
        .par_iter()
        .map(|path| {
            let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
            let out = format_with(&text, &options(path)?).map_err(|e| format!("cannot format: {e}"))?;
            Ok((out != text).then_some(out))
        })
        .collect();
    let mut changed = false;
    let mut stdout = std::io::stdout().lock();
    for (path, result) in files.iter().zip(results) {
        match result {
            Ok(None) => {}
            Ok(Some(out)) => {
                changed = true;
                if args.check {
                    let _ = writeln!(stdout, "{}", path.display());
                } else if let Err(e) = std::fs::write(path, out) {
                    eprintln!("error: {}: {e}", path.display());
                    failed = true;
                }
            }
            Err(e) => {
                eprintln!("error: {}: {e}", path.display());
                failed = true;
            }
        }
    }
    exit(failed, args.check && changed)
}

/// The layout for `path`: its project's `[format] width`, else the default.
fn options(path: &Path) -> Result<Options, String> {
    let mut o = Options::default();
    if let Some(file) = rtsl_compiler::project::discover(path) {
        if let Some(w) = rtsl_compiler::project::load(&file)?.format_width {
            o.width = w;
        }
    }
    Ok(o)
}

fn stdin(check: bool) -> ExitCode {
    let mut bytes = Vec::new();
    if let Err(e) = std::io::stdin().read_to_end(&mut bytes) {
        eprintln!("error: <stdin>: {e}");
        return ExitCode::from(EXIT_FAILED);
    }
    let Ok(text) = String::from_utf8(bytes) else {
        eprintln!("error: <stdin>: not UTF-8 text");
        return ExitCode::from(EXIT_FAILED);
    };
    let out = match format_with(&text, &Options::default()) {
        Ok(out) => out,
        Err(e) => {
            eprintln!("error: <stdin>: cannot format: {e}");
            return ExitCode::from(EXIT_FAILED);
        }
    };
    let mut stdout = std::io::stdout().lock();
    if check {
        if out != text {
            let _ = writeln!(stdout, "<stdin>");
        }
        return exit(false, out != text);
    }
    if let Err(e) = stdout.write_all(out.as_bytes()).and_then(|()| stdout.flush()) {
        eprintln!("error: <stdout>: {e}");
        return ExitCode::from(EXIT_FAILED);
    }
    ExitCode::from(EXIT_CLEAN)
}

fn exit(failed: bool, changed: bool) -> ExitCode {
    ExitCode::from(if failed {
        EXIT_FAILED
    } else if changed {
        EXIT_CHANGED
    } else {
        EXIT_CLEAN
    })
}
