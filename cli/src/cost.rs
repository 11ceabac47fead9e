//! `rtsl cost`: per-stage estimates against a hardware profile.

use std::process::ExitCode;

use clap::ValueEnum;
use rtsl_compiler::backend::plan::plan;
use rtsl_compiler::cost::{estimate, limits, profile, profile_names, Cost};

use crate::build::{prepare, BindArgs};
use crate::render;

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum CostFormat {
    Table,
    Json,
}

#[derive(clap::Args)]
pub struct CostArgs {
    #[command(flatten)]
    bind: BindArgs,
    /// Hardware profile: nv30 (default), arb or modern.
    #[arg(long, default_value = "nv30")]
    profile: String,
    #[arg(long, value_enum, default_value = "table")]
    format: CostFormat,
}

fn table(c: &Cost) -> String {
    let mut o = format!("profile {}\n", c.profile);
    o.push_str(&format!(
        "{:<10} {:>6} {:>5} {:>5} {:>6} {:>8} {:>5} {:>7}\n",
        "stage", "instr", "alu", "tex", "temps", "interp", "tex#", "params"
    ));
    for (name, s) in [("vertex", &c.vertex), ("fragment", &c.fragment)] {
        o.push_str(&format!(
            "{:<10} {:>6} {:>5} {:>5} {:>6} {:>8} {:>5} {:>7}\n",
            name, s.instructions, s.alu, s.tex, s.temporaries, s.interpolants, s.textures, s.parameters
        ));
    }
    o.push_str(&format!("host: {} operation(s) per draw\n", c.host_operations));
    if !c.lines.is_empty() {
        o.push_str("largest lines (vertex / fragment instructions):\n");
        for l in c.lines.iter().take(8) {
            o.push_str(&format!("  {}:{:<5} {:>4} / {:<4}\n", l.file, l.line, l.vertex, l.fragment));
        }
    }
    o
}

pub fn run(args: &CostArgs) -> ExitCode {
    let Some(prof) = profile(&args.profile) else {
        eprintln!("error: unknown profile `{}`; profiles: {}", args.profile, profile_names().join(", "));
        return ExitCode::from(2);
    };
    let (mut a, program) = match prepare(&args.bind) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let plan = plan(&program);
    let cost = estimate(&program, &plan, &prof, &a.sources);
    match args.format {
        CostFormat::Table => print!("{}", table(&cost)),
        CostFormat::Json => {
            let v = serde_json::json!({ "schema": "rtsl.cost/1", "shader": program.shader, "cost": cost });
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
    }
    let shader = a.select_shader(args.bind.shader.as_deref()).ok();
    let span = shader.map(|s| a.ast.function(s).name.span).unwrap_or_default();
    let over = limits(&cost, &prof, span);
    if over.is_empty() {
        return ExitCode::SUCCESS;
    }
    a.diagnostics = over;
    eprint!("{}", render::human::render(std::slice::from_ref(&a), false));
    ExitCode::from(1)
}
