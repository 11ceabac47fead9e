//! Variants of a compiled shader for `rtsl tune`, each a rewrite of the
//! stage IR that trades accuracy for cost: a declaration computed per
//! vertex and interpolated (or per fragment again), `1/sqrt` as `rsqrt`,
//! interpolated unit vectors left unnormalized, a small weighted term of a
//! sum dropped (a noise octave), a pure function of one bounded value read
//! from a lookup table, and the fragment program in f16. What each costs
//! and how far its picture is from the f64 reference is measured by the
//! caller (the CLI renders them).

use rtsl_ir::builtin::FreqRule;
use rtsl_ir::numerics::{FragmentInputs, NoTextures, Precision, Value};
use rtsl_ir::range::Ranges;
use rtsl_ir::{BinaryOp, Bits, Builtin, Handle, Input, Level, Node, Op, Program, Type};

/// A lookup table standing for a pure function of one or two bounded
/// scalars, `axes[k]` = [lo, hi] each sampled at `n` points
/// `lo + (hi - lo) i / (n - 1)`; `samples` row by row (the first axis
/// along a row), read with linear filtering through texture `param`.
#[derive(Clone, Debug)]
pub struct Lut {
    pub param: usize,
    pub axes: Vec<[f64; 2]>,
    pub n: usize,
    pub samples: Vec<f64>,
}

/// One variant: what it changes, where, and the rewritten program.
#[derive(Clone, Debug)]
pub struct Variant {
    /// `vertex-rate`, `fragment-rate`, `rsqrt`, `no-renormalize`,
    /// `drop-term`, `lut`, `f16`.
    pub kind: &'static str,
    pub description: String,
    pub program: Program,
    pub lut: Option<Lut>,
    /// The fragment program runs in f16.
    pub f16: bool,
}

/// The sizes (texels per axis) of the lookup tables tried, for one input
/// and for two.
pub const LUT_SIZES: [usize; 4] = [16, 64, 256, 1024];
pub const LUT_SIZES_2D: [usize; 2] = [16, 64];

/// The smallest cone (in nodes) worth a lookup table or a dropped term.
const WORTH: usize = 6;

/// Every variant of `p`. `ranges` bounds the lookup tables' inputs;
/// `label` names a node's place in the source (`` `T` (line 70) ``);
/// `f16` offers half-precision fragments (profiles that have them).
pub fn variants(p: &Program, ranges: &Ranges, label: &dyn Fn(&Node) -> String, f16: bool) -> Vec<Variant> {
    let mut out = Vec::new();
    let live = p.live();
    let named = |stage: Level| {
        let mut seen: Vec<&str> = Vec::new();
        let mut v = Vec::new();
        for (i, n) in p.nodes.iter().enumerate() {
            let Some(name) = n.name.as_deref() else { continue };
            if live[i] && n.stage == stage && matches!(n.ty, Type::Float(_)) && !seen.contains(&name) {
                seen.push(name);
                v.push(Handle(i as u32));
            }
        }
        v
    };
    for f in named(Level::Fragment) {
        if let Some(q) = to_vertex(p, f) {
            let what = format!("{} per vertex, interpolated", label(p.node(f)));
            out.push(Variant { kind: "vertex-rate", description: what, program: q, lut: None, f16: false });
        }
    }
    for v in named(Level::Vertex) {
        if let Some(q) = to_fragment(p, v) {
            let what = format!("{} per fragment", label(p.node(v)));
            out.push(Variant { kind: "fragment-rate", description: what, program: q, lut: None, f16: false });
        }
    }
    if let Some(q) = rsqrt(p) {
        let what = "`x / sqrt(y)` as `x * rsqrt(y)`".to_string();
        out.push(Variant { kind: "rsqrt", description: what, program: q, lut: None, f16: false });
    }
    if let Some(q) = no_renormalize(p, ranges) {
        let what = "interpolated unit vectors used without `normalize`".to_string();
        out.push(Variant { kind: "no-renormalize", description: what, program: q, lut: None, f16: false });
    }
    for (add, keep, weight) in small_terms(p) {
        let q = rebuild(p, |b, h, _| (h == add).then(|| b.map(keep)));
        let what = format!("drop the term weighted {weight} at {}", label(p.node(add)));
        out.push(Variant { kind: "drop-term", description: what, program: q, lut: None, f16: false });
    }
    let bounds = |h: Handle| {
        let r = ranges.values[h.0 as usize].as_ref()?[0];
        (r.lo.is_finite() && r.hi.is_finite() && r.lo < r.hi).then_some([r.lo, r.hi])
    };
    for (f, inputs) in pure_functions(p, ranges) {
        let Some(axes) = inputs.iter().map(|&h| bounds(h)).collect::<Option<Vec<_>>>() else { continue };
        let sizes: &[usize] = if inputs.len() == 1 { &LUT_SIZES } else { &LUT_SIZES_2D };
        for &n in sizes {
            let Some(samples) = tabulate(p, f, &inputs, &axes, n) else { continue };
            let (q, param) = lookup(p, f, &inputs, &axes, n);
            let of: Vec<String> = axes.iter().map(|[lo, hi]| format!("[{lo}, {hi}]")).collect();
            let texels = if inputs.len() == 1 { format!("{n}-texel") } else { format!("{n}×{n}") };
            let what = format!("{} from a {texels} table of {}", label(p.node(f)), of.join(" × "));
            let lut = Some(Lut { param, axes: axes.clone(), n, samples });
            out.push(Variant { kind: "lut", description: what, program: q, lut, f16: false });
        }
    }
    if f16 {
        let what = "the fragment program in f16".to_string();
        out.push(Variant { kind: "f16", description: what, program: p.clone(), lut: None, f16: true });
    }
    out
}

