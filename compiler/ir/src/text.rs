//! `rtsl build --emit ir`: one line per live node.

use crate::program::{Input, Op, Program};

pub fn print(p: &Program) -> String {
    let live = p.live();
    let mut out = format!("; shader {}, {} light(s)\n", p.shader, p.lights.len());
    for (i, n) in p.nodes.iter().enumerate() {
        if !live[i] {
            continue;
        }
        let op = match &n.op {
            Op::Const(v) => format!("const {:?}", v.iter().map(|b| b.get()).collect::<Vec<_>>()),
            Op::Bool(b) => format!("bool {b}"),
            Op::Input(Input::Param { name, .. }) => format!("param {name}"),
            Op::Input(Input::Predefined(n)) => format!("input {}", n.name()),
            Op::Input(Input::LightPosition(l)) => format!("light{l}.position"),
            Op::Input(Input::LightParam { light, name, .. }) => format!("light{light}.{name}"),
            Op::Input(Input::Viewport) => "viewport".to_string(),
            Op::Input(Input::DeformParam { name, .. }) => format!("deformation.{name}"),
            Op::Unary(o, a) => format!("{o:?} %{}", a.0),
            Op::Binary(o, a, b) => format!("%{} {} %{}", a.0, o.as_str(), b.0),
            Op::Index(a, k) => format!("%{}[{k}]", a.0),
            Op::Construct(v) => format!("{{{}}}", v.iter().map(|h| format!("%{}", h.0)).collect::<Vec<_>>().join(", ")),
            Op::Rows(v) => format!("rows {{{}}}", v.iter().map(|h| format!("%{}", h.0)).collect::<Vec<_>>().join(", ")),
            Op::Call(f, v) => format!("{f}({})", v.iter().map(|h| format!("%{}", h.0)).collect::<Vec<_>>().join(", ")),
            Op::Promote(a) => format!("promote %{}", a.0),
        };
        let name = n.name.as_deref().map_or(String::new(), |s| format!("  ; {s}"));
        out.push_str(&format!("%{i:<4} {:<16} {:<8} = {op}{name}\n", n.stage.as_str(), n.ty.name()));
    }
    out.push_str(&format!("color = %{}\nposition = %{}\n", p.color.0, p.position.0));
    out
}
