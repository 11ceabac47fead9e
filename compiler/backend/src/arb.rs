//! Assembly back ends for the ARB profiles: `!!ARBvp1.0` and `!!ARBfp1.0`.
//!
//! The stage and plan rules are those of the WGSL/GLSL emitter: host nodes
//! read on the GPU are parameters, vertex nodes read by the fragment stage
//! are interpolants, `Promote` is a reference to its operand.
//!
//! Instruction selection works on nodes and writes instructions over
//! virtual vec4 registers; a linear scan over the straight-line instruction
//! list with last-use liveness then maps them to the fewest `TEMP`s. The
//! counts reported are counted from the emitted instruction list, the way
//! Mesa counts them (`END` is an instruction; texture indirections per
//! issue 24 of the ARB_fragment_program spec).
//!
//! Parameter layout: each uniform of the plan takes consecutive
//! `program.local[k]` slots, one vec4 each; a scalar is in `.x`; a matrix
//! takes one slot per **row** (row-major), unlike the std140 block of the
//! other back ends, which stores matrices column-major. Both programs use
//! the same slot numbers. Textures are `texture[unit]`, the unit being the
//! index in the plan's texture list. Interpolant `location` is
//! `result.texcoord[location]` / `fragment.texcoord[location]`; vertex
//! attribute `location` is `vertex.attrib[location]`.
//!
//! `xyz_screen()` is `fragment.position` with `w = 1` (OpenGL's window
//! origin is already at the lower left, so no flip is needed). `normalize`
//! is DP3, RSQ, MIN (the cap that keeps the zero vector zero), MUL.

use std::collections::HashMap;
use std::fmt::Write;

use rtsl_ir::builtin::TexDim;
use rtsl_ir::{BinaryOp, Builtin, Handle, Level, Op, Program, Span, Type, UnaryOp};

use crate::error::Error;
use crate::peephole::{compare_in_cmp, find_or_add, optimize};
use crate::plan::Plan;

/// The numbers Mesa reports for a loaded program.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct ArbCounts {
    /// All instructions, `END` included.
    pub instructions: u32,
    /// Fragment programs: instructions other than texture ones (not `END`).
    pub alu_instructions: u32,
    pub tex_instructions: u32,
    /// Fragment programs: texture indirections (at least 1).
    pub tex_indirections: u32,
    /// `TEMP`s declared.
    pub temporaries: u32,
    /// Distinct parameter vectors: `program.local` slots read and pooled constants.
    pub parameters: u32,
    /// Distinct input attributes read.
    pub attributes: u32,
}

#[derive(Clone, Debug)]
pub struct ArbPrograms {
    pub vertex: String,
    pub fragment: String,
    pub vertex_counts: ArbCounts,
    pub fragment_counts: ArbCounts,
    /// Per line of each text, the source it computes.
    pub vertex_lines: Vec<Option<Span>>,
    pub fragment_lines: Vec<Option<Span>>,
}

/// A register: a virtual (later physical) temporary or a named one.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Reg {
    Temp(u32),
    Named(String),
}

#[derive(Clone, Debug, PartialEq)]
pub(super) struct Src {
    pub(super) reg: Reg,
    pub(super) swz: [u8; 4],
    pub(super) neg: bool,
}

impl Src {
    pub(super) fn named(s: String) -> Src {
        Src { reg: Reg::Named(s), swz: [0, 1, 2, 3], neg: false }
    }
    pub(super) fn temp(t: u32) -> Src {
        Src { reg: Reg::Temp(t), swz: [0, 1, 2, 3], neg: false }
    }
    /// Component `c` (of this operand's swizzle) replicated.
    pub(super) fn comp(&self, c: usize) -> Src {
        let k = self.swz[c];
        Src { reg: self.reg.clone(), swz: [k; 4], neg: self.neg }
    }
    pub(super) fn negate(&self) -> Src {
        Src { neg: !self.neg, ..self.clone() }
    }
}

