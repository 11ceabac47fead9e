//! What a program needs from the outside and where each live node runs:
//! the interface (vertex attributes, uniforms, textures, interpolants) and
//! the per-stage node lists the emitters walk. Only what the outputs reach
//! is modelled.

use serde::Serialize;

use rtsl_ir::builtin::TexDim;
use rtsl_ir::{Builtin, Handle, Input, Level, Op, Program, Type};

#[derive(Clone, Debug, Serialize)]
pub struct Attribute {
    pub location: u32,
    pub name: String,
    #[serde(rename = "type")]
    pub ty: &'static str,
    /// `predefined` (`__position`, ...) or `parameter` (a vertex-frequency
    /// shader parameter the scene maps mesh data to).
    pub source: &'static str,
    #[serde(skip)]
    pub node: Handle,
}

#[derive(Clone, Debug, Serialize)]
pub struct Uniform {
    pub name: String,
    #[serde(rename = "type")]
    pub ty: &'static str,
    /// Byte offset in the uniform block (std140 / WGSL uniform layout).
    pub offset: u32,
    pub size: u32,
    /// `parameter`, `predefined`, `light`, `viewport` or `host` (computed by
    /// the host program each draw).
    pub source: &'static str,
    /// Matrices are stored column-major.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layout: Option<&'static str>,
    #[serde(skip)]
    pub node: Option<Handle>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Texture {
    pub name: String,
    pub dimension: &'static str,
    /// Binding of the texture; its sampler is at `binding + 1`.
    pub binding: u32,
    /// The texref input read: a surface, light or deformation parameter.
    #[serde(skip)]
    pub node: Handle,
}

#[derive(Clone, Debug, Serialize)]
pub struct Interpolant {
    pub location: u32,
    pub name: String,
    #[serde(rename = "type")]
    pub ty: &'static str,
    #[serde(skip)]
    pub node: Handle,
}

#[derive(Clone, Debug)]
pub struct Plan {
    pub attributes: Vec<Attribute>,
    pub uniforms: Vec<Uniform>,
    pub uniform_size: u32,
    pub textures: Vec<Texture>,
    pub interpolants: Vec<Interpolant>,
    /// Live nodes computed in the vertex stage, in order.
    pub vertex: Vec<Handle>,
    /// Live nodes computed in the fragment stage, in order.
    pub fragment: Vec<Handle>,
    /// Live host nodes (primitive group, not inputs): the host program.
    pub host: Vec<Handle>,
    /// Source-derived identifier of each node (index = handle).
    pub names: Vec<String>,
    pub uses_viewport: bool,
}

/// std140 alignment and size of a uniform of this type.
fn layout(ty: Type) -> (u32, u32) {
    match ty {
        Type::Float(1) | Type::Clampf(1) | Type::Bool => (4, 4),
        Type::Float(2) => (8, 8),
        Type::Float(3) | Type::Clampf(3) => (16, 12),
        Type::Matrix3 => (16, 48),
        Type::Matrix4 => (16, 64),
        _ => (16, 16),
    }
}

/// A source name made safe for both dialects: no leading underscores and no
/// `__` (reserved in GLSL and WGSL). Inputs get a prefix of their kind and
/// temporaries a `_N` suffix, so none is a keyword of either dialect; names
/// that would start with `gl_` (reserved in GLSL) get a prefix too.
fn ident(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        let c = if c.is_ascii_alphanumeric() { c } else { '_' };
        if c == '_' && (out.is_empty() || out.ends_with('_')) {
            continue;
        }
        out.push(c);
    }
    out.trim_end_matches('_').to_string()
}

