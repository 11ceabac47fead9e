//! The source-level reference evaluator: a surface shader evaluated at one
//! point straight from the checked AST, with calls inlined as they are
//! evaluated, the lights' shaders run for `Cl` and `integrate` summed over
//! them, and every operation done by the reference numerics.
//!
//! It shares nothing with lowering (no IR, no folding, no common
//! subexpressions, no promotion), so it is the oracle for lowering and the
//! optimiser: at a point where interpolation is the identity, the IR
//! interpreter (`rtsl_ir::eval::color`) must give the same colour. The
//! lighting context follows `docs/language.md` ("The lighting context"),
//! written here afresh from the document.

use rtsl_ir::eval::Inputs;
use rtsl_ir::numerics::{self, EvalError, FragmentInputs, Precision, TextureSource, Value};
use rtsl_ir::{BinaryOp, Builtin, Predefined, Type, UnaryOp};

use crate::check::sema::{Callee, Res};
use crate::lower::LightBinding;
use crate::syntax::ast::{ExprId, ExprKind, FnId, StmtKind};
use crate::Analysis;

/// A value, or one per bound light (a perlight value in surface context).
#[derive(Clone, Debug)]
enum V {
    One(Value),
    Lights(Vec<Value>),
}

/// Evaluation deeper than this (calls within calls) is refused: the checker
/// forbids recursion, so only a bug gets here.
const MAX_DEPTH: usize = 256;

struct Eval<'a> {
    a: &'a Analysis,
    inputs: &'a Inputs,
    p: Precision,
    textures: &'a dyn TextureSource,
    frag: &'a FragmentInputs,
    /// The bound lights' shaders (`None`: the default headlight).
    lights: Vec<Option<FnId>>,
    /// Each light's colour, once its shader has run.
    cl: Vec<Value>,
    /// The light a light shader runs for (light context).
    light: Option<usize>,
    /// The bound deformation shader's result, which `__position` reads
    /// everywhere but in that shader.
    position: Option<Value>,
    depth: usize,
}

