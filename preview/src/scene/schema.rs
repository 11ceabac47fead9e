//! The scene file as written (`rtsl.scene/1`, TOML). Every table rejects
//! keys it does not know, so a typo is an error at the key, not a silently
//! ignored setting. `docs/scenes.md` documents each key.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

pub const SCHEMA: &str = "rtsl.scene/1";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub schema: Spanned<String>,
    /// Width and height in pixels (`--size` overrides).
    pub size: Option<Spanned<[u32; 2]>>,
    /// Seconds (`--time` overrides).
    pub time: Option<f64>,
    pub background: Option<[f64; 4]>,
    /// `__ambient` (and `Ca`).
    pub ambient: Option<[f64; 4]>,
    /// Multisampling: 1 or 4.
    pub samples: Option<Spanned<u32>>,
    pub camera: Option<CameraFile>,
    #[serde(default)]
    pub textures: BTreeMap<String, Spanned<TextureFile>>,
    #[serde(default, rename = "light")]
    pub lights: Vec<Spanned<LightFile>>,
    #[serde(default, rename = "object")]
    pub objects: Vec<Spanned<ObjectFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraFile {
    pub eye: [f64; 3],
    pub target: Option<[f64; 3]>,
    pub up: Option<[f64; 3]>,
    /// Vertical field of view, degrees.
    pub fov: Option<Spanned<f64>>,
    pub near: Option<Spanned<f64>>,
    pub far: Option<Spanned<f64>>,
    /// Degrees per second about the target's vertical axis.
    pub orbit: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextureFile {
    /// `noise`, `permutation`, `star`, `checker`, `anisotropic`,
    /// `marschner_lobb`, `marschner_lobb_gradient`, `transfer`,
    /// `packed_depth`.
    pub generate: Option<Spanned<String>>,
    /// A PNG file, relative to the scene.
    pub file: Option<Spanned<String>>,
    /// Slices stacked in `file` (a 3D texture).
    pub layers: Option<u32>,
    pub size: Option<Spanned<u32>>,
    pub seed: Option<u64>,
    /// `linear` (default) or `nearest`.
    pub filter: Option<Spanned<String>>,
    /// `repeat` (default), `clamp` or `mirror`.
    pub wrap: Option<Spanned<String>>,
    pub checks: Option<u32>,
    pub colors: Option<[[f64; 4]; 2]>,
    pub kd: Option<f64>,
    pub ks: Option<f64>,
    pub exponent: Option<f64>,
    pub iso: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightFile {
    /// A light shader, or `default_light`.
    pub shader: Spanned<String>,
    /// The file that defines it, relative to the scene (default: each
    /// object's own shader file).
    pub file: Option<Spanned<String>>,
    /// World space; w = 0 is a direction.
    pub position: Option<[f64; 4]>,
    #[serde(default)]
    pub params: BTreeMap<String, Spanned<ParamValue>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectFile {
    pub name: Option<String>,
    /// `quad`, `plane`, `sphere`, `cube`, `torus`, `obj`, `slices`.
    pub shape: Spanned<String>,
    /// The OBJ file of `shape = "obj"`, relative to the scene.
    pub file: Option<Spanned<String>>,
    /// The `.rtsl` file, relative to the scene.
    pub shader: Spanned<String>,
    /// The surface shader, when the file has several.
    pub surface: Option<Spanned<String>>,
    pub segments: Option<Spanned<Vec<u32>>>,
    pub radii: Option<[f64; 2]>,
    /// Slices through the volume (`shape = "slices"`).
    pub slices: Option<Spanned<u32>>,
    pub translate: Option<[f64; 3]>,
    /// Degrees about x, then y, then z.
    pub rotate: Option<[f64; 3]>,
    pub scale: Option<Spanned<ParamValue>>,
    /// Degrees per second added to `rotate`.
    pub spin: Option<[f64; 3]>,
    /// `none` (default), `alpha`, `premultiplied` or `add`.
    pub blend: Option<Spanned<String>>,
    /// Default: true for `blend = "none"`, false otherwise.
    pub depth_write: Option<bool>,
    /// `v` grows downwards (image convention, as the chapter's flame
    /// expects) instead of upwards.
    pub flip_v: Option<bool>,
    /// Normals of zero length at the sphere's poles (a hard case).
    pub zero_pole_normals: Option<bool>,
    #[serde(default)]
    pub params: BTreeMap<String, Spanned<ParamValue>>,
    /// The slider range of a float parameter in the preview window.
    #[serde(default)]
    pub ranges: BTreeMap<String, Spanned<[f64; 2]>>,
}

/// A parameter's value: numbers, a texture or geometry stream by name, or
/// `time` / `voxels_per_slice`.
#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(untagged)]
pub enum ParamValue {
    Number(f64),
    Numbers(Vec<f64>),
    Name(String),
}
