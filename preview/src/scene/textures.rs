//! Scene textures: made from their tables (generators, PNG files), kept
//! between loads by what they are made from, bounded together.

use std::path::Path;
use std::sync::Arc;

use rtsl_compiler::ir::numerics::{Filter, Sampler, Texture, Wrap};
use toml::Spanned;

use super::{read_limited, relative, schema, span, Report, SceneDiagnostic, SceneTexture, MAX_TEXTURE, MAX_VOLUME};
use crate::texgen;

/// Textures kept between loads of a scene (the live preview reloads it on
/// every edit): a texture whose definition and file are unchanged comes back
/// as the same `Arc`, so it is neither made nor uploaded again.
#[derive(Default)]
pub struct TextureCache {
    pub(super) kept: std::collections::HashMap<String, SceneTexture>,
}

/// What a texture is made from: its table's values (not their positions in
/// the file) and, for a file, its size and modification time.
pub(super) fn texture_key(name: &str, tf: &schema::TextureFile, dir: &Path) -> String {
    let file = tf.file.as_ref().map(|f| {
        let path = relative(dir, f.get_ref());
        let meta = std::fs::metadata(&path).ok().map(|m| (m.len(), m.modified().ok()));
        format!("{} {meta:?}", path.display())
    });
    let v = |s: &Option<Spanned<String>>| s.as_ref().map(|s| s.get_ref().clone());
    format!(
        "{name}|{:?}|{file:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
        v(&tf.generate),
        tf.layers,
        tf.size.as_ref().map(|s| *s.get_ref()),
        tf.seed,
        v(&tf.filter),
        v(&tf.wrap),
        tf.checks,
        tf.colors,
        tf.kd,
        tf.ks,
        tf.exponent,
        tf.iso
    )
}

/// The texels a generated texture will have (0 for a file: known once read).
pub(super) fn estimated_texels(tf: &schema::TextureFile) -> usize {
    let generate = tf.generate.as_ref().map(|g| g.get_ref().as_str());
    let default = match generate {
        Some("star") => 256,
        Some("anisotropic") => 128,
        Some("packed_depth") => 1024,
        Some(_) => 64,
        None => return 0,
    };
    let n = tf.size.as_ref().map_or(default, |s| *s.get_ref()) as usize;
    match generate {
        Some("marschner_lobb" | "marschner_lobb_gradient") => n.saturating_mul(n).saturating_mul(n),
        _ => n.saturating_mul(n),
    }
}