/// Copies `p` node by node; `replace(builder, node, map)` may push nodes
/// standing for a node (returning the one that does).
struct Builder {
    nodes: Vec<Node>,
    map: Vec<Handle>,
}

impl Builder {
    fn map(&self, h: Handle) -> Handle {
        self.map[h.0 as usize]
    }

    fn push(&mut self, op: Op, ty: Type, stage: Level, like: &Node) -> Handle {
        self.nodes.push(Node { op, ty, stage, span: like.span, name: None });
        Handle(self.nodes.len() as u32 - 1)
    }

    fn constant(&mut self, x: f64, like: &Node) -> Handle {
        self.push(Op::Const(vec![Bits(x.to_bits())]), Type::Float(1), Level::Constant, like)
    }
}

fn remap(op: &Op, f: impl Fn(Handle) -> Handle) -> Op {
    let all = |v: &Vec<Handle>| v.iter().map(|&h| f(h)).collect();
    match op {
        Op::Const(_) | Op::Bool(_) | Op::Input(_) => op.clone(),
        Op::Unary(u, a) => Op::Unary(*u, f(*a)),
        Op::Binary(b, x, y) => Op::Binary(*b, f(*x), f(*y)),
        Op::Index(a, k) => Op::Index(f(*a), *k),
        Op::Promote(a) => Op::Promote(f(*a)),
        Op::Construct(v) => Op::Construct(all(v)),
        Op::Rows(v) => Op::Rows(all(v)),
        Op::Call(b, v) => Op::Call(*b, all(v)),
    }
}

fn rebuild(p: &Program, mut replace: impl FnMut(&mut Builder, Handle, &Node) -> Option<Handle>) -> Program {
    let mut b = Builder { nodes: Vec::with_capacity(p.nodes.len()), map: Vec::with_capacity(p.nodes.len()) };
    for (i, n) in p.nodes.iter().enumerate() {
        let h = Handle(i as u32);
        let to = match replace(&mut b, h, n) {
            Some(t) => t,
            None => {
                let op = remap(&n.op, |x| b.map(x));
                b.nodes.push(Node { op, ..n.clone() });
                Handle(b.nodes.len() as u32 - 1)
            }
        };
        b.map.push(to);
    }
    let context = p.context.iter().map(|&h| b.map(h)).collect();
    let (color, position) = (b.map(p.color), b.map(p.position));
    Program {
        shader: p.shader.clone(),
        nodes: b.nodes,
        color,
        position,
        lights: p.lights.clone(),
        params: p.params.clone(),
        deformation: p.deformation.clone(),
        context,
    }
}