/// The colour `shader` computes with these inputs and lights, in precision
/// `p` (the default headlight when `lights` is empty), with `deformation`'s
/// result (its parameters from `inputs.deformation_params`) standing for
/// `__position`.
#[allow(clippy::too_many_arguments)] // one per thing a program reads
pub fn surface_color(
    a: &Analysis,
    shader: FnId,
    lights: &[LightBinding],
    deformation: Option<FnId>,
    inputs: &Inputs,
    p: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Value, EvalError> {
    let lights: Vec<Option<FnId>> =
        if lights.is_empty() { vec![None] } else { lights.iter().map(|l| l.shader).collect() };
    let mut ev = Eval {
        a,
        inputs,
        p,
        textures,
        frag,
        lights: lights.clone(),
        cl: Vec::new(),
        light: None,
        position: None,
        depth: 0,
    };
    if let Some(d) = deformation {
        let params = (0..a.ast.function(d).params.len())
            .map(|k| {
                let v = inputs.deformation_params.get(k).ok_or_else(|| unbound("a deformation parameter"))?;
                Ok(V::One(v.rounded(p)))
            })
            .collect::<Result<Vec<V>, EvalError>>()?;
        let r = ev.call(d, params)?;
        ev.position = Some(ev.one(r)?);
    }
    for (i, l) in lights.iter().enumerate() {
        let c = match l {
            None => Value::vector(&[1.0; 4]).ok_or_else(|| unbound("the headlight"))?,
            Some(f) => {
                ev.light = Some(i);
                let params = (0..a.ast.function(*f).params.len())
                    .map(|k| {
                        inputs
                            .light_params
                            .get(i)
                            .and_then(|v| v.get(k))
                            .cloned()
                            .ok_or_else(|| unbound("a light parameter"))
                    })
                    .collect::<Result<Vec<Value>, _>>()?;
                let r = ev.call(*f, params.into_iter().map(V::One).collect())?;
                ev.light = None;
                ev.one(r)?
            }
        };
        ev.cl.push(c);
    }
    let params = (0..a.ast.function(shader).params.len())
        .map(|k| inputs.params.get(k).cloned().map(|v| v.rounded(p)).ok_or_else(|| unbound("a shader parameter")))
        .collect::<Result<Vec<Value>, _>>()?;
    let r = ev.call(shader, params.into_iter().map(V::One).collect())?;
    ev.one(r)
}

fn unbound(what: &str) -> EvalError {
    EvalError::Unbound(what.to_string())
}

impl Eval<'_> {
    fn one(&self, v: V) -> Result<Value, EvalError> {
        match v {
            V::One(x) => Ok(x),
            V::Lights(_) => Err(unbound("a single value (a per-light value escaped)")),
        }
    }

    /// `f` applied to the values, per light when any is per light.
    fn map(&self, vs: &[V], f: &mut dyn FnMut(&[Value]) -> Result<Value, EvalError>) -> Result<V, EvalError> {
        let n = vs.iter().find_map(|v| if let V::Lights(l) = v { Some(l.len()) } else { None });
        let pick = |v: &V, i: usize| match v {
            V::One(x) => *x,
            V::Lights(l) => l[i],
        };
        match n {
            None => Ok(V::One(f(&vs.iter().map(|v| pick(v, 0)).collect::<Vec<_>>())?)),
            Some(n) => Ok(V::Lights(
                (0..n).map(|i| f(&vs.iter().map(|v| pick(v, i)).collect::<Vec<_>>())).collect::<Result<_, _>>()?,
            )),
        }
    }

    fn api(&self, pre: Predefined) -> Result<Value, EvalError> {
        if let (Predefined::ApiPosition, Some(p)) = (pre, self.position) {
            return Ok(p);
        }
        let pre = match pre {
            Predefined::ApiObjnormal => Predefined::ApiNormal,
            Predefined::ApiObjbinormal => Predefined::ApiBinormal,
            p => p,
        };
        self.inputs.predefined.get(&pre).map(|v| v.rounded(self.p)).ok_or_else(|| unbound(pre.name()))
    }

    fn b(&self, b: Builtin, args: &[Value]) -> Result<Value, EvalError> {
        numerics::call(b, args, self.p, self.textures, self.frag)
    }

    fn bin(&self, op: BinaryOp, x: &Value, y: &Value) -> Result<Value, EvalError> {
        numerics::binary(op, x, y, self.p)
    }

    /// The eye-space surface position divided by w.
    fn eye(&self) -> Result<Value, EvalError> {
        let p = self.bin(BinaryOp::Mul, &self.api(Predefined::ApiModelview)?, &self.api(Predefined::ApiPosition)?)?;
        let xyz = self.b(Builtin::Rgb, &[p])?;
        let w = numerics::index(&p, &Value::scalar(3.0), self.p)?;
        self.bin(BinaryOp::Div, &xyz, &w)
    }

    /// `L`, `H`, `Sdist` for light `i`.
    fn light_value(&self, pre: Predefined, i: usize) -> Result<Value, EvalError> {
        let lp = self.inputs.light_positions.get(i).ok_or_else(|| unbound("a light position"))?;
        let lp = Value::vector(lp).ok_or_else(|| unbound("a light position"))?.rounded(self.p);
        let to = self.bin(
            BinaryOp::Sub,
            &self.b(Builtin::Rgb, &[lp])?,
            &self.bin(BinaryOp::Mul, &self.eye()?, &numerics::index(&lp, &Value::scalar(3.0), self.p)?)?,
        )?;
        match pre {
            Predefined::Sdist => self.b(Builtin::Length, &[to]),
            Predefined::L => self.b(Builtin::Normalize, &[to]),
            _ => {
                let l = self.b(Builtin::Normalize, &[to])?;
                let e = self.predefined(Predefined::E)?;
                self.b(Builtin::Normalize, &[self.bin(BinaryOp::Add, &l, &self.one(e)?)?])
            }
        }
    }

    fn predefined(&self, pre: Predefined) -> Result<V, EvalError> {
        use Predefined as D;
        let one = |v: Value| Ok(V::One(v));
        match pre {
            D::P => one(self.bin(BinaryOp::Mul, &self.api(D::ApiModelview)?, &self.api(D::ApiPosition)?)?),
            D::Pobj => one(self.api(D::ApiPosition)?),
            D::Ca => one(self.api(D::ApiAmbient)?),
            D::E => one(self.b(Builtin::Normalize, &[numerics::unary(UnaryOp::Neg, &self.eye()?, self.p)?])?),
            D::N | D::B | D::T => {
                let (m, v) = match pre {
                    D::N => (D::ApiInvmodelview3, D::ApiNormal),
                    D::B => (D::ApiModelview3, D::ApiBinormal),
                    _ => (D::ApiModelview3, D::ApiTangent),
                };
                one(self.b(Builtin::Normalize, &[self.bin(BinaryOp::Mul, &self.api(m)?, &self.api(v)?)?])?)
            }
            D::L | D::H | D::Sdist => match self.light {
                Some(i) => one(self.light_value(pre, i)?),
                None => {
                    Ok(V::Lights((0..self.lights.len()).map(|i| self.light_value(pre, i)).collect::<Result<_, _>>()?))
                }
            },
            D::Cl => match self.light {
                Some(i) => self.cl.get(i).cloned().map(V::One).ok_or_else(|| unbound("Cl")),
                None => Ok(V::Lights(self.cl.clone())),
            },
            api => one(self.api(api)?),
        }
    }

    /// A value stored in a variable of type `ty` (clampf clamps).
    fn store(&self, v: V, ty: Option<Type>) -> Result<V, EvalError> {
        let Some(ty) = ty else { return Ok(v) };
        self.map(&[v], &mut |x| numerics::coerce(&x[0], ty, self.p))
    }

    fn call(&mut self, f: FnId, args: Vec<V>) -> Result<V, EvalError> {
        if self.depth > MAX_DEPTH {
            return Err(unbound("a call nested this deep"));
        }
        self.depth += 1;
        let r = self.body(f, args);
        self.depth -= 1;
        r
    }

    fn body(&mut self, f: FnId, args: Vec<V>) -> Result<V, EvalError> {
        let (a, func) = (self.a, self.a.ast.function(f));
        let sf = &a.sema.fns[f.0 as usize];
        let mut params = Vec::with_capacity(args.len());
        for (p, v) in func.params.iter().zip(args) {
            params.push(self.store(v, p.ty)?);
        }
        let mut locals: Vec<Option<V>> = vec![None; sf.locals.len()];
        for (si, stmt) in func.body.iter().enumerate() {
            match &stmt.kind {
                StmtKind::Decl(d) => {
                    let (Some(init), Some(&l)) = (d.init, sf.decl_local.get(&si)) else { continue };
                    let v = self.expr(init, &params, &locals)?;
                    locals[l as usize] = Some(self.store(v, d.ty)?);
                }
                StmtKind::Assign { value: Some(value), .. } => {
                    let v = self.expr(*value, &params, &locals)?;
                    match sf.assign_target.get(&si) {
                        Some(Res::Local(l)) => locals[*l as usize] = Some(self.store(v, sf.locals[*l as usize].ty)?),
                        Some(Res::Param(p)) => params[*p as usize] = self.store(v, func.params[*p as usize].ty)?,
                        _ => {}
                    }
                }
                StmtKind::Return(Some(e)) => return self.expr(*e, &params, &locals),
                _ => {}
            }
        }
        Err(unbound("a return value"))
    }

    fn expr(&mut self, e: ExprId, params: &[V], locals: &[Option<V>]) -> Result<V, EvalError> {
        let a = self.a;
        let p = self.p;
        match &a.ast.expr(e).kind {
            ExprKind::Number(x) => Ok(V::One(Value::scalar(crate::lower::literal(*x)).rounded(p))),
            ExprKind::Bool(b) => Ok(V::One(Value::Bool(*b))),
            ExprKind::Error => Err(unbound("an erroneous expression")),
            ExprKind::Paren(x) => self.expr(*x, params, locals),
            ExprKind::Name(_) => match a.sema.res(e) {
                Some(Res::Local(l)) => locals.get(l as usize).cloned().flatten().ok_or_else(|| unbound("a local")),
                Some(Res::Param(k)) => params.get(k as usize).cloned().ok_or_else(|| unbound("a parameter")),
                Some(Res::Constant(c)) => {
                    let d = &a.ast.constants[c as usize];
                    let init = d.init.ok_or_else(|| unbound("a constant"))?;
                    let v = self.expr(init, &[], &[])?;
                    self.store(v, d.ty)
                }
                Some(Res::Predefined(k)) => self.predefined(rtsl_ir::predefined::PREDEFINED[k as usize].id),
                Some(Res::Broken) | None => Err(unbound("a name")),
            },
            ExprKind::Unary { op, operand } => {
                let v = self.expr(*operand, params, locals)?;
                self.map(&[v], &mut |x| numerics::unary(*op, &x[0], p))
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let (l, r) = (self.expr(*lhs, params, locals)?, self.expr(*rhs, params, locals)?);
                self.map(&[l, r], &mut |x| numerics::binary(*op, &x[0], &x[1], p))
            }
            ExprKind::Index { base, index } => {
                let (b, i) = (self.expr(*base, params, locals)?, self.expr(*index, params, locals)?);
                self.map(&[b, i], &mut |x| numerics::index(&x[0], &x[1], p))
            }
            ExprKind::Brace { elems, rows } => {
                let vs = elems.iter().map(|&x| self.expr(x, params, locals)).collect::<Result<Vec<_>, _>>()?;
                self.map(&vs, &mut |x| numerics::construct(x, *rows, p))
            }
            ExprKind::Call { args, .. } => {
                let vs = args.iter().map(|&x| self.expr(x, params, locals)).collect::<Result<Vec<_>, _>>()?;
                match a.sema.callee(e) {
                    Some(Callee::User(f)) => self.call(f, vs),
                    Some(Callee::Builtin(Builtin::Integrate)) => {
                        let ty = a.sema.ty(e);
                        let per_light = match vs.into_iter().next() {
                            Some(V::Lights(l)) => l,
                            // Not perlight: one term per light, as the checker says.
                            Some(V::One(x)) => vec![x; self.lights.len()],
                            None => return Err(unbound("integrate's argument")),
                        };
                        Ok(V::One(numerics::integrate(&per_light, ty, p)?))
                    }
                    Some(Callee::Builtin(b)) => {
                        let (t, f) = (self.textures, self.frag);
                        self.map(&vs, &mut |x| numerics::call(b, x, p, t, f))
                    }
                    None => Err(unbound("a call")),
                }
            }
        }
    }
}
