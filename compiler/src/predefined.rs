//! Predefined variables: type, frequency and the contexts that see them.

use crate::syntax::ast::{Context, Level};
use crate::types::Type;

#[derive(Debug)]
pub struct Predefined {
    pub name: &'static str,
    pub ty: Type,
    pub level: Level,
    /// Surface, light, deformation: which shader contexts see it (plain
    /// functions see none).
    pub surface: bool,
    pub light: bool,
    pub deformation: bool,
    /// Per light in surface context (`L`, `H`, `Sdist`, `Cl`).
    pub perlight: bool,
    pub doc: &'static str,
}

impl Predefined {
    pub fn visible_in(&self, ctx: Context) -> bool {
        match ctx {
            Context::Surface => self.surface,
            Context::Light => self.light,
            Context::Deformation => self.deformation,
            Context::Plain => false,
        }
    }
    /// `Cl` takes the bound light shader's frequency.
    pub fn is_light_color(&self) -> bool {
        self.name == "Cl"
    }
    pub fn contexts_text(&self) -> &'static str {
        match (self.surface, self.light, self.deformation) {
            (true, true, true) => "shaders and surface, light functions",
            (true, true, false) => "surface and light shaders and functions",
            _ => "surface shaders and surface functions",
        }
    }
}

macro_rules! p {
    ($name:literal, $ty:expr, $level:ident, $s:expr, $l:expr, $d:expr, $pl:expr, $doc:literal) => {
        Predefined {
            name: $name,
            ty: $ty,
            level: Level::$level,
            surface: $s,
            light: $l,
            deformation: $d,
            perlight: $pl,
            doc: $doc,
        }
    };
}

const F3: Type = Type::Float(3);
const F4: Type = Type::Float(4);

pub static PREDEFINED: &[Predefined] = &[
    p!("__position", F4, Vertex, true, true, true, false, "Object-space vertex position."),
    p!("__normal", F3, Vertex, true, true, true, false, "Object-space vertex normal."),
    p!("__objnormal", F3, Vertex, true, true, true, false, "Object-space vertex normal (same as `__normal`)."),
    p!("__binormal", F3, Vertex, true, true, true, false, "Object-space vertex binormal."),
    p!("__objbinormal", F3, Vertex, true, true, true, false, "Object-space vertex binormal (same as `__binormal`)."),
    p!("__tangent", F3, Vertex, true, true, true, false, "Object-space vertex tangent."),
    p!("__texcoord0", F4, Vertex, true, true, true, false, "Texture coordinate set 0."),
    p!("__texcoord1", F4, Vertex, true, true, true, false, "Texture coordinate set 1."),
    p!("__texcoord2", F4, Vertex, true, true, true, false, "Texture coordinate set 2."),
    p!("__texcoord3", F4, Vertex, true, true, true, false, "Texture coordinate set 3."),
    p!("__texcoord4", F4, Vertex, true, true, true, false, "Texture coordinate set 4."),
    p!("__texcoord5", F4, Vertex, true, true, true, false, "Texture coordinate set 5."),
    p!("__texcoord6", F4, Vertex, true, true, true, false, "Texture coordinate set 6."),
    p!("__texcoord7", F4, Vertex, true, true, true, false, "Texture coordinate set 7."),
    p!("__color", F4, Vertex, true, true, true, false, "Vertex colour."),
    p!("__modelview", Type::Matrix4, PrimitiveGroup, true, true, true, false, "Object-to-eye transform."),
    p!("__projection", Type::Matrix4, PrimitiveGroup, true, true, true, false, "Eye-to-clip transform."),
    p!(
        "__mvp",
        Type::Matrix4,
        PrimitiveGroup,
        true,
        true,
        true,
        false,
        "Object-to-clip transform (projection x modelview)."
    ),
    p!(
        "__modelview3",
        Type::Matrix3,
        PrimitiveGroup,
        true,
        true,
        true,
        false,
        "Upper-left 3x3 of the modelview matrix."
    ),
    p!(
        "__invmodelview3",
        Type::Matrix3,
        PrimitiveGroup,
        true,
        true,
        true,
        false,
        "Inverse transpose of `__modelview3` (transforms normals)."
    ),
    p!("__ambient", F4, PrimitiveGroup, true, true, true, false, "Global ambient colour."),
    p!("P", F4, Vertex, true, true, false, false, "Eye-space surface position, `__modelview * __position`."),
    p!("Pobj", F4, Vertex, true, true, false, false, "Object-space surface position, w = 1."),
    p!("N", F3, Vertex, true, true, false, false, "Eye-space unit normal."),
    p!("B", F3, Vertex, true, true, false, false, "Eye-space unit binormal."),
    p!("T", F3, Vertex, true, true, false, false, "Eye-space unit tangent."),
    p!("E", F3, Vertex, true, true, false, false, "Eye-space unit vector from the surface to the eye."),
    p!("L", F3, Vertex, true, true, false, true, "Eye-space unit vector from the surface to the light (per light)."),
    p!("H", F3, Vertex, true, true, false, true, "Unit half-angle vector `normalize(L + E)` (per light)."),
    p!("Sdist", Type::Float(1), Vertex, true, true, false, true, "Distance from the surface to the light (per light)."),
    p!(
        "Cl",
        F4,
        Constant,
        true,
        false,
        false,
        true,
        "Colour of the light: the bound light shader's result (per light)."
    ),
    p!("Ca", F4, PrimitiveGroup, true, false, false, false, "Colour of the global ambient light."),
];

pub fn lookup(name: &str) -> Option<(usize, &'static Predefined)> {
    PREDEFINED.iter().enumerate().find(|(_, p)| p.name == name)
}