/// The nodes of `root`'s cone at `stage` (in arena order), stopping at
/// nodes of other stages.
fn cone(p: &Program, root: Handle, stage: Level) -> Vec<Handle> {
    let mut seen = vec![false; p.nodes.len()];
    let mut stack = vec![root];
    while let Some(h) = stack.pop() {
        if p.node(h).stage != stage || std::mem::replace(&mut seen[h.0 as usize], true) {
            continue;
        }
        if !matches!(p.node(h).op, Op::Promote(_)) {
            stack.extend(p.operands(h));
        }
    }
    (0..p.nodes.len()).filter(|&i| seen[i]).map(|i| Handle(i as u32)).collect()
}

fn per_fragment_only(op: &Op) -> bool {
    matches!(op, Op::Call(b, _) if b.freq() == FreqRule::Fragment) || matches!(op, Op::Input(_))
}

/// Copies of the nodes `sub` (in arena order) at `stage`, reading each
/// other's copies; `kept` names a node that stands for itself instead.
/// (Original, copy) pairs.
fn clone_at(
    b: &mut Builder,
    p: &Program,
    sub: &[Handle],
    stage: Level,
    kept: impl Fn(&Builder, Handle, &Node) -> Option<Handle>,
) -> Vec<(Handle, Handle)> {
    let mut out: Vec<(Handle, Handle)> = Vec::new();
    for &s in sub {
        let node = p.node(s);
        let to = match kept(b, s, node) {
            Some(h) => h,
            None => {
                let op = remap(&node.op, |x| out.iter().find(|(o, _)| *o == x).map_or(b.map(x), |(_, c)| *c));
                b.push(op, node.ty, stage, node)
            }
        };
        out.push((s, to));
    }
    out
}

/// `f` (a fragment value) computed per vertex from the vertex values its
/// fragment cone interpolates, and interpolated itself.
fn to_vertex(p: &Program, f: Handle) -> Option<Program> {
    let sub = cone(p, f, Level::Fragment);
    let arithmetic = sub.iter().filter(|&&h| !matches!(p.node(h).op, Op::Promote(_))).count();
    if arithmetic == 0 || sub.iter().any(|&h| per_fragment_only(&p.node(h).op) || p.node(h).ty == Type::Bool) {
        return None;
    }
    Some(rebuild(p, |b, h, n| {
        if h != f {
            return None;
        }
        // A promotion's operand stands for it: the vertex value itself.
        let kept = |b: &Builder, _: Handle, node: &Node| match node.op {
            Op::Promote(a) => Some(b.map(a)),
            _ => None,
        };
        let vertex = clone_at(b, p, &sub, Level::Vertex, kept);
        let top = vertex.last().map(|(_, v)| *v)?;
        Some(b.push(Op::Promote(top), n.ty, Level::Fragment, n))
    }))
}

