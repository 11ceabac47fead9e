//! `rtsl cost`: per-stage estimates against a hardware profile.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use rtsl_compiler::backend::cost::{measure, profile, profile_names, Cost, Profile};
use rtsl_compiler::ir;
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::review::limits;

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
    /// Hardware profile: nv30, arb or modern (default: `profile` of
    /// `rtsl.toml`, else nv30).
    #[arg(long)]
    profile: Option<String>,
    #[arg(long, value_enum, default_value = "table")]
    format: CostFormat,
    /// An older revision of the file: report the cost difference against it.
    #[arg(long, value_name = "OLD")]
    baseline: Option<PathBuf>,
}

/// Cost of a file under the command's bindings.
fn cost_file(bind: &BindArgs, prof: &Profile) -> Result<(rtsl_compiler::Analysis, ir::Program, Cost), ExitCode> {
    let (a, program) = prepare(bind)?;
    // The counts of the emitted programs where the profile has a back end.
    let (cost, not_emitted) = measure(&program, prof, &a.sources);
    if let Some(why) = not_emitted {
        eprintln!("note: {} programs not emitted ({why}); showing the estimate", prof.name);
    }
    Ok((a, program, cost))
}

/// Per bound light, what it adds: the cost with all lights minus the cost
/// without it (with a single light: the cost of a second copy of it).
fn marginal(
    a: &rtsl_compiler::Analysis,
    program: &ir::Program,
    lights: &[LightBinding],
    prof: &Profile,
    shader: rtsl_compiler::syntax::ast::FnId,
    base: &Cost,
) -> Vec<serde_json::Value> {
    let mut out = Vec::new();
    for (i, l) in program.lights.iter().enumerate() {
        let (with, without): (Vec<LightBinding>, Vec<LightBinding>) = if lights.len() > 1 {
            (lights.to_vec(), lights.iter().enumerate().filter(|(k, _)| *k != i).map(|(_, l)| l.clone()).collect())
        } else {
            (vec![lights[0].clone(), lights[0].clone()], lights.to_vec())
        };
        let deformation = program.deformation.as_ref().and_then(|(name, _)| {
            a.shaders(rtsl_compiler::syntax::ast::FnKind::DeformationShader)
                .into_iter()
                .find(|&f| a.ast.function(f).name.name == *name)
        });
        let c =
            |ls: &[LightBinding]| a.lower_with(shader, ls, deformation).ok().map(|p| measure(&p, prof, &a.sources).0);
        let (Some(cw), Some(co)) = (if lights.len() > 1 { Some(base.clone()) } else { c(&with) }, c(&without)) else {
            continue;
        };
        out.push(serde_json::json!({
            "light": i,
            "shader": l.shader,
            "vertex_instructions": cw.vertex.instructions as i64 - co.vertex.instructions as i64,
            "fragment_instructions": cw.fragment.instructions as i64 - co.fragment.instructions as i64,
            "interpolants": cw.vertex.interpolants as i64 - co.vertex.interpolants as i64,
        }));
    }
    out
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
    let name = match rtsl_compiler::project::profile_name(args.profile.as_deref(), &args.bind.file) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let Some(prof) = profile(&name) else {
        eprintln!("error: unknown profile `{name}`; profiles: {}", profile_names().join(", "));
        return ExitCode::from(2);
    };
    let (mut a, program, cost) = match cost_file(&args.bind, &prof) {
        Ok(x) => x,
        Err(code) => return code,
    };
    let shader = a.select_shader(args.bind.shader.as_deref()).ok();
    let lights: Vec<LightBinding> = program
        .lights
        .iter()
        .map(|l| LightBinding {
            shader: a
                .shaders(rtsl_compiler::syntax::ast::FnKind::LightShader)
                .into_iter()
                .find(|&f| a.ast.function(f).name.name == l.shader),
            position: l.position,
            values: l.params.iter().map(|(n, _, v)| (n.clone(), v.clone())).collect(),
        })
        .collect();
    let per_light = shader.map(|s| marginal(&a, &program, &lights, &prof, s, &cost)).unwrap_or_default();
    let baseline = match &args.baseline {
        None => None,
        Some(old) => {
            let bind = BindArgs { file: old.clone(), ..args.bind.clone() };
            match cost_file(&bind, &prof) {
                Ok((_, _, c)) => Some(c),
                Err(code) => return code,
            }
        }
    };
    match args.format {
        CostFormat::Table => {
            print!("{}", table(&cost));
            for m in &per_light {
                println!(
                    "light {} ({}): +{} vertex, +{} fragment instructions",
                    m["light"],
                    m["shader"].as_str().unwrap_or("?"),
                    m["vertex_instructions"],
                    m["fragment_instructions"]
                );
            }
            if let Some(b) = &baseline {
                println!("against {}:", args.baseline.as_ref().map(|p| p.display().to_string()).unwrap_or_default());
                for (name, new, old) in [("vertex", &cost.vertex, &b.vertex), ("fragment", &cost.fragment, &b.fragment)]
                {
                    println!(
                        "  {name:<9} instructions {:+}, temporaries {:+}, interpolants {:+}",
                        new.instructions as i64 - old.instructions as i64,
                        new.temporaries as i64 - old.temporaries as i64,
                        new.interpolants as i64 - old.interpolants as i64
                    );
                }
            }
        }
        CostFormat::Json => {
            let mut v = serde_json::json!({ "schema": "rtsl.cost/1", "shader": program.shader, "cost": cost, "lights": per_light });
            if let Some(b) = &baseline {
                v["baseline"] = serde_json::json!(b);
            }
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
    }
    let span = shader.map(|s| a.ast.function(s).name.span).unwrap_or_default();
    let over = limits(&cost, &prof, span);
    if over.is_empty() {
        return ExitCode::SUCCESS;
    }
    a.diagnostics = over;
    eprint!("{}", render::human::render(std::slice::from_ref(&a), false));
    ExitCode::from(1)
}
