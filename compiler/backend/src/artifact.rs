//! What `rtsl build` writes and the language server shows: each target's
//! files (name, text) for one lowered program.

use rtsl_ir::{Program, SourceLines, Span};

use crate::{arb, emit, interface, nv, Error, Target};

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Artifact {
    Wgsl,
    Glsl,
    Ir,
    Interface,
    Arb,
    Nv30,
}

impl Artifact {
    pub const ALL: [Artifact; 6] =
        [Artifact::Wgsl, Artifact::Glsl, Artifact::Ir, Artifact::Interface, Artifact::Arb, Artifact::Nv30];

    pub fn name(self) -> &'static str {
        match self {
            Artifact::Wgsl => "wgsl",
            Artifact::Glsl => "glsl",
            Artifact::Ir => "ir",
            Artifact::Interface => "interface",
            Artifact::Arb => "arb",
            Artifact::Nv30 => "nv30",
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Artifact::Wgsl => "One WGSL module with `vs_main` and `fs_main` (for wgpu)",
            Artifact::Glsl => "GLSL 4.50 (Vulkan) vertex and fragment shaders",
            Artifact::Ir => "The stage IR, as text",
            Artifact::Interface => "The interface JSON (`rtsl.interface/1`)",
            Artifact::Arb => "ARB_vertex_program and ARB_fragment_program assembly",
            Artifact::Nv30 => "NV_vertex_program2 (`!!VP2.0`) and NV_fragment_program (`!!FP1.0`)",
        }
    }

    pub fn from_name(s: &str) -> Option<Artifact> {
        Artifact::ALL.into_iter().find(|a| a.name() == s)
    }
}

/// File names and contents of `target` for `p`, or why the target cannot
/// express the program (the assembly profiles).
pub fn artifacts(p: &Program, sources: &dyn SourceLines, target: Artifact) -> Result<Vec<(String, String)>, Error> {
    let name = &p.shader;
    Ok(match target {
        Artifact::Wgsl => vec![(format!("{name}.wgsl"), emit(p, sources, Target::Wgsl).0)],
        Artifact::Glsl => {
            let (v, f, _) = emit(p, sources, Target::Glsl);
            vec![(format!("{name}.vert"), v), (format!("{name}.frag"), f)]
        }
        Artifact::Ir => vec![(format!("{name}.ir"), rtsl_ir::text::print(p))],
        Artifact::Arb => {
            let a = arb::emit_arb(p, &crate::plan::plan(p))?;
            assembly(name, ["arbvp", "arbfp"], [(a.vertex, a.vertex_lines), (a.fragment, a.fragment_lines)], sources)
        }
        Artifact::Nv30 => {
            let n = nv::emit_nv(p, &crate::plan::plan(p))?;
            assembly(name, ["vp2", "fp1"], [(n.vertex, n.vertex_lines), (n.fragment, n.fragment_lines)], sources)
        }
        Artifact::Interface => {
            let plan = crate::plan::plan(p);
            let json = serde_json::to_string_pretty(&interface::interface(p, &plan)).unwrap_or_default();
            vec![(format!("{name}.interface.json"), format!("{json}\n"))]
        }
    })
}

type Lines = Vec<Option<Span>>;

/// The vertex and fragment assembly files (`NAME.ext`).
fn assembly(
    name: &str,
    [vp, fp]: [&str; 2],
    [(v, vl), (f, fl)]: [(String, Lines); 2],
    sources: &dyn SourceLines,
) -> Vec<(String, String)> {
    vec![(format!("{name}.{vp}"), annotate(&v, &vl, sources)), (format!("{name}.{fp}"), annotate(&f, &fl, sources))]
}

/// An assembly program with `# file:line` after each instruction that
/// computes something of the source (as the WGSL and GLSL carry `//` ones).
fn annotate(text: &str, lines: &[Option<Span>], sources: &dyn SourceLines) -> String {
    let mut out = String::with_capacity(text.len() * 3 / 2);
    let places = crate::Places::new(sources);
    for (i, line) in text.lines().enumerate() {
        out.push_str(line);
        if let Some(Some(span)) = lines.get(i) {
            out.push_str(" # ");
            out.push_str(&places.of(*span));
        }
        out.push('\n');
    }
    out
}