/// `v` (a vertex value the fragments interpolate) computed per fragment
/// from its interpolated vertex inputs instead; the vertex stage keeps its
/// own uses of `v`.
fn to_fragment(p: &Program, v: Handle) -> Option<Program> {
    let reads_v = |h: Handle| p.node(h).stage == Level::Fragment && p.operands(h).contains(&v);
    if !(0..p.nodes.len() as u32).map(Handle).any(reads_v) {
        return None;
    }
    let sub = cone(p, v, Level::Vertex);
    if sub.iter().all(|&h| matches!(p.node(h).op, Op::Input(_))) {
        return None;
    }
    let mut frag: Vec<(Handle, Handle)> = Vec::new();
    Some(rebuild(p, |b, h, n| {
        if !reads_v(h) {
            return None;
        }
        if frag.is_empty() {
            // Inputs are read interpolated, as the vertex value was.
            let kept = |b: &Builder, s: Handle, node: &Node| matches!(node.op, Op::Input(_)).then(|| b.map(s));
            frag = clone_at(b, p, &sub, Level::Fragment, kept);
        }
        let vf = frag.iter().find(|(o, _)| *o == v).map(|(_, f)| *f)?;
        if matches!(n.op, Op::Promote(_)) {
            return Some(vf);
        }
        let op = remap(&n.op, |x| if x == v { vf } else { b.map(x) });
        b.nodes.push(Node { op, ..n.clone() });
        Some(Handle(b.nodes.len() as u32 - 1))
    }))
}

/// Every `x / sqrt(y)` as `x * rsqrt(y)` (`1 / sqrt(y)` as `rsqrt(y)`).
fn rsqrt(p: &Program) -> Option<Program> {
    let sqrt_of = |h: Handle| match &p.node(h).op {
        Op::Call(Builtin::Sqrt, a) => Some(a[0]),
        _ => None,
    };
    let one = |h: Handle| matches!(&p.node(h).op, Op::Const(c) if c.len() == 1 && c[0].get() == 1.0);
    let sites: Vec<Handle> = (0..p.nodes.len() as u32)
        .map(Handle)
        .filter(|&h| matches!(p.node(h).op, Op::Binary(BinaryOp::Div, _, d) if sqrt_of(d).is_some()))
        .collect();
    if sites.is_empty() {
        return None;
    }
    Some(rebuild(p, |b, h, n| {
        let Op::Binary(BinaryOp::Div, x, d) = n.op else { return None };
        let y = sqrt_of(d).filter(|_| sites.contains(&h))?;
        let ty = p.node(d).ty;
        let r = b.push(Op::Call(Builtin::Rsqrt, vec![b.map(y)]), ty, p.node(d).stage, n);
        if one(x) {
            return Some(r);
        }
        Some(b.push(Op::Binary(BinaryOp::Mul, b.map(x), r), n.ty, n.stage, n))
    }))
}

/// `normalize` of an interpolated unit vector left out.
fn no_renormalize(p: &Program, ranges: &Ranges) -> Option<Program> {
    let unit = |h: Handle| ranges.lengths[h.0 as usize].is_some_and(|l| l.lo == 1.0 && l.hi == 1.0);
    let sites: Vec<Handle> = (0..p.nodes.len() as u32)
        .map(Handle)
        .filter(|&h| match &p.node(h).op {
            Op::Call(Builtin::Normalize, a) => matches!(p.node(a[0]).op, Op::Promote(v) if unit(v)),
            _ => false,
        })
        .collect();
    if sites.is_empty() {
        return None;
    }
    Some(rebuild(p, |b, h, n| match &n.op {
        Op::Call(Builtin::Normalize, a) if sites.contains(&h) => Some(b.map(a[0])),
        _ => None,
    }))
}

/// `(sum, the other operand, weight)` for each fragment `a + c * g` whose
/// constant weight is at most 1/4 and whose `g` costs at least [`WORTH`]
/// nodes: a term that may be dropped (a high noise octave).
fn small_terms(p: &Program) -> Vec<(Handle, Handle, f64)> {
    let weight = |h: Handle| -> Option<(f64, Handle)> {
        let Op::Binary(BinaryOp::Mul, x, y) = p.node(h).op else { return None };
        let c = |k: Handle| match &p.node(k).op {
            Op::Const(c) if c.len() == 1 => Some(c[0].get()),
            _ => None,
        };
        c(x).map(|w| (w, y)).or_else(|| c(y).map(|w| (w, x)))
    };
    let mut out = Vec::new();
    for (i, n) in p.nodes.iter().enumerate() {
        let Op::Binary(BinaryOp::Add, x, y) = n.op else { continue };
        if n.stage != Level::Fragment {
            continue;
        }
        for (term, keep) in [(y, x), (x, y)] {
            if let Some((w, g)) = weight(term) {
                if w.abs() <= 0.25 && cone(p, g, Level::Fragment).len() >= WORTH && p.node(keep).ty == n.ty {
                    out.push((Handle(i as u32), keep, w));
                    break;
                }
            }
        }
    }
    out
}