pub(super) fn texture(
    name: &str,
    t: &Spanned<schema::TextureFile>,
    dir: &Path,
    report: &mut Report,
) -> Option<SceneTexture> {
    let tf = t.get_ref();
    let at = span(t);
    let size = |default: u32, max: u32, report: &mut Report| match &tf.size {
        Some(s) if *s.get_ref() == 0 || *s.get_ref() > max => {
            report.error("scene-value", span(s), format!("texture size must be 1 to {max}"));
            None
        }
        Some(s) => Some(*s.get_ref()),
        None => Some(default),
    };
    let seed = tf.seed.unwrap_or(1);
    let (texture, default_filter) = match (&tf.generate, &tf.file) {
        (Some(_), Some(f)) => {
            report.error("scene-schema", span(f), "a texture is either generated or read from a file, not both");
            return None;
        }
        (None, None) => {
            report.error("scene-schema", at, format!("texture `{name}` needs `generate` or `file`"));
            return None;
        }
        (None, Some(f)) => {
            let path = relative(dir, f.get_ref());
            let bytes = match read_limited(&path) {
                Ok(b) => b,
                Err(e) => {
                    report.error("scene-file", span(f), format!("cannot read {}: {e}", path.display()));
                    return None;
                }
            };
            match texgen::png(&bytes, tf.layers.unwrap_or(1)) {
                Ok(t) => (t, Filter::Linear),
                Err(e) => {
                    report.error("scene-file", span(f), format!("{}: {e}", path.display()));
                    return None;
                }
            }
        }
        (Some(g), None) => {
            let colors = tf.colors.map(|c| c.map(|c| c.map(|x| x as f32)));
            let t = match g.get_ref().as_str() {
                "noise" => (texgen::noise(size(64, MAX_TEXTURE, report)?, seed), Filter::Linear),
                "permutation" => (texgen::permutation(size(64, MAX_TEXTURE, report)?, seed), Filter::Nearest),
                "star" => (texgen::star(size(256, MAX_TEXTURE, report)?), Filter::Linear),
                "checker" => {
                    let [a, b] = colors.unwrap_or([[0.5, 0.5, 0.5, 1.0], [1.0; 4]]);
                    (texgen::checker(size(64, MAX_TEXTURE, report)?, tf.checks.unwrap_or(8), a, b), Filter::Nearest)
                }
                "anisotropic" => {
                    let (kd, ks, n) = (tf.kd.unwrap_or(0.6), tf.ks.unwrap_or(0.5), tf.exponent.unwrap_or(32.0));
                    (texgen::anisotropic(size(128, MAX_TEXTURE, report)?, kd, ks, n), Filter::Linear)
                }
                "marschner_lobb" => (texgen::marschner_lobb_density(size(64, MAX_VOLUME, report)?), Filter::Linear),
                "marschner_lobb_gradient" => {
                    (texgen::marschner_lobb_gradient(size(64, MAX_VOLUME, report)?), Filter::Linear)
                }
                "transfer" => (texgen::transfer(size(64, MAX_TEXTURE, report)?, tf.iso.unwrap_or(0.5)), Filter::Linear),
                "packed_depth" => {
                    let n = size(1024, MAX_TEXTURE, report)?;
                    if !sampler_keys_absent(tf, name, report) {
                        return None;
                    }
                    // Each frame makes its own (on the device, or the
                    // reference's): nothing to make here.
                    let far = Texture::new_2d(1, 1, vec![texgen::pack_depth(1.0)]).ok()?;
                    return Some(SceneTexture {
                        name: name.to_string(),
                        texture: Arc::new(far),
                        sampler: Sampler::new(Filter::Nearest, Wrap::ClampToEdge),
                        packed_depth: Some(n),
                    });
                }
                other => {
                    report.diagnostics.push(
                        SceneDiagnostic::error("scene-value", span(g), format!("no texture generator `{other}`")).note(
                            "generators: noise, permutation, star, checker, anisotropic, marschner_lobb, \
                             marschner_lobb_gradient, transfer, packed_depth",
                        ),
                    );
                    return None;
                }
            };
            t
        }
    };
    let filter = match tf.filter.as_ref().map(|f| (f.get_ref().as_str(), span(f))) {
        None => default_filter,
        Some(("linear", _)) => Filter::Linear,
        Some(("nearest", _)) => Filter::Nearest,
        Some((other, at)) => {
            report.error("scene-value", at, format!("filter is `linear` or `nearest`, not `{other}`"));
            return None;
        }
    };
    let wrap = match tf.wrap.as_ref().map(|f| (f.get_ref().as_str(), span(f))) {
        None | Some(("repeat", _)) => Wrap::Repeat,
        Some(("clamp", _)) => Wrap::ClampToEdge,
        Some(("mirror", _)) => Wrap::MirroredRepeat,
        Some((other, at)) => {
            report.error("scene-value", at, format!("wrap is `repeat`, `clamp` or `mirror`, not `{other}`"));
            return None;
        }
    };
    Some(SceneTexture {
        name: name.to_string(),
        texture: Arc::new(texture),
        sampler: Sampler::new(filter, wrap),
        packed_depth: None,
    })
}

/// A packed depth is read texel for pixel: point-sampled and clamped.
pub(super) fn sampler_keys_absent(tf: &schema::TextureFile, name: &str, report: &mut Report) -> bool {
    for s in [&tf.filter, &tf.wrap].into_iter().flatten() {
        report.error("scene-schema", span(s), format!("`{name}` is a packed depth: it is point-sampled and clamped"));
    }
    tf.filter.is_none() && tf.wrap.is_none()
}
