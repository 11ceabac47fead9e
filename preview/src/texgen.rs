//! Textures a scene can ask for by name: the chapter's tables and volumes
//! computed from their definitions, simple patterns, and PNG files. Texel
//! row 0 is `t = 0` (the bottom of an image, as OpenGL uploads it).

use rtsl_compiler::ir::numerics::Texture;

use crate::rng::Rng;

fn image2d(size: u32, f: impl Fn(f64, f64) -> [f32; 4]) -> Texture {
    let n = size.max(1);
    let texels = (0..n * n).map(|i| f(((i % n) as f64 + 0.5) / n as f64, ((i / n) as f64 + 0.5) / n as f64)).collect();
    Texture { width: n, height: n, depth: 1, dims: rtsl_compiler::ir::builtin::TexDim::D2, texels }
}

fn volume(size: u32, f: impl Fn([f64; 3]) -> [f32; 4]) -> Texture {
    let n = size.max(2);
    let at = |i: u32| (i as f64 + 0.5) / n as f64 * 2.0 - 1.0;
    let texels = (0..n * n * n).map(|i| f([at(i % n), at(i / n % n), at(i / (n * n))])).collect();
    Texture { width: n, height: n, depth: n, dims: rtsl_compiler::ir::builtin::TexDim::D3, texels }
}

/// Independent uniform random values in every channel (the flame's
/// `noisetex`, 64 × 64 in the chapter).
pub fn noise(size: u32, seed: u64) -> Texture {
    let mut rng = Rng::new(seed);
    let n = size.max(1);
    let texels = (0..n * n).map(|_| [rng.unit(), rng.unit(), rng.unit(), rng.unit()]).collect();
    Texture { width: n, height: n, depth: 1, dims: rtsl_compiler::ir::builtin::TexDim::D2, texels }
}

/// A permutation table: column `x` holds `π_c(x) / size` in channel `c`,
/// three independent permutations of `0..size`, the same in every row (the
/// flame reads row 0 for its time-varying offsets).
pub fn permutation(size: u32, seed: u64) -> Texture {
    let n = size.max(1);
    let mut rng = Rng::new(seed);
    let mut perm = || {
        let mut p: Vec<u32> = (0..n).collect();
        for i in (1..n as usize).rev() {
            let j = ((rng.unit() as f64 * (i + 1) as f64) as usize).min(i);
            p.swap(i, j);
        }
        p
    };
    let (r, g, b) = (perm(), perm(), perm());
    let texels = (0..n * n)
        .map(|i| {
            let x = (i % n) as usize;
            [r[x] as f32 / n as f32, g[x] as f32 / n as f32, b[x] as f32 / n as f32, 1.0]
        })
        .collect();
    Texture { width: n, height: n, depth: 1, dims: rtsl_compiler::ir::builtin::TexDim::D2, texels }
}

/// A five-pointed gold star on blue.
pub fn star(size: u32) -> Texture {
    let points: Vec<(f64, f64)> = (0..10)
        .map(|k| {
            let r = if k % 2 == 0 { 0.45 } else { 0.18 };
            let a = std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI / 5.0;
            (0.5 + r * a.cos(), 0.5 + r * a.sin())
        })
        .collect();
    image2d(size, |x, y| {
        // Even-odd rule over the star's ten edges.
        let mut inside = false;
        for k in 0..10 {
            let (a, b) = (points[k], points[(k + 1) % 10]);
            if (a.1 > y) != (b.1 > y) && x < a.0 + (y - a.1) / (b.1 - a.1) * (b.0 - a.0) {
                inside = !inside;
            }
        }
        if inside {
            [1.0, 0.82, 0.25, 1.0]
        } else {
            [0.2, 0.3, 0.75, 1.0]
        }
    })
}

/// `checks` × `checks` squares of two colours.
pub fn checker(size: u32, checks: u32, a: [f32; 4], b: [f32; 4]) -> Texture {
    let k = checks.max(1) as f64;
    image2d(size, |x, y| if ((x * k).floor() + (y * k).floor()) as i64 % 2 == 0 { a } else { b })
}

/// The Heidrich–Banks table (Heidrich and Seidel 1999): indexed by
/// `s = (B·E + 1) / 2` and `t = (B·L + 1) / 2`, with `B` the fibre
/// direction. With `a = B·L`, `b = B·E`, the diffuse term is the light's
/// angle to the fibre's best normal, `√(1 − a²)`, and the specular one
/// `(√(1 − a²) √(1 − b²) − a b)^n` (its reflected direction's cosine with
/// the eye). The shader multiplies by `max(N·L, 0)` itself.
pub fn anisotropic(size: u32, kd: f64, ks: f64, exponent: f64) -> Texture {
    image2d(size, |s, t| {
        let (b, a) = (2.0 * s - 1.0, 2.0 * t - 1.0);
        let diffuse = (1.0 - a * a).max(0.0).sqrt();
        let cos_r = (diffuse * (1.0 - b * b).max(0.0).sqrt() - a * b).max(0.0);
        let v = (kd * diffuse + ks * cos_r.powf(exponent)) as f32;
        [v, v, v, 1.0]
    })
}