/// `(f, inputs)`: fragment scalars `f` that are pure functions of one or
/// two other bounded fragment scalars (through at least [`WORTH`] nodes,
/// twice that for two), the largest such `f` for each choice of inputs.
fn pure_functions(p: &Program, ranges: &Ranges) -> Vec<(Handle, Vec<Handle>)> {
    let live = p.live();
    let bounded: Vec<usize> = (0..p.nodes.len())
        .filter(|&i| live[i] && p.nodes[i].stage == Level::Fragment && p.nodes[i].ty == Type::Float(1))
        .filter(|&i| ranges.values[i].as_ref().is_some_and(|v| v[0].lo.is_finite() && v[0].hi.is_finite()))
        .collect();
    let users: Vec<Vec<usize>> = {
        let mut u = vec![Vec::new(); p.nodes.len()];
        for j in (0..p.nodes.len()).filter(|&j| live[j]) {
            for o in p.operands(Handle(j as u32)) {
                u[o.0 as usize].push(j);
            }
        }
        u
    };
    // (first, second): one input, or a pair (the second a later node).
    let mut choices: Vec<Vec<usize>> = bounded.iter().map(|&a| vec![a]).collect();
    for (k, &a) in bounded.iter().enumerate() {
        choices.extend(bounded[k + 1..].iter().map(|&b| vec![a, b]));
    }
    let mut out = Vec::new();
    for inputs in choices {
        // reach[i]: which inputs node i depends on (bits), 0 if impure.
        let mut pure = vec![false; p.nodes.len()];
        let mut reach = vec![0u8; p.nodes.len()];
        let mut size = vec![0usize; p.nodes.len()];
        for (k, &i) in inputs.iter().enumerate() {
            pure[i] = true;
            reach[i] = 1 << k;
        }
        for (i, n) in p.nodes.iter().enumerate().skip(inputs[0] + 1) {
            if pure[i] {
                continue;
            }
            let ops = p.operands(Handle(i as u32));
            let leaf_ok = |h: &Handle| pure[h.0 as usize] || p.node(*h).stage == Level::Constant;
            pure[i] = !ops.is_empty()
                && ops.iter().all(leaf_ok)
                && ops.iter().any(|h| pure[h.0 as usize])
                && !per_fragment_only(&n.op);
            if pure[i] {
                reach[i] = ops.iter().fold(0, |r, h| r | reach[h.0 as usize]);
                size[i] = 1 + ops.iter().filter(|h| pure[h.0 as usize]).map(|h| size[h.0 as usize]).sum::<usize>();
            }
        }
        let all = (1u8 << inputs.len()) - 1;
        let worth = WORTH * inputs.len();
        // The largest pure scalar of every input that something impure, or
        // not a scalar (a table holds one), or the output reads.
        let read_outside =
            |f: usize| users[f].iter().any(|&j| !pure[j] || p.nodes[j].ty != Type::Float(1)) || p.color.0 as usize == f;
        let best = (inputs[0] + 1..p.nodes.len())
            .filter(|&f| pure[f] && reach[f] == all && p.nodes[f].ty == Type::Float(1))
            .filter(|&f| !inputs.contains(&f) && size[f] >= worth && read_outside(f))
            .max_by_key(|&f| size[f]);
        if let Some(f) = best {
            out.push((Handle(f as u32), inputs.iter().map(|&i| Handle(i as u32)).collect::<Vec<_>>(), size[f]));
        }
    }
    // Each function once (its one-input table first), and of the two-input
    // ones only the largest few: each costs a render to measure.
    let mut kept: Vec<(Handle, Vec<Handle>)> = Vec::new();
    out.sort_by_key(|(_, inputs, size)| (inputs.len(), std::cmp::Reverse(*size)));
    for (f, inputs, _) in out {
        let pairs = kept.iter().filter(|(_, i)| i.len() == 2).count();
        if kept.iter().any(|(g, _)| *g == f) || inputs.len() == 2 && pairs == MAX_PAIRS {
            continue;
        }
        kept.push((f, inputs));
    }
    kept
}