pub fn plan(p: &Program) -> Plan {
    let live = p.live();
    let n = p.nodes.len();
    // Highest stage that reads each node.
    let mut used_at = vec![None::<Level>; n];
    for (i, node) in p.nodes.iter().enumerate() {
        if !live[i] {
            continue;
        }
        for o in p.operands(Handle(i as u32)) {
            let u = &mut used_at[o.0 as usize];
            *u = Some(u.map_or(node.stage, |x| x.max(node.stage)));
        }
    }
    used_at[p.color.0 as usize] = Some(Level::Fragment);
    let pos = &mut used_at[p.position.0 as usize];
    *pos = Some(pos.map_or(Level::Vertex, |x| x.max(Level::Vertex)));

    // Identifiers by namespace, so that no two inputs and no input and a
    // temporary can share a name, and none is a keyword of either dialect:
    // `p_` parameters, `api_` predefined inputs, `light{i}_`, `deform_`;
    // temporaries are the source name plus the node number.
    let mut names = Vec::with_capacity(n);
    let mut taken = rustc_hash::FxHashSet::default();
    for (i, node) in p.nodes.iter().enumerate() {
        let base = match (&node.op, &node.name) {
            (Op::Input(Input::Param { name, .. }), _) => format!("p_{}", ident(name)),
            (Op::Input(Input::Predefined(pre)), _) => format!("api_{}", ident(pre.name())),
            (Op::Input(Input::LightPosition(l)), _) => format!("light{l}_position"),
            (Op::Input(Input::LightParam { light, name, .. }), _) => format!("light{light}_p_{}", ident(name)),
            (Op::Input(Input::Viewport), _) => "rtsl_viewport".to_string(),
            (Op::Input(Input::DeformParam { name, .. }), _) => format!("deform_{}", ident(name)),
            // GLSL reserves every `gl_` name; a source name keeps its
            // reading behind a prefix.
            (_, Some(name)) if ident(name).starts_with("gl_") || ident(name) == "gl" => {
                format!("v_{}_{i}", ident(name))
            }
            (_, Some(name)) if !ident(name).is_empty() => format!("{}_{i}", ident(name)),
            _ => format!("t{i}"),
        };
        let mut name = base.clone();
        let mut k = 1;
        while !taken.insert(name.clone()) {
            name = format!("{base}_{k}");
            k += 1;
        }
        names.push(name);
    }

    let mut plan = Plan {
        attributes: Vec::new(),
        uniforms: Vec::new(),
        uniform_size: 0,
        textures: Vec::new(),
        interpolants: Vec::new(),
        vertex: Vec::new(),
        fragment: Vec::new(),
        host: Vec::new(),
        names,
        uses_viewport: false,
    };
    let mut offset = 0u32;
    let mut add_uniform = |plan: &mut Plan, name: String, ty: Type, source: &'static str, node: Option<Handle>| {
        let (align, size) = layout(ty);
        offset = offset.div_ceil(align) * align;
        let layout = ty.matrix_size().map(|_| "column_major");
        plan.uniforms.push(Uniform { name, ty: ty.name(), offset, size, source, layout, node });
        offset += size;
    };
    for (i, node) in p.nodes.iter().enumerate() {
        let h = Handle(i as u32);
        if !live[i] {
            continue;
        }
        let gpu_use = used_at[i].is_some_and(|l| l >= Level::Vertex);
        match (&node.op, node.stage) {
            (Op::Const(_) | Op::Bool(_), _) => {}
            (Op::Input(_), _) if node.ty == Type::Texref => {
                let dim = texture_dim(p, h);
                let binding = 1 + 2 * plan.textures.len() as u32;
                let name = plan.names[i].clone();
                plan.textures.push(Texture { name, dimension: dim.name(), binding, node: h });
            }
            (Op::Input(input), Level::Vertex) => {
                let source = match input {
                    Input::Param { .. } => "parameter",
                    Input::DeformParam { .. } => "deformation",
                    _ => "predefined",
                };
                let location = plan.attributes.last().map_or(0, |a| a.location + locations(a.ty));
                let name = plan.names[i].clone();
                plan.attributes.push(Attribute { location, name, ty: node.ty.name(), source, node: h });
                if used_at[i] == Some(Level::Fragment) {
                    add_interpolant(&mut plan, h, node.ty);
                }
            }
            (Op::Input(input), _) if gpu_use => {
                let source = match input {
                    Input::Param { .. } => "parameter",
                    Input::Predefined(_) => "predefined",
                    Input::LightPosition(_) | Input::LightParam { .. } => "light",
                    Input::Viewport => "viewport",
                    Input::DeformParam { .. } => "deformation",
                };
                let name = plan.names[i].clone();
                add_uniform(&mut plan, name, node.ty, source, Some(h));
            }
            (_, Level::Constant | Level::PrimitiveGroup) => {
                plan.host.push(h);
                if gpu_use {
                    let name = plan.names[i].clone();
                    add_uniform(&mut plan, name, node.ty, "host", Some(h));
                }
            }
            (_, Level::Vertex) => {
                plan.vertex.push(h);
                if used_at[i] == Some(Level::Fragment) {
                    add_interpolant(&mut plan, h, node.ty);
                }
            }
            (_, Level::Fragment) => {
                if matches!(node.op, Op::Call(Builtin::XyzScreen, _)) {
                    plan.uses_viewport = true;
                }
                plan.fragment.push(h);
            }
        }
    }
    if plan.uses_viewport {
        add_uniform(&mut plan, "rtsl_viewport".to_string(), Type::Float(4), "viewport", None);
    }

    plan.uniform_size = offset.div_ceil(16).max(1) * 16;
    plan
}

/// Locations a vertex attribute or interpolant of this type takes: one per
/// column for a matrix (no target passes a matrix through one location).
pub fn locations(ty: &str) -> u32 {
    match ty {
        "matrix3" => 3,
        "matrix4" => 4,
        _ => 1,
    }
}

fn add_interpolant(plan: &mut Plan, h: Handle, ty: Type) {
    let location = plan.interpolants.last().map_or(0, |v| v.location + locations(v.ty));
    let name = format!("v_{}", plan.names[h.0 as usize]);
    plan.interpolants.push(Interpolant { location, name, ty: ty.name(), node: h });
}

/// The lookup that uses a texref decides its dimension (2D if unused).
fn texture_dim(p: &Program, tex: Handle) -> TexDim {
    for n in &p.nodes {
        if let Op::Call(b, args) = &n.op {
            if let (Some(dim), Some(&t)) = (b.tex(), args.first()) {
                if t == tex {
                    return dim;
                }
            }
        }
    }
    TexDim::D2
}