/// The Marschner–Lobb test signal (1994) over [-1, 1]³: `f_M` = 6, `α` = 1/4.
pub fn marschner_lobb(p: [f64; 3]) -> f64 {
    use std::f64::consts::PI;
    let (fm, alpha) = (6.0, 0.25);
    let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
    let rho = (2.0 * PI * fm * (PI * r / 2.0).cos()).cos();
    (1.0 - (PI * p[2] / 2.0).sin() + alpha * (1.0 + rho)) / (2.0 * (1.0 + alpha))
}

fn ml_gradient(p: [f64; 3], h: f64) -> [f64; 3] {
    let d = |k: usize| {
        let (mut a, mut b) = (p, p);
        a[k] += h;
        b[k] -= h;
        (marschner_lobb(a) - marschner_lobb(b)) / (2.0 * h)
    };
    [d(0), d(1), d(2)]
}

/// The largest gradient magnitude of the signal (|∇f| ≤ this everywhere):
/// what the magnitude channel is divided by.
const ML_GRADIENT_MAX: f64 = 6.0;

/// Density in red, gradient magnitude (scaled into [0, 1]) in alpha: the
/// volume shader's `density_plus_gradientmag`.
pub fn marschner_lobb_density(size: u32) -> Texture {
    let h = 1.0 / size.max(2) as f64;
    volume(size, |p| {
        let g = ml_gradient(p, h);
        let mag = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt() / ML_GRADIENT_MAX;
        [marschner_lobb(p) as f32, 0.0, 0.0, mag.min(1.0) as f32]
    })
}

/// The unit gradient (signed, object space) in rgb: the volume shader's
/// `gradient`.
pub fn marschner_lobb_gradient(size: u32) -> Texture {
    let h = 1.0 / size.max(2) as f64;
    volume(size, |p| {
        let g = ml_gradient(p, h);
        let l = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        let n = if l > 0.0 { g.map(|c| (c / l) as f32) } else { [0.0; 3] };
        [n[0], n[1], n[2], 1.0]
    })
}

/// A 2D transfer function indexed by (gradient magnitude, density): an
/// amber-to-white ramp over density, opaque where the density crosses
/// `iso` and where the gradient is strong (the surfaces of the signal).
pub fn transfer(size: u32, iso: f64) -> Texture {
    image2d(size, |gradient, density| {
        let w = ((density - iso).abs() / 0.08).min(1.0);
        let alpha = (1.0 - w * w) * (0.25 + 0.75 * gradient.min(1.0));
        let c = [0.9, 0.55 + 0.4 * density, 0.25 + 0.6 * density];
        [c[0] as f32, c[1] as f32, c[2] as f32, (alpha.max(0.0) * 0.05) as f32]
    })
}

/// Decoded PNG pixels as texels: 8- or 16-bit, grey, grey-alpha, RGB or
/// RGBA (palettes expanded), rows flipped so that row 0 is `t = 0`. With
/// `layers > 1` the image is that many slices stacked top to bottom, the
/// first slice being `r = 0`: a 3D texture.
pub fn png(bytes: &[u8], layers: u32) -> Result<Texture, String> {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let size = reader.output_buffer_size().ok_or("the image is too large")?;
    if size > 256 << 20 {
        return Err(format!("the image needs {} MiB decoded; the limit is 256", size >> 20));
    }
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let channels = info.color_type.samples();
    let wide = info.bit_depth == png::BitDepth::Sixteen;
    let (w, h) = (info.width, info.height);
    let sample = |i: usize| -> f32 {
        if wide {
            u16::from_be_bytes([buf[2 * i], buf[2 * i + 1]]) as f32 / 65535.0
        } else {
            buf[i] as f32 / 255.0
        }
    };
    let layers = layers.max(1);
    if h % layers != 0 {
        return Err(format!("{h} rows do not split into {layers} equal slices"));
    }
    let slice = h / layers;
    let mut texels = Vec::with_capacity((w * h) as usize);
    for layer in 0..layers {
        for y in 0..slice {
            let row = layer * slice + (slice - 1 - y);
            for x in 0..w {
                let at = ((row * w + x) as usize) * channels;
                let c: Vec<f32> = (0..channels).map(|k| sample(at + k)).collect();
                texels.push(match channels {
                    1 => [c[0], c[0], c[0], 1.0],
                    2 => [c[0], c[0], c[0], c[1]],
                    3 => [c[0], c[1], c[2], 1.0],
                    _ => [c[0], c[1], c[2], c[3]],
                });
            }
        }
    }
    let t = if layers > 1 { Texture::new_3d(w, slice, layers, texels) } else { Texture::new_2d(w, h, texels) };
    t.map_err(|e| e.to_string())
}

