//! Predefined variables: type, frequency and the contexts that see them.

use crate::ops::Level;
use crate::types::Type;

/// Which predefined variables a body sees.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Context {
    Surface,
    Light,
    Deformation,
    Plain,
}

#[derive(Debug)]
pub struct PredefinedDef {
    pub id: Predefined,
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

impl PredefinedDef {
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
        self.id == Predefined::Cl
    }
    pub fn contexts_text(&self) -> &'static str {
        match (self.surface, self.light, self.deformation) {
            (true, true, true) => "shaders and surface, light functions",
            (true, true, false) => "surface and light shaders and functions",
            _ => "surface shaders and surface functions",
        }
    }
}

/// Defines [`Predefined`] (one variant per row) and [`PREDEFINED`] (the
/// rows, in variant order) from one list.
macro_rules! predefined {
    ($($variant:ident = $name:literal, $ty:ident, $level:ident, $s:expr, $l:expr, $d:expr, $pl:expr, $doc:literal;)*) => {
        /// A predefined variable. Those of the geometry API (`__position`,
        /// `__modelview`...) are program inputs in the IR; the others
        /// (`P`, `N`, `L`...) are expanded by lowering into formulas over them.
        #[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Predefined {
            $($variant),*
        }

        /// The table, index-aligned with [`Predefined`]'s variants.
        pub static PREDEFINED: &[PredefinedDef] = &[$(PredefinedDef {
            id: Predefined::$variant,
            name: $name,
            ty: $ty,
            level: Level::$level,
            surface: $s,
            light: $l,
            deformation: $d,
            perlight: $pl,
            doc: $doc,
        }),*];
    };
}

const F1: Type = Type::Float(1);
const F3: Type = Type::Float(3);
const F4: Type = Type::Float(4);
const M3: Type = Type::Matrix3;
const M4: Type = Type::Matrix4;

predefined! {
    ApiPosition = "__position", F4, Vertex, true, true, true, false,
        "Object-space vertex position.";
    ApiNormal = "__normal", F3, Vertex, true, true, true, false,
        "Object-space vertex normal.";
    ApiObjnormal = "__objnormal", F3, Vertex, true, true, true, false,
        "Object-space vertex normal (same as `__normal`).";
    ApiBinormal = "__binormal", F3, Vertex, true, true, true, false,
        "Object-space vertex binormal.";
    ApiObjbinormal = "__objbinormal", F3, Vertex, true, true, true, false,
        "Object-space vertex binormal (same as `__binormal`).";
    ApiTangent = "__tangent", F3, Vertex, true, true, true, false,
        "Object-space vertex tangent.";
    ApiTexcoord0 = "__texcoord0", F4, Vertex, true, true, true, false,
        "Texture coordinate set 0.";
    ApiTexcoord1 = "__texcoord1", F4, Vertex, true, true, true, false,
        "Texture coordinate set 1.";
    ApiTexcoord2 = "__texcoord2", F4, Vertex, true, true, true, false,
        "Texture coordinate set 2.";
    ApiTexcoord3 = "__texcoord3", F4, Vertex, true, true, true, false,
        "Texture coordinate set 3.";
    ApiTexcoord4 = "__texcoord4", F4, Vertex, true, true, true, false,
        "Texture coordinate set 4.";
    ApiTexcoord5 = "__texcoord5", F4, Vertex, true, true, true, false,
        "Texture coordinate set 5.";
    ApiTexcoord6 = "__texcoord6", F4, Vertex, true, true, true, false,
        "Texture coordinate set 6.";
    ApiTexcoord7 = "__texcoord7", F4, Vertex, true, true, true, false,
        "Texture coordinate set 7.";
    ApiColor = "__color", F4, Vertex, true, true, true, false,
        "Vertex colour.";
    ApiModelview = "__modelview", M4, PrimitiveGroup, true, true, true, false,
        "Object-to-eye transform.";
    ApiProjection = "__projection", M4, PrimitiveGroup, true, true, true, false,
        "Eye-to-clip transform.";
    ApiMvp = "__mvp", M4, PrimitiveGroup, true, true, true, false,
        "Object-to-clip transform (projection x modelview).";
    ApiModelview3 = "__modelview3", M3, PrimitiveGroup, true, true, true, false,
        "Upper-left 3x3 of the modelview matrix.";
    ApiInvmodelview3 = "__invmodelview3", M3, PrimitiveGroup, true, true, true, false,
        "Inverse transpose of `__modelview3` (transforms normals).";
    ApiAmbient = "__ambient", F4, PrimitiveGroup, true, true, true, false,
        "Global ambient colour.";
    P = "P", F4, Vertex, true, true, false, false,
        "Eye-space surface position, `__modelview * __position`.";
    Pobj = "Pobj", F4, Vertex, true, true, false, false,
        "Object-space surface position, w = 1.";
    N = "N", F3, Vertex, true, true, false, false,
        "Eye-space unit normal.";
    B = "B", F3, Vertex, true, true, false, false,
        "Eye-space unit binormal.";
    T = "T", F3, Vertex, true, true, false, false,
        "Eye-space unit tangent.";
    E = "E", F3, Vertex, true, true, false, false,
        "Eye-space unit vector from the surface to the eye.";
    L = "L", F3, Vertex, true, true, false, true,
        "Eye-space unit vector from the surface to the light (per light).";
    H = "H", F3, Vertex, true, true, false, true,
        "Unit half-angle vector `normalize(L + E)` (per light).";
    Sdist = "Sdist", F1, Vertex, true, true, false, true,
        "Distance from the surface to the light (per light).";
    Cl = "Cl", F4, Constant, true, false, false, true,
        "Colour of the light: the bound light shader's result (per light).";
    Ca = "Ca", F4, PrimitiveGroup, true, false, false, false,
        "Colour of the global ambient light.";
}

impl Predefined {
    pub fn def(self) -> &'static PredefinedDef {
        &PREDEFINED[self as usize]
    }
    pub fn name(self) -> &'static str {
        self.def().name
    }
    /// A value the geometry API supplies (`__position`...): an input of the
    /// program, not a formula lowering expands.
    pub fn is_api_input(self) -> bool {
        self.name().starts_with("__")
    }
}

pub fn lookup(name: &str) -> Option<(usize, &'static PredefinedDef)> {
    PREDEFINED.iter().enumerate().find(|(_, p)| p.name == name)
}