#[derive(Clone, Debug)]
pub(super) struct Inst {
    pub(super) op: &'static str,
    pub(super) sat: bool,
    pub(super) dst: Reg,
    pub(super) mask: u8,
    pub(super) srcs: Vec<Src>,
    /// Texture unit and target of a texture instruction.
    pub(super) tex: Option<(usize, &'static str)>,
    /// The source of the IR node it computes, for `# file:line` comments.
    pub(super) span: Option<Span>,
}

pub(super) const XYZW: [char; 4] = ['x', 'y', 'z', 'w'];

fn mask_n(n: u8) -> u8 {
    (1u8 << n.min(4)) - 1
}

fn size_of(ty: Type) -> u8 {
    ty.float_size().unwrap_or(1)
}

fn fmt_reg(r: &Reg) -> String {
    match r {
        Reg::Temp(t) => format!("r{t}"),
        Reg::Named(s) => s.clone(),
    }
}

fn fmt_src(s: &Src) -> String {
    let mut o = String::new();
    if s.neg {
        o.push('-');
    }
    o.push_str(&fmt_reg(&s.reg));
    o.push_str(&fmt_swizzle(s));
    o
}

/// `.xyzw`-style suffix of a source (empty for the identity, one letter
/// when all four agree); shared with the NV back end.
pub(super) fn fmt_swizzle(s: &Src) -> String {
    if s.swz == [0, 1, 2, 3] {
        return String::new();
    }
    let mut o = String::from(".");
    if s.swz.iter().all(|&c| c == s.swz[0]) {
        o.push(XYZW[s.swz[0] as usize]);
    } else {
        o.extend(s.swz.iter().map(|&c| XYZW[c as usize]));
    }
    o
}

pub(super) fn fmt_float(x: f64) -> String {
    let x = if x.is_finite() { x as f32 } else { 0.0 };
    let s = format!("{x:?}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

/// Where each uniform lives: its first `program.local` slot.
pub(super) fn local_slots(plan: &Plan) -> (HashMap<Handle, u32>, Option<u32>) {
    let mut slots = HashMap::new();
    let mut viewport = None;
    let mut k = 0u32;
    for u in &plan.uniforms {
        let rows = match u.ty {
            "matrix3" => 3,
            "matrix4" => 4,
            _ => 1,
        };
        match u.node {
            Some(h) => {
                slots.insert(h, k);
            }
            None => viewport = Some(k),
        }
        k += rows;
    }
    (slots, viewport)
}

struct Stage<'a> {
    p: &'a Program,
    plan: &'a Plan,
    stage: Level,
    slots: &'a HashMap<Handle, u32>,
    insts: Vec<Inst>,
    next_virtual: u32,
    /// Value of each node that has one in this stage.
    vals: HashMap<Handle, Src>,
    /// Pooled constants, in order of first use.
    pool: Vec<[u32; 4]>,
    /// Users of each node (live GPU nodes) plus output roles.
    uses: &'a [u32],
    /// The single user of each node with one user.
    user: &'a [Option<Handle>],
    fused: Vec<bool>,
    /// The span of the node being selected.
    cur: Option<Span>,
}

fn is_fp(s: &Stage) -> bool {
    s.stage == Level::Fragment
}

impl Stage<'_> {
    fn new_virtual(&mut self) -> u32 {
        self.next_virtual += 1;
        self.next_virtual - 1
    }

    fn emit(&mut self, op: &'static str, dst: u32, mask: u8, srcs: Vec<Src>) {
        self.insts.push(Inst { op, sat: false, dst: Reg::Temp(dst), mask, srcs, tex: None, span: self.cur });
    }

    /// A pooled constant. As Mesa does for its constant parameters, a new
    /// vector reuses an earlier one when each component is found in it
    /// (same position first), read with a swizzle.
    fn constant(&mut self, v: [f64; 4]) -> Src {
        let (k, swz) = find_or_add(&mut self.pool, v.map(|x| Some((x as f32).to_bits())));
        Src { swz, ..Src::named(format!("c{k}")) }
    }

    fn scalar(&mut self, x: f64) -> Src {
        self.constant([x; 4])
    }

    fn name(&self, h: Handle) -> &str {
        &self.plan.names[h.0 as usize]
    }

    /// The operand that reads node `h` from this stage.
    fn src(&mut self, h: Handle) -> Result<Src, Error> {
        if let Some(s) = self.vals.get(&h) {
            return Ok(s.clone());
        }
        let n = self.p.node(h);
        let size = size_of(n.ty);
        let rep = |s: Src| if size == 1 { s.comp(0) } else { s };
        let s = match &n.op {
            Op::Const(v) if n.ty.matrix_size().is_none() => {
                let mut c = [0.0; 4];
                for (i, x) in v.iter().enumerate().take(4) {
                    c[i] = x.get();
                }
                if v.len() == 1 {
                    c = [c[0]; 4];
                }
                self.constant(c)
            }
            Op::Bool(b) => self.scalar(if *b { 1.0 } else { 0.0 }),
            Op::Promote(a) => self.src(*a)?,
            _ if n.ty.matrix_size().is_some() => {
                return Err(Error::unsupported(format!(
                    "matrix value `{}` used as a whole in a GPU stage",
                    self.name(h)
                )))
            }
            _ if n.stage <= Level::PrimitiveGroup => match self.slots.get(&h) {
                Some(k) => rep(Src::named(format!("program.local[{k}]"))),
                None => return Err(Error::internal(format!("host value `{}` has no parameter slot", self.name(h)))),
            },
            Op::Input(_) if self.stage == Level::Vertex => match self.plan.attributes.iter().find(|a| a.node == h) {
                Some(a) => rep(Src::named(format!("vertex.attrib[{}]", a.location))),
                None => return Err(Error::internal(format!("vertex input `{}` has no attribute", self.name(h)))),
            },
            _ if n.stage == Level::Vertex && self.stage == Level::Fragment => {
                match self.plan.interpolants.iter().find(|i| i.node == h) {
                    Some(i) => rep(Src::named(format!("fragment.texcoord[{}]", i.location))),
                    None => return Err(Error::internal(format!("vertex value `{}` has no interpolant", self.name(h)))),
                }
            }
            Op::Index(a, i) => {
                let at = self.p.node(*a).ty;
                if at.matrix_size().is_some() {
                    self.row(*a, *i as usize)?
                } else {
                    self.src(*a)?.comp(*i as usize)
                }
            }
            Op::Unary(UnaryOp::Neg, a) => self.src(*a)?.negate(),
            Op::Call(Builtin::Rgb, a) => self.src(a[0])?,
            Op::Call(Builtin::Alpha, a) => self.src(a[0])?.comp(3),
            Op::Construct(v) if v.len() == 1 && size_of(self.p.node(v[0]).ty) == size => self.src(v[0])?,
            _ => return Err(Error::internal(format!("`{}` read before it is computed", self.name(h)))),
        };
        Ok(s)
    }

    /// Row `i` of a matrix: a parameter, a constant or a `Rows` node.
    fn row(&mut self, m: Handle, i: usize) -> Result<Src, Error> {
        let n = self.p.node(m);
        let k = n.ty.matrix_size().unwrap_or(4) as usize;
        match &n.op {
            Op::Promote(a) => self.row(*a, i),
            Op::Const(v) => {
                let mut c = [0.0; 4];
                for (j, x) in c.iter_mut().enumerate().take(k) {
                    *x = v.get(i * k + j).map_or(0.0, |b| b.get());
                }
                Ok(self.constant(c))
            }
            // A host matrix is uploaded whole (its rows may not be).
            _ if n.stage <= Level::PrimitiveGroup && self.slots.contains_key(&m) => {
                Ok(Src::named(format!("program.local[{}]", self.slots[&m] + i as u32)))
            }
            Op::Rows(v) => self.src(v[i]),
            _ if n.stage <= Level::PrimitiveGroup => {
                Err(Error::internal(format!("host matrix `{}` has no parameter slots", self.name(m))))
            }
            _ => Err(Error::unsupported(format!(
                "matrix `{}` computed in the {} stage: ARB profiles keep no matrices in temporaries",
                self.name(m),
                self.stage.as_str()
            ))),
        }
    }

    /// Is node `h` computed by no instruction of its own?
    fn is_alias(&self, h: Handle) -> bool {
        let n = self.p.node(h);
        match &n.op {
            Op::Input(_) | Op::Promote(_) | Op::Const(_) | Op::Bool(_) | Op::Rows(_) => true,
            Op::Index(..) | Op::Unary(UnaryOp::Neg, _) => true,
            Op::Call(Builtin::Rgb | Builtin::Alpha, _) => true,
            Op::Construct(v) => v.len() == 1 && size_of(self.p.node(v[0]).ty) == size_of(n.ty),
            _ => false,
        }
    }

    /// A `MUL` whose single use is an `ADD`/`SUB` of the same stage becomes part of a `MAD`.
    fn fusable(&self, h: Handle) -> bool {
        let n = self.p.node(h);
        let Op::Binary(BinaryOp::Mul, a, b) = n.op else { return false };
        if n.ty.float_size().is_none()
            || self.p.node(a).ty.float_size().is_none()
            || self.p.node(b).ty.float_size().is_none()
            || n.stage != self.stage
            || self.uses[h.0 as usize] != 1
        {
            return false;
        }
        let Some(u) = self.user[h.0 as usize] else { return false };
        let un = self.p.node(u);
        match un.op {
            Op::Binary(BinaryOp::Add | BinaryOp::Sub, x, y) => {
                un.stage == self.stage && x != y && un.ty.float_size().is_some()
            }
            _ => false,
        }
    }

    fn mul_operands(&mut self, h: Handle) -> Result<Option<(Src, Src)>, Error> {
        if !self.fused[h.0 as usize] {
            return Ok(None);
        }
        let Op::Binary(_, a, b) = self.p.node(h).op else { return Ok(None) };
        Ok(Some((self.src(a)?, self.src(b)?)))
    }

    fn node(&mut self, h: Handle) -> Result<(), Error> {
        if self.is_alias(h) || self.fused[h.0 as usize] {
            return Ok(());
        }
        let n = self.p.node(h).clone();
        let size = size_of(n.ty);
        let m = mask_n(size);
        let d = self.new_virtual();
        let ty_of = |s: &Self, x: Handle| s.p.node(x).ty;
        match &n.op {
            Op::Binary(op, a, b) if ty_of(self, *a).matrix_size().is_some() => {
                let k = ty_of(self, *a).matrix_size().unwrap_or(4);
                if *op != BinaryOp::Mul || ty_of(self, *b).float_size() != Some(k) {
                    return Err(Error::unsupported(format!(
                        "matrix `{}` in the {} stage: only matrix * vector is supported",
                        self.name(h),
                        self.stage.as_str()
                    )));
                }
                let v = self.src(*b)?;
                for i in 0..k as usize {
                    let r = self.row(*a, i)?;
                    self.emit(if k == 3 { "DP3" } else { "DP4" }, d, 1 << i, vec![r, v.clone()]);
                }
            }
            Op::Binary(op @ (BinaryOp::Add | BinaryOp::Sub), a, b) => {
                let (sa, mut sb) = (self.mul_operands(*a)?, self.mul_operands(*b)?);
                if sa.is_some() {
                    if let Some((x, y)) = sb.take() {
                        // Both operands are products: one MUL, one MAD.
                        let t = self.new_virtual();
                        self.emit("MUL", t, mask_n(size_of(ty_of(self, *b))), vec![x, y]);
                        let v = if size_of(ty_of(self, *b)) == 1 { Src::temp(t).comp(0) } else { Src::temp(t) };
                        self.vals.insert(*b, v);
                    }
                }
                match (sa, sb, op) {
                    (Some((x, y)), _, _) => {
                        let c = self.src(*b)?;
                        let c = if *op == BinaryOp::Sub { c.negate() } else { c };
                        self.emit("MAD", d, m, vec![x, y, c]);
                    }
                    (None, Some((x, y)), _) => {
                        let c = self.src(*a)?;
                        let x = if *op == BinaryOp::Sub { x.negate() } else { x };
                        self.emit("MAD", d, m, vec![x, y, c]);
                    }
                    (None, None, BinaryOp::Add) => {
                        let (x, y) = (self.src(*a)?, self.src(*b)?);
                        self.emit("ADD", d, m, vec![x, y]);
                    }
                    _ => {
                        let (x, y) = (self.src(*a)?, self.src(*b)?);
                        self.emit("SUB", d, m, vec![x, y]);
                    }
                }
            }
            // (Not by zero: no assembly literal is infinite; RCP makes it.)
            Op::Binary(BinaryOp::Div, a, b) if matches!(&self.p.node(*b).op, Op::Const(c) if c.iter().all(|x| (1.0 / x.get() as f32).is_finite())) =>
            {
                // Division by a constant: a product with its reciprocal.
                let x = self.src(*a)?;
                let Op::Const(v) = &self.p.node(*b).op else { unreachable!() };
                let inv: Vec<f64> = v.iter().map(|c| 1.0 / c.get()).collect();
                let mut c = [inv[0]; 4];
                for (i, x) in inv.iter().enumerate().take(4) {
                    c[i] = *x;
                }
                let r = self.constant(c);
                self.emit("MUL", d, m, vec![x, r]);
            }
            Op::Binary(op, a, b) => {
                let (x, y) = (self.src(*a)?, self.src(*b)?);
                match op {
                    BinaryOp::Mul | BinaryOp::And => self.emit("MUL", d, m, vec![x, y]),
                    BinaryOp::Or => self.emit("MAX", d, m, vec![x, y]),
                    BinaryOp::Div if matches!(&self.p.node(*a).op, Op::Const(c) if c.iter().all(|v| v.get() == 1.0)) => {
                        // 1 / y is the reciprocal itself (1 * r is r, NaN and infinities too).
                        let bs = size_of(ty_of(self, *b));
                        for i in 0..size as usize {
                            self.emit("RCP", d, 1 << i, vec![y.comp(if bs == 1 { 0 } else { i })]);
                        }
                    }
                    BinaryOp::Div => {
                        let bs = size_of(ty_of(self, *b));
                        let t = self.new_virtual();
                        for i in 0..bs as usize {
                            self.emit("RCP", t, 1 << i, vec![y.comp(i)]);
                        }
                        let r = if bs == 1 { Src::temp(t).comp(0) } else { Src::temp(t) };
                        self.emit("MUL", d, m, vec![x, r]);
                    }
                    BinaryOp::Lt => self.emit("SLT", d, m, vec![x, y]),
                    BinaryOp::Gt => self.emit("SLT", d, m, vec![y, x]),
                    BinaryOp::Le => self.emit("SGE", d, m, vec![y, x]),
                    BinaryOp::Ge => self.emit("SGE", d, m, vec![x, y]),
                    BinaryOp::Eq | BinaryOp::Ne => {
                        let (t, u) = (self.new_virtual(), self.new_virtual());
                        let (o1, o2) = if *op == BinaryOp::Eq { ("SGE", "MUL") } else { ("SLT", "MAX") };
                        self.emit(o1, t, m, vec![x.clone(), y.clone()]);
                        self.emit(o1, u, m, vec![y, x]);
                        self.emit(o2, d, m, vec![Src::temp(t), Src::temp(u)]);
                    }
                    BinaryOp::Add | BinaryOp::Sub => unreachable!(),
                }
            }
            Op::Unary(UnaryOp::Not, a) => {
                let (one, x) = (self.scalar(1.0), self.src(*a)?);
                self.emit("SUB", d, m, vec![one, x]);
            }
            Op::Construct(v) => {
                let mut j = 0usize;
                let mut consts = [0.0f64; 4];
                let mut cmask = 0u8;
                for &arg in v {
                    let an = self.p.node(arg);
                    let k = size_of(an.ty) as usize;
                    if let Op::Const(c) = &an.op {
                        for (i, x) in c.iter().enumerate().take(k) {
                            if j + i < 4 {
                                consts[j + i] = x.get();
                                cmask |= 1 << (j + i);
                            }
                        }
                    } else {
                        let s = self.src(arg)?;
                        let mut swz = [s.swz[0]; 4];
                        let mut mk = 0u8;
                        for i in 0..k {
                            if j + i < 4 {
                                swz[j + i] = s.swz[i];
                                mk |= 1 << (j + i);
                            }
                        }
                        self.emit("MOV", d, mk, vec![Src { swz, ..s }]);
                    }
                    j += k;
                }
                if cmask != 0 {
                    let c = self.constant(consts);
                    self.emit("MOV", d, cmask, vec![c]);
                }
            }
            Op::Call(f, args) => self.call(*f, args, d, size, h)?,
            _ => {
                return Err(Error::internal(format!(
                    "unsupported node `{}` in the {} stage",
                    self.name(h),
                    self.stage.as_str()
                )))
            }
        }
        let s = Src::temp(d);
        self.vals.insert(h, if size == 1 { s.comp(0) } else { s });
        Ok(())
    }

    /// `DP` of `a` with itself (or `b`) into `t.x`.
    fn dot(&mut self, t: u32, a: Src, b: Src, n: u8) {
        match n {
            4 => self.emit("DP4", t, 1, vec![a, b]),
            3 => self.emit("DP3", t, 1, vec![a, b]),
            2 => {
                self.emit("MUL", t, 3, vec![a, b]);
                self.emit("ADD", t, 1, vec![Src::temp(t).comp(0), Src::temp(t).comp(1)]);
            }
            _ => self.emit("MUL", t, 1, vec![a, b]),
        }
    }

    fn call(&mut self, f: Builtin, args: &[Handle], d: u32, size: u8, h: Handle) -> Result<(), Error> {
        let fp = is_fp(self);
        let m = mask_n(size);
        let mut a = Vec::new();
        for &x in args {
            if self.p.node(x).ty == Type::Texref {
                a.push(Src::named(String::new()));
            } else {
                a.push(self.src(x)?);
            }
        }
        let asz = |s: &Self, i: usize| size_of(s.p.node(args[i]).ty);
        let is_const = |s: &Self, i: usize, v: f64| match &s.p.node(args[i]).op {
            Op::Const(c) => c.iter().all(|b| b.get() == v),
            _ => false,
        };
        let stage = self.stage.as_str();
        let unsupported =
            |s: &Self| Error::unsupported(format!("`{f}` (`{}`) has no instructions in the {stage} stage", s.name(h)));
        use Builtin as B;
        match f {
            B::Normalize if size > 1 => {
                let t = self.new_virtual();
                self.dot(t, a[0].clone(), a[0].clone(), size);
                self.emit("RSQ", t, 1, vec![Src::temp(t).comp(0)]);
                // RSQ(0) is +inf and 0 * inf NaN: capping it at the largest
                // float makes the zero vector normalize to itself (as the
                // reference does) and changes no result where the squared
                // length is a positive float (RSQ of the smallest is 2.6e22).
                let cap = self.scalar(f32::MAX as f64);
                self.emit("MIN", t, 1, vec![Src::temp(t).comp(0), cap]);
                self.emit("MUL", d, m, vec![a[0].clone(), Src::temp(t).comp(0)]);
            }
            B::Normalize => {
                let (t, u, z) = (self.new_virtual(), self.new_virtual(), self.scalar(0.0));
                self.emit("SLT", t, 1, vec![z.clone(), a[0].clone()]);
                self.emit("SLT", u, 1, vec![a[0].clone(), z]);
                self.emit("SUB", d, 1, vec![Src::temp(t).comp(0), Src::temp(u).comp(0)]);
            }
            B::Dot => {
                let n = asz(self, 0).max(asz(self, 1));
                self.dot(d, a[0].clone(), a[1].clone(), n);
            }
            B::Length | B::Distance => {
                let n = asz(self, 0).max(if f == B::Distance { asz(self, 1) } else { 0 });
                let t = self.new_virtual();
                let v = if f == B::Distance {
                    self.emit("SUB", t, mask_n(n), vec![a[0].clone(), a[1].clone()]);
                    Src::temp(t)
                } else {
                    a[0].clone()
                };
                if n == 1 {
                    self.emit("ABS", d, 1, vec![v.comp(0)]);
                } else {
                    let u = self.new_virtual();
                    self.dot(u, v.clone(), v, n);
                    self.emit("RSQ", u, 1, vec![Src::temp(u).comp(0)]);
                    self.emit("RCP", d, 1, vec![Src::temp(u).comp(0)]);
                }
            }
            B::Cross => self.emit("XPD", d, 7, vec![a[0].clone(), a[1].clone()]),
            B::Min | B::Max => {
                let op = if f == B::Min { "MIN" } else { "MAX" };
                self.emit(op, d, m, vec![a[0].clone(), a[1].clone()]);
            }
            B::Clamp | B::Clamp01 => {
                let sat = f == B::Clamp01 || (is_const(self, 1, 0.0) && is_const(self, 2, 1.0));
                if sat && fp {
                    self.emit("MOV", d, m, vec![a[0].clone()]);
                    if let Some(i) = self.insts.last_mut() {
                        i.sat = true;
                    }
                } else {
                    let (lo, hi) = if f == B::Clamp01 {
                        (self.scalar(0.0), self.scalar(1.0))
                    } else {
                        (a[1].clone(), a[2].clone())
                    };
                    let t = self.new_virtual();
                    self.emit("MAX", t, m, vec![a[0].clone(), lo]);
                    self.emit("MIN", d, m, vec![Src::temp(t), hi]);
                }
            }
            B::Lerp => {
                if fp {
                    self.emit("LRP", d, m, vec![a[2].clone(), a[1].clone(), a[0].clone()]);
                } else {
                    let t = self.new_virtual();
                    self.emit("SUB", t, m, vec![a[1].clone(), a[0].clone()]);
                    self.emit("MAD", d, m, vec![a[2].clone(), Src::temp(t), a[0].clone()]);
                }
            }
            B::Select => {
                if fp {
                    self.emit("CMP", d, m, vec![a[0].negate(), a[1].clone(), a[2].clone()]);
                } else {
                    let t = self.new_virtual();
                    self.emit("SUB", t, m, vec![a[1].clone(), a[2].clone()]);
                    self.emit("MAD", d, m, vec![a[0].clone(), Src::temp(t), a[2].clone()]);
                }
            }
            B::Abs => self.emit("ABS", d, m, vec![a[0].clone()]),
            B::Floor => self.emit("FLR", d, m, vec![a[0].clone()]),
            B::Frac => self.emit("FRC", d, m, vec![a[0].clone()]),
            B::Sqrt => {
                let t = self.new_virtual();
                for i in 0..size as usize {
                    self.emit("RSQ", t, 1 << i, vec![a[0].comp(i)]);
                    self.emit("RCP", d, 1 << i, vec![Src::temp(t).comp(i)]);
                }
            }
            B::Rsqrt => self.per_component("RSQ", d, size, &a[0]),
            B::Rcp => self.per_component("RCP", d, size, &a[0]),
            B::Exp2 => self.per_component("EX2", d, size, &a[0]),
            B::Log2 => self.per_component("LG2", d, size, &a[0]),
            B::Sin | B::Cos if !fp => {
                let op = if f == B::Sin { "SIN" } else { "COS" };
                return Err(Error::unsupported(format!(
                    "`{f}` in the vertex stage: ARB_vertex_program has no {op} instruction (NV30 programs are selected as ARB ones)"
                )));
            }
            B::Sin => self.per_component("SIN", d, size, &a[0]),
            B::Cos => self.per_component("COS", d, size, &a[0]),
            B::Pow => {
                for i in 0..size as usize {
                    self.emit("POW", d, 1 << i, vec![a[0].comp(i), a[1].comp(i)]);
                }
            }
            B::XyzScreen if fp => {
                let (s, o) = (self.constant([1.0, 1.0, 1.0, 0.0]), self.constant([0.0, 0.0, 0.0, 1.0]));
                self.emit("MAD", d, 15, vec![Src::named("fragment.position".into()), s, o]);
            }
            B::Texture | B::Texture3d | B::TextureCube if fp => {
                let Some(unit) = self.plan.textures.iter().position(|t| t.node == args[0]) else {
                    return Err(Error::internal(format!("`{}`: texture has no unit", self.name(h))));
                };
                let target = match f.tex() {
                    Some(TexDim::D3) => "3D",
                    Some(TexDim::Cube) => "CUBE",
                    Some(TexDim::D2) | None => "2D",
                };
                let op = if asz(self, 1) == 4 && f != B::TextureCube { "TXP" } else { "TEX" };
                self.insts.push(Inst {
                    op,
                    sat: false,
                    dst: Reg::Temp(d),
                    mask: 15,
                    srcs: vec![a[1].clone()],
                    tex: Some((unit, target)),
                    span: self.cur,
                });
            }
            // Fragment-only built-ins in a vertex program, derivatives and
            // matrix functions (matrices live in parameters, not temporaries).
            B::XyzScreen | B::Texture | B::Texture3d | B::TextureCube | B::Ddx | B::Ddy => {
                return Err(unsupported(self))
            }
            B::Invert | B::Transpose | B::Affine => return Err(unsupported(self)),
            // Swizzles of their operand (`is_alias`), and expanded by lowering.
            B::Rgb | B::Alpha | B::Integrate => {
                return Err(Error::internal(format!("`{f}` reached instruction selection")))
            }
        }
        Ok(())
    }

    /// One scalar instruction per component (the ARB scalar opcodes).
    fn per_component(&mut self, op: &'static str, d: u32, size: u8, a: &Src) {
        for i in 0..size as usize {
            self.emit(op, d, 1 << i, vec![a.comp(i)]);
        }
    }

    /// `MOV out, value` for an output.
    fn output(&mut self, out: String, h: Handle) -> Result<(), Error> {
        let size = size_of(self.p.node(h).ty);
        let s = self.src(h)?;
        self.insts.push(Inst {
            op: "MOV",
            sat: false,
            dst: Reg::Named(out),
            mask: mask_n(size),
            srcs: vec![s],
            tex: None,
            span: Some(self.p.node(h).span),
        });
        Ok(())
    }
}

/// Retargets a value written only to be moved to an output onto that output.
pub(super) fn forward_outputs(insts: &mut Vec<Inst>) {
    let mut i = 0;
    while i < insts.len() {
        let inst = &insts[i];
        let candidate = match (&inst.dst, inst.srcs.first()) {
            (Reg::Named(_), Some(Src { reg: Reg::Temp(v), swz, neg: false }))
                if inst.op == "MOV" && !inst.sat && (0..4).all(|c| inst.mask & (1 << c) == 0 || swz[c] == c as u8) =>
            {
                Some(*v)
            }
            _ => None,
        };
        if let Some(v) = candidate {
            let reads = insts.iter().flat_map(|x| &x.srcs).filter(|s| s.reg == Reg::Temp(v)).count();
            let defs: Vec<usize> = (0..i).filter(|&j| insts[j].dst == Reg::Temp(v)).collect();
            let covered = defs.iter().fold(0u8, |m, &j| m | insts[j].mask);
            let tex_def = defs.iter().any(|&j| insts[j].tex.is_some());
            if reads == 1 && !defs.is_empty() && covered & insts[i].mask == insts[i].mask && !tex_def {
                let out = insts[i].dst.clone();
                let mask = insts[i].mask;
                for &j in &defs {
                    insts[j].dst = out.clone();
                    insts[j].mask &= mask;
                }
                insts.remove(i);
                // The retargeted definitions may themselves be moves of a value.
                i = 0;
                continue;
            }
        }
        i += 1;
    }
    insts.retain(|x| x.mask != 0);
}

/// Drops the moves that allocation made into copies of a register onto
/// itself (`MOV R5.x, R5.x`: a packed component already in place).
pub(super) fn drop_self_moves(insts: &mut Vec<Inst>) {
    insts.retain(|i| {
        let [src] = i.srcs.as_slice() else { return true };
        let in_place = (0..4).all(|c| i.mask & (1 << c) == 0 || src.swz[c] == c as u8);
        !(i.op == "MOV" && !i.sat && !src.neg && src.reg == i.dst && matches!(i.dst, Reg::Temp(_)) && in_place)
    });
}

/// Linear scan over the instruction list: virtual registers to the fewest
/// TEMPs. A register is free after the last instruction that reads or
/// writes its value; a source read for the last time may share its register
/// with the destination (sources are read before the result is written).
pub(super) fn allocate(insts: &mut [Inst]) -> u32 {
    let mut last: HashMap<u32, usize> = HashMap::new();
    for (i, inst) in insts.iter().enumerate() {
        let regs = inst.srcs.iter().map(|s| &s.reg).chain(std::iter::once(&inst.dst));
        for r in regs {
            if let Reg::Temp(v) = r {
                last.insert(*v, i);
            }
        }
    }
    let mut phys: HashMap<u32, u32> = HashMap::new();
    let mut free: Vec<u32> = Vec::new();
    let mut active: Vec<u32> = Vec::new();
    let mut count = 0u32;
    for (i, inst) in insts.iter_mut().enumerate() {
        if let Reg::Temp(v) = inst.dst {
            if !phys.contains_key(&v) {
                active.retain(|w| {
                    let done = last[w] <= i;
                    if done {
                        free.push(phys[w]);
                    }
                    !done
                });
                // Lowest free register first, for a stable, readable output.
                free.sort_unstable_by(|a, b| b.cmp(a));
                let r = free.pop().unwrap_or_else(|| {
                    count += 1;
                    count - 1
                });
                phys.insert(v, r);
                active.push(v);
            }
        }
        for s in inst.srcs.iter_mut() {
            if let Reg::Temp(v) = s.reg {
                s.reg = Reg::Temp(phys[&v]);
            }
        }
        if let Reg::Temp(v) = inst.dst {
            inst.dst = Reg::Temp(phys[&v]);
        }
    }
    count
}

fn is_tex(i: &Inst) -> bool {
    i.tex.is_some()
}

/// Texture indirections, as Mesa counts them (ARB_fragment_program issue 24).
fn indirections(insts: &[Inst]) -> u32 {
    let mut n = 1;
    let (mut temps_output, mut alu_temps) = (0u64, 0u64);
    for i in insts {
        let dst_temp = match i.dst {
            Reg::Temp(t) => Some(t),
            _ => None,
        };
        if is_tex(i) {
            let src_written = matches!(i.srcs[0].reg, Reg::Temp(t) if temps_output & (1 << t) != 0);
            let dst_alu = dst_temp.is_some_and(|t| alu_temps & (1 << t) != 0);
            if src_written || dst_alu {
                n += 1;
                temps_output = 0;
                alu_temps = 0;
            }
        } else {
            for s in &i.srcs {
                if let Reg::Temp(t) = s.reg {
                    alu_temps |= 1 << t;
                }
            }
            if let Some(t) = dst_temp {
                alu_temps |= 1 << t;
            }
        }
        if let Some(t) = dst_temp {
            temps_output |= 1 << t;
        }
    }
    n
}

/// The program text, and the source span of each of its lines (`None` for
/// declarations and comments).
fn text(header: &str, comment: &str, pool: &[[u32; 4]], temps: u32, insts: &[Inst]) -> (String, Vec<Option<Span>>) {
    let mut o = format!("{header}\n# {comment}\n");
    for (i, c) in pool.iter().enumerate() {
        let v: Vec<String> = c.iter().map(|b| fmt_float(f32::from_bits(*b) as f64)).collect();
        writeln!(o, "PARAM c{i} = {{{}}};", v.join(", ")).ok();
    }
    if temps > 0 {
        let names: Vec<String> = (0..temps).map(|t| format!("r{t}")).collect();
        writeln!(o, "TEMP {};", names.join(", ")).ok();
    }
    for i in insts {
        let mut line = format!("{}{} {}", i.op, if i.sat { "_SAT" } else { "" }, fmt_reg(&i.dst));
        if i.mask != 15 {
            line.push('.');
            line.extend((0..4).filter(|c| i.mask & (1 << c) != 0).map(|c| XYZW[c]));
        }
        for s in &i.srcs {
            write!(line, ", {}", fmt_src(s)).ok();
        }
        if let Some((unit, target)) = i.tex {
            write!(line, ", texture[{unit}], {target}").ok();
        }
        writeln!(o, "{line};").ok();
    }
    o.push_str("END\n");
    let head = o.lines().count() - insts.len() - 1;
    let lines = std::iter::repeat_n(None, head).chain(insts.iter().map(|i| i.span)).chain([None]).collect();
    (o, lines)
}

fn counts(insts: &[Inst], temps: u32, fp: bool) -> ArbCounts {
    let tex = insts.iter().filter(|i| is_tex(i)).count() as u32;
    let mut params: Vec<String> = Vec::new();
    let mut attrs: Vec<String> = Vec::new();
    for s in insts.iter().flat_map(|i| &i.srcs) {
        if let Reg::Named(n) = &s.reg {
            let list = if n.starts_with("program.local") || n.starts_with('c') { &mut params } else { &mut attrs };
            if !list.contains(n) {
                list.push(n.clone());
            }
        }
    }
    ArbCounts {
        instructions: insts.len() as u32 + 1,
        alu_instructions: if fp { insts.len() as u32 - tex } else { 0 },
        tex_instructions: if fp { tex } else { 0 },
        tex_indirections: if fp { indirections(insts) } else { 0 },
        temporaries: temps,
        parameters: params.len() as u32,
        attributes: attrs.len() as u32,
    }
}

/// One stage's selected code, over virtual registers, before output
/// forwarding and register allocation (shared with the NV back end).
pub(super) struct Selected {
    pub(super) stage: Level,
    pub(super) insts: Vec<Inst>,
    /// Pooled constants, `c{i}` in the instruction list.
    pub(super) pool: Vec<[u32; 4]>,
    /// The first virtual register not yet used.
    pub(super) next_virtual: u32,
}

/// Constants pooled again in the order the final instructions first read
/// them, as Mesa's parser adds them: a constant whose four components are
/// all found in an earlier one (same position first) reads that one through
/// a swizzle. Selection pools them in the order it asks for them, which is
/// not always the order they are used (`select` asks for its condition
/// first), and Mesa's parameter count would then differ from ours.
pub(super) fn repool(insts: &mut [Inst], pool: &[[u32; 4]]) -> Vec<[u32; 4]> {
    let mut new: Vec<[u32; 4]> = Vec::new();
    let mut placed: HashMap<usize, (usize, [u8; 4])> = HashMap::new();
    for inst in insts.iter_mut() {
        for src in inst.srcs.iter_mut() {
            let Reg::Named(n) = &src.reg else { continue };
            let Some(old) = n.strip_prefix('c').and_then(|d| d.parse::<usize>().ok()) else { continue };
            let Some(&v) = pool.get(old) else { continue };
            let (at, swz) = *placed.entry(old).or_insert_with(|| find_or_add(&mut new, v.map(Some)));
            src.reg = Reg::Named(format!("c{at}"));
            src.swz = src.swz.map(|k| swz[k as usize]);
        }
    }
    new
}

/// Instruction selection for both stages of `p` (vertex, then fragment),
/// with the outputs written by `MOV`s to `result.*`.
/// `target` names the profile in errors (NV30 programs are selected here too).
pub(super) fn select(p: &Program, plan: &Plan, target: &str) -> Result<[Selected; 2], Error> {
    let (slots, _viewport) = local_slots(plan);
    let n = p.nodes.len();
    let live = p.live();
    let mut uses = vec![0u32; n];
    let mut user = vec![None; n];
    for (i, node) in p.nodes.iter().enumerate() {
        if !live[i] || node.stage < Level::Vertex {
            continue;
        }
        for o in p.operands(Handle(i as u32)) {
            uses[o.0 as usize] += 1;
            user[o.0 as usize] = Some(Handle(i as u32));
        }
    }
    for h in [p.color, p.position].into_iter().chain(plan.interpolants.iter().map(|i| i.node)) {
        uses[h.0 as usize] += 1;
        user[h.0 as usize] = None;
    }
    let mut out = Vec::new();
    for stage in [Level::Vertex, Level::Fragment] {
        let mut s = Stage {
            p,
            plan,
            stage,
            slots: &slots,
            insts: Vec::new(),
            next_virtual: 0,
            vals: HashMap::new(),
            pool: Vec::new(),
            uses: &uses,
            user: &user,
            fused: vec![false; n],
            cur: None,
        };
        let nodes = if stage == Level::Vertex { &plan.vertex } else { &plan.fragment };
        for &h in nodes {
            s.fused[h.0 as usize] = s.fusable(h);
        }
        for &h in nodes {
            s.cur = Some(p.node(h).span);
            s.node(h).map_err(|e| e.at(p.node(h).span).in_stage(&p.shader, stage, target))?;
        }
        if stage == Level::Vertex {
            for i in &plan.interpolants {
                s.output(format!("result.texcoord[{}]", i.location), i.node)
                    .map_err(|e| e.at(p.node(i.node).span).in_stage(&p.shader, stage, target))?;
            }
            s.output("result.position".into(), p.position)
                .map_err(|e| e.at(p.node(p.position).span).in_stage(&p.shader, stage, target))?;
        } else {
            s.output("result.color".into(), p.color)
                .map_err(|e| e.at(p.node(p.color).span).in_stage(&p.shader, stage, target))?;
        }
        out.push(Selected { stage, insts: s.insts, pool: s.pool, next_virtual: s.next_virtual });
    }
    let fragment = out.pop().ok_or_else(|| Error::internal("no fragment stage"))?;
    let vertex = out.pop().ok_or_else(|| Error::internal("no vertex stage"))?;
    Ok([vertex, fragment])
}

/// Texture coordinate sets an ARB program may address: the `arb`
/// profile's fragment interpolants (Mesa's `MAX_TEXTURE_COORDS`).
fn tex_coords() -> u32 {
    static N: std::sync::OnceLock<u32> = std::sync::OnceLock::new();
    *N.get_or_init(|| crate::cost::profile("arb").and_then(|p| p.fragment.interpolants).unwrap_or(u32::MAX))
}

/// Emits the `!!ARBvp1.0` and `!!ARBfp1.0` programs of `p`.
pub fn emit_arb(p: &Program, plan: &Plan) -> Result<ArbPrograms, Error> {
    let sets = tex_coords();
    if let Some(i) = plan.interpolants.iter().find(|i| i.location + crate::plan::locations(i.ty) > sets) {
        return Err(Error::over_limit(format!(
            "interpolant `{}` needs texture coordinate set {}: ARB programs have {sets}",
            i.name, i.location
        ))
        .at(p.node(i.node).span));
    }
    let mut out = Vec::new();
    for mut s in select(p, plan, "ARB")? {
        let stage = s.stage;
        forward_outputs(&mut s.insts);
        optimize(&mut s.insts, &mut s.pool, stage == Level::Fragment);
        if stage == Level::Fragment {
            compare_in_cmp(&mut s.insts, &s.pool);
        }
        let temps = allocate(&mut s.insts);
        drop_self_moves(&mut s.insts);
        let pool = repool(&mut s.insts, &s.pool);
        let fp = stage == Level::Fragment;
        let c = counts(&s.insts, temps, fp);
        let header = if fp { "!!ARBfp1.0" } else { "!!ARBvp1.0" };
        let comment = format!("Generated by rtsl from surface shader `{}`: {} program.", p.shader, stage.as_str());
        out.push((text(header, &comment, &pool, temps, &s.insts), c));
    }
    let ((fragment, fragment_lines), fragment_counts) = out.pop().unwrap_or_default();
    let ((vertex, vertex_lines), vertex_counts) = out.pop().unwrap_or_default();
    Ok(ArbPrograms { vertex, fragment, vertex_counts, fragment_counts, vertex_lines, fragment_lines })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (xorshift).
    struct Rng(u64);
    impl Rng {
        fn below(&mut self, n: u32) -> u32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 % n as u64) as u32
        }
    }

    /// Straight-line lists of random instructions over virtual registers:
    /// allocation uses exactly as many registers as are ever live at once
    /// (a value lives from its first write to its last read or write, and a
    /// value read for the last time may give its register to the result),
    /// the minimum, and every read finds the value its virtual register had.
    #[test]
    fn allocation_reaches_the_most_values_live_at_once() {
        let mut rng = Rng(0x5254_534c);
        for _ in 0..500 {
            let n = 1 + rng.below(40) as usize;
            let mut insts = Vec::new();
            let mut defined: Vec<u32> = Vec::new();
            for i in 0..n {
                let reads = if defined.is_empty() { 0 } else { rng.below(3) };
                let srcs: Vec<Src> =
                    (0..reads).map(|_| Src::temp(defined[rng.below(defined.len() as u32) as usize])).collect();
                // A new value, or another component of an earlier one.
                let dst = if defined.is_empty() || rng.below(4) != 0 {
                    i as u32 + 100
                } else {
                    defined[rng.below(defined.len() as u32) as usize]
                };
                if !defined.contains(&dst) {
                    defined.push(dst);
                }
                insts.push(Inst { op: "ADD", sat: false, dst: Reg::Temp(dst), mask: 1, srcs, tex: None, span: None });
            }
            let (mut first, mut last) = (HashMap::new(), HashMap::new());
            for (i, inst) in insts.iter().enumerate() {
                for r in inst.srcs.iter().map(|s| &s.reg).chain([&inst.dst]) {
                    if let Reg::Temp(v) = r {
                        first.entry(*v).or_insert(i);
                        last.insert(*v, i);
                    }
                }
            }
            let live_after =
                |i: usize| first.keys().filter(|v| first[*v] <= i && (last[*v] > i || first[*v] == i)).count();
            let most = (0..n).map(live_after).max().unwrap_or(0) as u32;
            let virtual_insts = insts.clone();
            let temps = allocate(&mut insts);
            assert_eq!(temps, most, "{virtual_insts:?}");
            // Which virtual value each physical register holds, step by step.
            let mut holds: HashMap<u32, u32> = HashMap::new();
            for (v, p) in virtual_insts.iter().zip(&insts) {
                for (vs, ps) in v.srcs.iter().zip(&p.srcs) {
                    let (Reg::Temp(vv), Reg::Temp(pp)) = (&vs.reg, &ps.reg) else { unreachable!() };
                    assert_eq!(holds.get(pp), Some(vv), "a read finds its value");
                }
                let (Reg::Temp(vd), Reg::Temp(pd)) = (&v.dst, &p.dst) else { unreachable!() };
                holds.insert(*pd, *vd);
            }
        }
    }
}
