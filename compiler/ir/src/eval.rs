//! The CPU reference interpreter over the stage IR: the host program, the
//! vertex program and the fragment program evaluated with the reference
//! numerics of [`crate::numerics`] in a chosen precision.

use std::collections::HashMap;

use crate::numerics::functions::{binary, call, unary, FragmentInputs};
use crate::numerics::texture::TextureSource;
use crate::numerics::value::{construct, index, Value};
use crate::numerics::{EvalError, Precision};
use crate::ops::Level;
use crate::predefined::Predefined;
use crate::program::{Handle, Input, Op, Program};

/// Everything a program reads from outside.
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    /// Surface-shader parameters by index (a texref is `Value::Texref(unit)`).
    pub params: Vec<Value>,
    /// Predefined variables of the geometry API (`__position`...).
    pub predefined: HashMap<Predefined, Value>,
    /// Eye-space position of each bound light.
    pub light_positions: Vec<[f64; 4]>,
    /// Each bound light's parameter values, by parameter index.
    pub light_params: Vec<Vec<Value>>,
    /// `{width, height, 0, 0}` in pixels.
    pub viewport: [f64; 4],
    /// The deformation shader's parameters by index.
    pub deformation_params: Vec<Value>,
}

impl Inputs {
    /// The value of one input.
    pub fn value(&self, i: &Input) -> Result<Value, EvalError> {
        let missing = || EvalError::Unbound(format!("{i:?}"));
        match i {
            Input::Param { index, .. } => self.params.get(*index).cloned().ok_or_else(missing),
            Input::Predefined(n) => self.predefined.get(n).cloned().ok_or_else(missing),
            Input::LightPosition(l) => self.light_positions.get(*l).and_then(|p| Value::vector(p)).ok_or_else(missing),
            Input::LightParam { light, index, .. } => {
                self.light_params.get(*light).and_then(|v| v.get(*index)).cloned().ok_or_else(missing)
            }
            Input::Viewport => Value::vector(&self.viewport).ok_or_else(missing),
            Input::DeformParam { index, .. } => self.deformation_params.get(*index).cloned().ok_or_else(missing),
        }
    }
}

