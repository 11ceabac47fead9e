//! `rtsl`: the command-line front of the RTSL toolchain.

mod build;
mod check;
mod cost;
mod files;
mod fmt;
mod frames;
mod picture;
mod render;
mod tune;

// The binary's allocator (see the workspace manifest).
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(name = "rtsl", version, about = "Toolchain for the Stanford Real-Time Shading Language")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check shaders: syntax, names, types and computation frequencies.
    Check(CheckArgs),
    /// Compile a surface shader with its lights to GPU programs.
    Build(build::BuildArgs),
    /// Per-stage cost estimates against a hardware profile.
    Cost(cost::CostArgs),
    /// Format shaders in place (comments kept; `--check` only reports).
    Fmt(fmt::FmtArgs),
    /// Render a scene (or a shader on the default scene) to PNG.
    Render(picture::RenderArgs),
    /// Show a scene (or a shader) in a window that follows its files.
    Preview(PreviewArgs),
    /// Speed against error: variants of a shader, costed and measured
    /// against the f64 reference over a scene's pixels.
    Tune(tune::TuneArgs),
    /// Run the language server on standard input and output.
    Lsp,
}

#[derive(clap::Args)]
pub struct PreviewArgs {
    /// A scene file (`.toml`) or a shader (`.rtsl`, on the default scene).
    input: PathBuf,
    /// The surface shader of a `.rtsl` file that has several.
    #[arg(long, value_name = "NAME")]
    shader: Option<String>,
    /// Picture size (default: fit the window).
    #[arg(long, value_name = "WxH", value_parser = picture::parse_size)]
    size: Option<[u32; 2]>,
    /// Save a screenshot of the window to this PNG, then close.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// Frames to show before the screenshot.
    #[arg(long, value_name = "N", default_value_t = 30)]
    after: u32,
    /// Start at this time in seconds (default: the scene's).
    #[arg(long, value_name = "T")]
    time: Option<f64>,
    /// Start with the time stopped.
    #[arg(long)]
    paused: bool,
    /// Say on standard error when the first frame is shown and on reloads.
    #[arg(short = 'v', long)]
    verbose: bool,
    /// The hardware profile of the cost panel: nv30, arb or modern.
    #[arg(long, default_value = "nv30")]
    profile: String,
    /// Open the error view (|GPU − f64 reference|) with the first frame.
    #[arg(long)]
    error_view: bool,
    /// Do not listen for the language server's unsaved buffers (and other
    /// tools) on a socket in the runtime directory.
    #[arg(long)]
    no_listen: bool,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Source snippets, rustc style (colour on a terminal).
    Human,
    /// `rtsl.diagnostics/1` (or `rtsl.frequencies/1` with --emit).
    Json,
    /// SARIF 2.1.0, for code-scanning dashboards.
    Sarif,
    /// GitHub Actions workflow annotations.
    Github,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum Emit {
    /// Every declaration with its inferred frequency.
    Frequencies,
}

#[derive(clap::Args)]
pub struct CheckArgs {
    /// Files or directories (searched recursively for `.rtsl`).
    #[arg(required_unless_present = "explain")]
    paths: Vec<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "human")]
    format: Format,
    /// Treat warnings as errors for the exit status.
    #[arg(long)]
    deny_warnings: bool,
    /// Print the documentation of a diagnostic code and exit.
    #[arg(long, value_name = "CODE")]
    explain: Option<String>,
    /// Emit an analysis result instead of diagnostics (one file).
    #[arg(long, value_enum)]
    emit: Option<Emit>,
    /// The shader to analyse (default: the only surface shader of the file).
    #[arg(long, value_name = "NAME")]
    shader: Option<String>,
    /// Extra include directory (repeatable), searched after the file's own.
    #[arg(short = 'I', long = "include", value_name = "DIR")]
    include: Vec<PathBuf>,
    /// A cost budget every surface shader must meet (repeatable), e.g.
    /// `fragment.instructions=120`; also read from `[budget]` in `rtsl.toml`.
    #[arg(long, value_name = "STAGE.COUNTER=MAX")]
    budget: Vec<String>,
    /// Hardware profile for budgets: nv30, arb or modern (default: `profile`
    /// of the file's `rtsl.toml`, else nv30).
    #[arg(long)]
    profile: Option<String>,
    /// Read includes anywhere on disk, not only inside the project (the
    /// directory of `rtsl.toml`, else of the file) and the `-I` directories.
    #[arg(long)]
    allow_include_anywhere: bool,
}

fn main() -> ExitCode {
    // `rtsl check … | head` must end quietly when the pipe closes, as Unix
    // tools do, not panic in `println!` (Rust ignores SIGPIPE by default).
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of a signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    match cli.command {
        Command::Check(args) => check::run(&args),
        Command::Build(args) => build::run(&args),
        Command::Cost(args) => cost::run(&args),
        Command::Fmt(args) => fmt::run(&args),
        Command::Render(args) => picture::run(&args),
        Command::Tune(args) => tune::run(&args),
        Command::Preview(args) => {
            let options = rtsl_window::Options {
                input: args.input,
                shader: args.shader,
                size: args.size,
                screenshot: args.screenshot.map(|p| (p, args.after)),
                time: args.time,
                paused: args.paused,
                verbose: args.verbose,
                profile: args.profile,
                error_view: args.error_view,
                listen: !args.no_listen,
            };
            match rtsl_window::run(options) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Lsp => match rtsl_lsp::run_stdio_with(Some(std::sync::Arc::new(frames::Preview::default()))) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: language server: {e}");
                ExitCode::from(1)
            }
        },
    }
}