/// The chapter's depth packing: `d = r + g/256 + b/256²`, each channel a
/// multiple of 1/256 as an 8-bit channel of the era held it (the last
/// rounded to nearest, ties to even as WGSL's `round`).
pub fn pack_depth(d: f32) -> [f32; 4] {
    let d = (d as f64).clamp(0.0, 1.0);
    let r = (d * 256.0).floor().min(255.0);
    let rest = d * 256.0 - r;
    let g = (rest * 256.0).floor().min(255.0);
    let b = ((rest * 256.0 - g) * 256.0).round_ties_even().min(255.0);
    [(r / 256.0) as f32, (g / 256.0) as f32, (b / 256.0) as f32, 1.0]
}

/// A packed-depth texture of side `n` from a depth buffer (row 0 at the
/// top): texel `(x, y)` is pixel `(x, y)` counted from the lower left, as
/// `xyz_screen()` counts; texels beyond the picture hold the far plane. What
/// `packing.rs` computes on the device, for the CPU reference.
pub fn pack_depth_texture(depth: &[f32], size: [u32; 2], n: u32) -> Texture {
    let mut texels = vec![pack_depth(1.0); (n * n) as usize];
    for y in 0..n.min(size[1]) {
        let row = ((size[1] - 1 - y) * size[0]) as usize;
        for x in 0..n.min(size[0]) {
            texels[(y * n + x) as usize] = pack_depth(depth[row + x as usize]);
        }
    }
    Texture { width: n, height: n, depth: 1, dims: rtsl_compiler::ir::builtin::TexDim::D2, texels }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packed_depth_unpacks_as_the_flame_reads_it() {
        for d in [0.0f32, 0.25, 0.5, 0.731_234_5, 0.999_9, 1.0] {
            let t = pack_depth(d);
            let back = t[0] as f64 + t[1] as f64 / 256.0 + t[2] as f64 / (256.0 * 256.0);
            assert!((back - d as f64).abs() <= 0.5 / (256.0 * 256.0 * 256.0) + 1e-9 || d == 1.0, "{d} -> {back}");
        }
    }

    #[test]
    fn the_packed_depth_texture_counts_rows_from_the_bottom() {
        // 2×2 picture, row 0 (top) at depth 0.25, row 1 at 0.75.
        let t = pack_depth_texture(&[0.25, 0.25, 0.75, 0.75], [2, 2], 4);
        let unpack = |x: usize, y: usize| {
            let c = t.texels[y * 4 + x];
            c[0] as f64 + c[1] as f64 / 256.0 + c[2] as f64 / 65536.0
        };
        assert_eq!((unpack(0, 0), unpack(1, 1)), (0.75, 0.25));
        // The far plane, beyond the picture: the largest packed value.
        assert!(unpack(3, 3) > 1.0 - 1e-7 && unpack(2, 0) == unpack(3, 3));
    }

    #[test]
    fn permutations_hold_every_index_once() {
        let t = permutation(64, 3);
        for c in 0..3 {
            let mut seen: Vec<u32> = (0..64).map(|x| (t.texels[x][c] * 64.0) as u32).collect();
            seen.sort();
            assert_eq!(seen, (0..64).collect::<Vec<_>>());
        }
    }

    #[test]
    fn the_anisotropic_table_peaks_at_mirror_directions() {
        let t = anisotropic(65, 0.5, 0.5, 32.0);
        // B·L = a, B·E = -a: the eye on the mirror cone; B·E = a is off it.
        let at = |s: usize, u: usize| t.texels[u * 65 + s][0];
        assert!(at(16, 48) > at(48, 48) + 0.2, "{} {}", at(16, 48), at(48, 48));
        assert!(marschner_lobb([0.0, 0.0, -1.0]) > marschner_lobb([0.0, 0.0, 1.0]));
    }

    #[test]
    fn png_rows_are_flipped_and_slices_stacked() {
        let mut bytes = Vec::new();
        {
            let mut e = png::Encoder::new(&mut bytes, 1, 2);
            e.set_color(png::ColorType::Grayscale);
            let mut w = e.write_header().unwrap();
            w.write_image_data(&[255, 0]).unwrap();
        }
        let t = png(&bytes, 1).unwrap();
        assert_eq!((t.texels[0][0], t.texels[1][0]), (0.0, 1.0));
        let v = png(&bytes, 2).unwrap();
        assert_eq!((v.depth, v.texels[0][0], v.texels[1][0]), (2, 1.0, 0.0));
        assert!(png(&bytes, 3).is_err());
        assert!(png(b"not a png", 1).is_err());
    }
}