/// Evaluates every live node of the program at one point (interpolation is
/// the identity: the fragment at a vertex). Returns the value of each node
/// (`None` for dead ones).
pub fn evaluate(
    p: &Program,
    inputs: &Inputs,
    precision: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Vec<Option<Value>>, EvalError> {
    run(p, &p.live(), inputs, precision, textures, frag)
}

/// Evaluates the nodes marked in `which` (their operands must be marked too).
fn run(
    p: &Program,
    which: &[bool],
    inputs: &Inputs,
    precision: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Vec<Option<Value>>, EvalError> {
    run_partial(p, which, &vec![None; p.nodes.len()], inputs, precision, textures, frag)
}

/// Evaluates the nodes in `which`, reading operands from `known` when they
/// are not in `which`.
fn run_partial(
    p: &Program,
    which: &[bool],
    known: &[Option<Value>],
    inputs: &Inputs,
    precision: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Vec<Option<Value>>, EvalError> {
    let mut vals: Vec<Option<Value>> = known.to_vec();
    run_into(p, which, &mut vals, inputs, precision, textures, frag)?;
    Ok(vals)
}

/// Evaluates the nodes in `which` into `vals`, which holds every other
/// operand they read.
fn run_into(
    p: &Program,
    which: &[bool],
    vals: &mut [Option<Value>],
    inputs: &Inputs,
    precision: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<(), EvalError> {
    for (i, &w) in which.iter().enumerate() {
        if w {
            vals[i] = Some(node(p, i, vals, inputs, precision, textures, frag)?);
        }
    }
    Ok(())
}

/// The value of node `i`, its operands read from `vals`.
pub fn node(
    p: &Program,
    i: usize,
    vals: &[Option<Value>],
    inputs: &Inputs,
    precision: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Value, EvalError> {
    let get = |h: &Handle| vals[h.0 as usize].ok_or(EvalError::Unbound(format!("node %{}", h.0)));
    Ok(match &p.nodes[i].op {
        Op::Const(bits) => {
            let c: Vec<f64> = bits.iter().map(|b| b.get()).collect();
            match c.len() {
                9 => construct(
                    &c.chunks(3).map(|r| Value::vector(r).unwrap_or(Value::scalar(0.0))).collect::<Vec<_>>(),
                    true,
                    precision,
                )?,
                16 => construct(
                    &c.chunks(4).map(|r| Value::vector(r).unwrap_or(Value::scalar(0.0))).collect::<Vec<_>>(),
                    true,
                    precision,
                )?,
                _ => Value::vector(&c).ok_or(EvalError::Unbound("constant".into()))?.rounded(precision),
            }
        }
        Op::Bool(b) => Value::Bool(*b),
        Op::Input(i) => inputs.value(i)?.rounded(precision),
        Op::Unary(op, a) => unary(*op, &get(a)?, precision)?,
        Op::Binary(op, a, b) => binary(*op, &get(a)?, &get(b)?, precision)?,
        Op::Index(a, k) => index(&get(a)?, &Value::scalar(*k as f64), precision)?,
        Op::Construct(v) => construct(&v.iter().map(get).collect::<Result<Vec<_>, _>>()?, false, precision)?,
        Op::Rows(v) => construct(&v.iter().map(get).collect::<Result<Vec<_>, _>>()?, true, precision)?,
        Op::Call(name, args) => {
            call(*name, &args.iter().map(get).collect::<Result<Vec<_>, _>>()?, precision, textures, frag)?
        }
        Op::Promote(a) => get(a)?,
    })
}

/// A program cut by stage for drawing: the host nodes once per draw, the
/// vertex nodes once per vertex over the host values, the fragment nodes
/// once per fragment over host and interpolated values. A renderer's
/// rasteriser interpolates [`Stages::interpolants`] between the vertices.
#[derive(Clone, Debug)]
pub struct Stages {
    host: Vec<bool>,
    vertex: Vec<bool>,
    fragment: Vec<bool>,
    /// Vertex-stage nodes the fragment stage reads (the colour too, when the
    /// vertex stage computes it), in node order.
    pub interpolants: Vec<Handle>,
}

impl Stages {
    pub fn new(p: &Program) -> Stages {
        let live = p.live();
        let at = |level: fn(Level) -> bool| -> Vec<bool> {
            p.nodes.iter().zip(&live).map(|(n, &l)| l && level(n.stage)).collect()
        };
        let host = at(|s| s <= Level::PrimitiveGroup);
        let vertex = at(|s| s == Level::Vertex);
        let fragment = at(|s| s == Level::Fragment);
        let mut read = vec![false; p.nodes.len()];
        for (i, &f) in fragment.iter().enumerate() {
            if f {
                for o in p.operands(Handle(i as u32)) {
                    read[o.0 as usize] = true;
                }
            }
        }
        // The colour is read at every fragment, whatever computed it.
        read[p.color.0 as usize] = true;
        let interpolants =
            (0..p.nodes.len()).filter(|&i| vertex[i] && read[i]).map(|i| Handle(i as u32)).collect::<Vec<_>>();
        Stages { host, vertex, fragment, interpolants }
    }

    /// The host program's values (index = node; `None` elsewhere).
    pub fn host(&self, p: &Program, inputs: &Inputs, precision: Precision) -> Result<Vec<Option<Value>>, EvalError> {
        let none = crate::numerics::texture::NoTextures;
        run(p, &self.host, inputs, precision, &none, &FragmentInputs::default())
    }

    /// One vertex: `host` plus the vertex stage, whose inputs (attributes)
    /// `inputs` holds.
    pub fn vertex(
        &self,
        p: &Program,
        host: &[Option<Value>],
        inputs: &Inputs,
        precision: Precision,
        textures: &dyn TextureSource,
    ) -> Result<Vec<Option<Value>>, EvalError> {
        run_partial(p, &self.vertex, host, inputs, precision, textures, &FragmentInputs::default())
    }

    /// The colours of a 2×2 quad of fragments (lanes: left and right of the
    /// upper row, then of the lower one): as [`Stages::fragment`], but `ddx`
    /// and `ddy` are the differences between neighbouring lanes, as a GPU's
    /// fine derivatives (`ddx` = right − left in the lane's row, `ddy` =
    /// upper − lower in its column: RTSL's y grows upwards).
    pub fn fragment_quad(
        &self,
        p: &Program,
        vals: &mut [Vec<Option<Value>>; 4],
        inputs: &Inputs,
        precision: Precision,
        textures: &dyn TextureSource,
        frags: &[FragmentInputs; 4],
    ) -> Result<[Value; 4], EvalError> {
        for (i, &w) in self.fragment.iter().enumerate() {
            if !w {
                continue;
            }
            match &p.nodes[i].op {
                Op::Call(b @ (crate::Builtin::Ddx | crate::Builtin::Ddy), args) => {
                    let a = args[0].0 as usize;
                    let lane = |l: usize| -> Result<Value, EvalError> {
                        vals[l][a].ok_or(EvalError::Unbound(format!("node %{a}")))
                    };
                    let pairs: [(usize, usize); 4] = if *b == crate::Builtin::Ddx {
                        [(1, 0), (1, 0), (3, 2), (3, 2)]
                    } else {
                        [(0, 2), (1, 3), (0, 2), (1, 3)]
                    };
                    let mut d = [None; 4];
                    for (l, (hi, lo)) in pairs.into_iter().enumerate() {
                        d[l] = Some(binary(crate::BinaryOp::Sub, &lane(hi)?, &lane(lo)?, precision)?);
                    }
                    for (l, v) in d.into_iter().enumerate() {
                        vals[l][i] = v;
                    }
                }
                _ => {
                    for (l, frag) in frags.iter().enumerate() {
                        let v = node(p, i, &vals[l], inputs, precision, textures, frag)?;
                        vals[l][i] = Some(v);
                    }
                }
            }
        }
        let c = p.color.0 as usize;
        let get = |l: usize| vals[l][c].ok_or(EvalError::Unbound("color".into()));
        Ok([get(0)?, get(1)?, get(2)?, get(3)?])
    }

    /// One fragment's colour: `vals` holds the host values and the
    /// interpolated [`Stages::interpolants`]; the fragment nodes are
    /// written into it.
    pub fn fragment(
        &self,
        p: &Program,
        vals: &mut [Option<Value>],
        inputs: &Inputs,
        precision: Precision,
        textures: &dyn TextureSource,
        frag: &FragmentInputs,
    ) -> Result<Value, EvalError> {
        run_into(p, &self.fragment, vals, inputs, precision, textures, frag)?;
        vals[p.color.0 as usize].ok_or(EvalError::Unbound("color".into()))
    }
}

/// The fragment colour at one point.
pub fn color(
    p: &Program,
    inputs: &Inputs,
    precision: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Value, EvalError> {
    let vals = evaluate(p, inputs, precision, textures, frag)?;
    vals[p.color.0 as usize].ok_or(EvalError::Unbound("color".into()))
}

/// One triangle through the whole pipeline: the host program once, the
/// vertex program at each of the three vertices (each with its own vertex
/// inputs), then the fragment program at barycentric point `bary`, reading
/// vertex values interpolated perspective-correctly (weights divided by
/// each vertex's clip-space w), as the GPU's rasteriser does.
pub fn shade_triangle(
    p: &Program,
    vertices: &[Inputs; 3],
    bary: [f64; 3],
    precision: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Value, EvalError> {
    let stages = Stages::new(p);
    let host = stages.host(p, &vertices[0], precision)?;
    let per_vertex: Vec<Vec<Option<Value>>> =
        vertices.iter().map(|v| stages.vertex(p, &host, v, precision, textures)).collect::<Result<_, _>>()?;
    let w: Vec<f64> = per_vertex
        .iter()
        .map(|vals| {
            vals[p.position.0 as usize].as_ref().and_then(|v| v.as_vector()).and_then(|v| v.get(3)).unwrap_or(1.0)
        })
        .collect();
    let weights = [bary[0] / w[0], bary[1] / w[1], bary[2] / w[2]];
    let mut vals = host;
    for h in &stages.interpolants {
        let i = h.0 as usize;
        vals[i] = mix(&per_vertex, i, weights, precision);
    }
    stages.fragment(p, &mut vals, &vertices[0], precision, textures, frag)
}

/// Node `i`'s value between three vertices' values, `weights[j]` of vertex
/// `j` (normalised by their sum). Booleans and matrices are not
/// interpolated (flat: the first vertex's value).
pub fn mix(per_vertex: &[Vec<Option<Value>>], i: usize, weights: [f64; 3], p: Precision) -> Option<Value> {
    let first = per_vertex.first()?[i]?;
    if !matches!(first, Value::Float(_)) {
        return Some(first);
    }
    let total: f64 = weights.iter().sum();
    let comps: Vec<Vec<f64>> =
        per_vertex.iter().map(|v| v[i].as_ref()?.as_vector().map(|x| x.as_slice().to_vec())).collect::<Option<_>>()?;
    let n = comps[0].len();
    let mixed: Vec<f64> = (0..n).map(|k| (0..3).map(|j| weights[j] * comps[j][k]).sum::<f64>() / total).collect();
    Value::vector(&mixed).map(|v| v.rounded(p))
}