/// How many two-input tables are tried.
const MAX_PAIRS: usize = 3;

/// The function `f` of `inputs` sampled at `n` points per axis (f64), the
/// first input along a row.
fn tabulate(p: &Program, f: Handle, inputs: &[Handle], axes: &[[f64; 2]], n: usize) -> Option<Vec<f64>> {
    let cone: Vec<Handle> = {
        let mut seen = vec![false; p.nodes.len()];
        let mut stack = vec![f];
        while let Some(h) = stack.pop() {
            if std::mem::replace(&mut seen[h.0 as usize], true) || inputs.contains(&h) {
                continue;
            }
            stack.extend(p.operands(h));
        }
        (0..p.nodes.len())
            .filter(|&i| seen[i] && !inputs.contains(&Handle(i as u32)))
            .map(|i| Handle(i as u32))
            .collect()
    };
    let frag = FragmentInputs { xyz_screen: [0.0, 0.0, 0.0, 1.0] };
    let at = |[lo, hi]: [f64; 2], i: usize| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let total = n.pow(inputs.len() as u32);
    (0..total)
        .map(|t| {
            let mut vals = vec![None; p.nodes.len()];
            for (k, (h, axis)) in inputs.iter().zip(axes).enumerate() {
                vals[h.0 as usize] = Some(Value::scalar(at(*axis, (t / n.pow(k as u32)) % n)));
            }
            for &h in &cone {
                let v = rtsl_ir::eval::node(
                    p,
                    h.0 as usize,
                    &vals,
                    &Default::default(),
                    Precision::F64,
                    &NoTextures,
                    &frag,
                )
                .ok()?;
                vals[h.0 as usize] = Some(v);
            }
            vals[f.0 as usize].as_ref()?.as_scalar()
        })
        .collect()
}

/// `f` read from a table of `n` texels per axis over `axes` through a new
/// texture parameter (returned), texel centres at each range's ends.
fn lookup(p: &Program, f: Handle, inputs: &[Handle], axes: &[[f64; 2]], n: usize) -> (Program, usize) {
    let param = p.params.len();
    let mut q = rebuild(p, |b, h, node| {
        if h != f {
            return None;
        }
        let tex = b.push(
            Op::Input(Input::Param { index: param, name: "__lut".into() }),
            Type::Texref,
            Level::PrimitiveGroup,
            node,
        );
        // Per axis: 0.5/n + (s - lo)/(hi - lo) · (n - 1)/n.
        let mut coords = Vec::new();
        for (&s, &[lo, hi]) in inputs.iter().zip(axes) {
            let scale = (n as f64 - 1.0) / (n as f64 * (hi - lo));
            let (k, c) = (b.constant(scale, node), b.constant(0.5 / n as f64 - lo * scale, node));
            let m = b.push(Op::Binary(BinaryOp::Mul, b.map(s), k), Type::Float(1), Level::Fragment, node);
            coords.push(b.push(Op::Binary(BinaryOp::Add, m, c), Type::Float(1), Level::Fragment, node));
        }
        if coords.len() == 1 {
            coords.push(b.constant(0.5, node));
        }
        let at = b.push(Op::Construct(coords), Type::Float(2), Level::Fragment, node);
        let t = b.push(Op::Call(Builtin::Texture, vec![tex, at]), Type::Float(4), Level::Fragment, node);
        Some(b.push(Op::Index(t, 0), Type::Float(1), Level::Fragment, node))
    });
    q.params.push(("__lut".into(), Type::Texref, Level::PrimitiveGroup));
    (q, param)
}
