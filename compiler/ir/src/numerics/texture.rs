//! Texture sampling, specified to match what wgpu (Vulkan, Metal, D3D12)
//! does for a single-level texture.
//!
//! # Rules
//!
//! Coordinates are normalized: texel `i` of a texture `size` texels wide
//! covers `[i, i + 1) / size` and its centre is at `(i + 0.5) / size`. With
//! `u = coord * size` (the unnormalized coordinate, computed in `f64`):
//!
//! * **Nearest**: the texel `i = floor(u)`, then wrapped.
//! * **Linear**: `i0 = floor(u - 0.5)`, `i1 = i0 + 1`, `α = (u - 0.5) - i0`;
//!   both indices are wrapped and the result is `(1 - α) T[i0] + α T[i1]`,
//!   separably in each dimension (bilinear in 2D, trilinear in 3D). Weights
//!   are exact `f64` (hardware quantizes α to its sub-texel precision, at
//!   least 4 and commonly 8 bits: a source of differences within 1/256 of a
//!   texel step). A tap whose weight is exactly 0 is skipped, so sampling at
//!   a texel centre returns exactly that texel even beside ∞ or NaN texels.
//! * **Wrap** modes act on integer texel indices (the Vulkan formulas):
//!   `Repeat`: `i mod size`; `ClampToEdge`: `clamp(i, 0, size - 1)`;
//!   `MirroredRepeat`: `(size - 1) - mirror((i mod 2 size) - size)` with
//!   `mirror(a) = a if a >= 0 else -(1 + a)`.
//! * A NaN coordinate counts as 0 and an infinite one as ±10^12 texels: GPUs
//!   disagree here, and the rule only has to be total.
//! * There are no mipmaps: one level, the same filter for magnification and
//!   minification, LOD ignored. Texels are RGBA `f32`; the filtered result
//!   is computed in `f64`. (`eval::call` rounds it to the precision.)
//!
//! **Layout**: `texels[(layer * height + y) * width + x]`, `x` along `s`,
//! `y` along `t` (row 0 at `t = 0`), `layer` along `r` for 3D textures or the
//! face for cube maps.
//!
//! **Cube maps** (six square faces in the Vulkan/wgpu layer order +X, -X,
//! +Y, -Y, +Z, -Z) select a face by the major axis of the direction and map
//! it with the standard table (`sc`, `tc`, `ma` below), `s = (sc / |ma| + 1)
//! / 2`, `t = (tc / |ma| + 1) / 2`. Ties between equal magnitudes are
//! implementation-dependent in the specifications; we prefer z, then y, then
//! x (the order of AMD's cube instruction). Vulkan has only seamless cube
//! maps, so the sampler's wrap modes are ignored: a linear tap outside the
//! face is taken from the adjacent face (the texel whose centre is nearest
//! the projection of the outside texel's centre), and a tap outside in both
//! directions (a cube corner) is the average of the three texels that meet
//! at that corner. Nearest sampling clamps to the face.

use crate::builtin::TexDim;

use super::EvalError;

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub enum Filter {
    /// wgpu's default.
    #[default]
    Nearest,
    Linear,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    Repeat,
    /// wgpu's default.
    #[default]
    ClampToEdge,
    MirroredRepeat,
}

/// Sampler state (set by the scene, not the shader). `Default` is wgpu's
/// default sampler: nearest, clamp to edge.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct Sampler {
    pub filter: Filter,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    pub wrap_r: Wrap,
}

impl Sampler {
    /// One wrap mode for all three coordinates.
    pub fn new(filter: Filter, wrap: Wrap) -> Sampler {
        Sampler { filter, wrap_s: wrap, wrap_t: wrap, wrap_r: wrap }
    }
}

/// A single-level RGBA texture. For `D2`, `depth` is 1; for `Cube`,
/// `width == height` and `depth` is 6 (the faces).
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    pub width: u32,
    pub height: u32,
    pub depth: u32,
    pub dims: TexDim,
    pub texels: Vec<[f32; 4]>,
}

impl Texture {
    pub fn new_2d(width: u32, height: u32, texels: Vec<[f32; 4]>) -> Result<Texture, EvalError> {
        let t = Texture { width, height, depth: 1, dims: TexDim::D2, texels };
        t.validate().map(|_| t)
    }

    pub fn new_3d(width: u32, height: u32, depth: u32, texels: Vec<[f32; 4]>) -> Result<Texture, EvalError> {
        let t = Texture { width, height, depth, dims: TexDim::D3, texels };
        t.validate().map(|_| t)
    }

    /// Six `size × size` faces, +X, -X, +Y, -Y, +Z, -Z.
    pub fn new_cube(size: u32, texels: Vec<[f32; 4]>) -> Result<Texture, EvalError> {
        let t = Texture { width: size, height: size, depth: 6, dims: TexDim::Cube, texels };
        t.validate().map(|_| t)
    }

    /// Checks the invariants (the fields are public, so sampling checks too).
    pub fn validate(&self) -> Result<(), EvalError> {
        let bad = |why: String| Err(EvalError::InvalidTexture(why));
        if self.width == 0 || self.height == 0 || self.depth == 0 {
            return bad(format!("size {}×{}×{} has a zero side", self.width, self.height, self.depth));
        }
        match self.dims {
            TexDim::D2 if self.depth != 1 => return bad(format!("a 2D texture has depth {}", self.depth)),
            TexDim::Cube if self.depth != 6 || self.width != self.height => {
                return bad(format!(
                    "a cube map needs 6 square faces, not {}×{}×{}",
                    self.width, self.height, self.depth
                ))
            }
            _ => {}
        }
        let want = (self.width as u128) * (self.height as u128) * (self.depth as u128);
        if self.texels.len() as u128 != want {
            return bad(format!(
                "{} texels for a {}×{}×{} texture",
                self.texels.len(),
                self.width,
                self.height,
                self.depth
            ));
        }
        Ok(())
    }

    /// The texel at integer coordinates, `None` out of range.
    pub fn texel(&self, x: i64, y: i64, layer: i64) -> Option<[f32; 4]> {
        let (w, h, d) = (self.width as i64, self.height as i64, self.depth as i64);
        if !(0..w).contains(&x) || !(0..h).contains(&y) || !(0..d).contains(&layer) {
            return None;
        }
        let at = (layer as i128 * h as i128 + y as i128) * w as i128 + x as i128;
        usize::try_from(at).ok().and_then(|i| self.texels.get(i)).copied()
    }

    fn fetch(&self, x: i64, y: i64, layer: i64) -> [f64; 4] {
        self.texel(x, y, layer).map(|t| t.map(|c| c as f64)).unwrap_or([0.0; 4])
    }
}

/// Where texture units come from: unit `i` of a `texref` with value `i`.
pub trait TextureSource {
    fn unit(&self, unit: u32) -> Option<(&Texture, &Sampler)>;
}

/// No textures bound: every lookup is [`EvalError::MissingTexture`].
#[derive(Copy, Clone, Debug, Default)]
pub struct NoTextures;

impl TextureSource for NoTextures {
    fn unit(&self, _unit: u32) -> Option<(&Texture, &Sampler)> {
        None
    }
}

/// Unit `i` is element `i`.
impl TextureSource for [(Texture, Sampler)] {
    fn unit(&self, unit: u32) -> Option<(&Texture, &Sampler)> {
        self.get(unit as usize).map(|(t, s)| (t, s))
    }
}

impl TextureSource for Vec<(Texture, Sampler)> {
    fn unit(&self, unit: u32) -> Option<(&Texture, &Sampler)> {
        self.as_slice().unit(unit)
    }
}

/// Wraps an integer texel index into `0..size` (`size >= 1`).
pub fn wrap(mode: Wrap, i: i64, size: u32) -> i64 {
    let n = (size as i64).max(1);
    match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let a = i.rem_euclid(2 * n) - n;
            let mirror = if a >= 0 { a } else { -(1 + a) };
            (n - 1) - mirror
        }
    }
}

/// Unnormalized coordinate: NaN → 0, clamped to ±10^12 texels.
fn unnormalize(coord: f64, size: u32) -> f64 {
    let u = coord * size as f64;
    if u.is_nan() {
        0.0
    } else {
        u.clamp(-1e12, 1e12)
    }
}

/// Texel indices (already wrapped) and weights along one axis.
fn taps(filter: Filter, wrap_mode: Wrap, coord: f64, size: u32) -> ([(i64, f64); 2], usize) {
    let u = unnormalize(coord, size);
    match filter {
        Filter::Nearest => ([(wrap(wrap_mode, u.floor() as i64, size), 1.0), (0, 0.0)], 1),
        Filter::Linear => {
            let v = u - 0.5;
            let i0 = v.floor();
            let a = v - i0;
            let i0 = i0 as i64;
            ([(wrap(wrap_mode, i0, size), 1.0 - a), (wrap(wrap_mode, i0 + 1, size), a)], 2)
        }
    }
}

fn add_scaled(acc: &mut [f64; 4], w: f64, t: [f64; 4]) {
    if w != 0.0 {
        for (a, c) in acc.iter_mut().zip(t) {
            *a += w * c;
        }
    }
}

fn check_dim(tex: &Texture, want: TexDim) -> Result<(), EvalError> {
    tex.validate()?;
    if tex.dims != want {
        return Err(EvalError::TextureDim { unit: None, want, have: tex.dims });
    }
    Ok(())
}

/// 2D lookup at normalized `(s, t)`.
pub fn sample2d(tex: &Texture, sampler: &Sampler, s: f64, t: f64) -> Result<[f64; 4], EvalError> {
    check_dim(tex, TexDim::D2)?;
    let (xs, nx) = taps(sampler.filter, sampler.wrap_s, s, tex.width);
    let (ys, ny) = taps(sampler.filter, sampler.wrap_t, t, tex.height);
    let mut acc = [0.0; 4];
    for &(y, wy) in &ys[..ny] {
        for &(x, wx) in &xs[..nx] {
            if wx * wy != 0.0 {
                add_scaled(&mut acc, wx * wy, tex.fetch(x, y, 0));
            }
        }
    }
    Ok(acc)
}

/// 3D lookup at normalized `(s, t, r)` (trilinear with `Linear`).
pub fn sample3d(tex: &Texture, sampler: &Sampler, s: f64, t: f64, r: f64) -> Result<[f64; 4], EvalError> {
    check_dim(tex, TexDim::D3)?;
    let (xs, nx) = taps(sampler.filter, sampler.wrap_s, s, tex.width);
    let (ys, ny) = taps(sampler.filter, sampler.wrap_t, t, tex.height);
    let (zs, nz) = taps(sampler.filter, sampler.wrap_r, r, tex.depth);
    let mut acc = [0.0; 4];
    for &(z, wz) in &zs[..nz] {
        for &(y, wy) in &ys[..ny] {
            for &(x, wx) in &xs[..nx] {
                let w = wx * wy * wz;
                if w != 0.0 {
                    add_scaled(&mut acc, w, tex.fetch(x, y, z));
                }
            }
        }
    }
    Ok(acc)
}

/// The projective divide of a float4 coordinate: `(s/q, t/q, r/q)`, in `f64`
/// (q = 0 gives ±∞ or NaN coordinates, sampled by the NaN/∞ rule above).
pub fn projective(s: f64, t: f64, r: f64, q: f64) -> (f64, f64, f64) {
    (s / q, t / q, r / q)
}

/// The cube face (0..6 = +X, -X, +Y, -Y, +Z, -Z) and face coordinates
/// `(s, t)` in [0, 1] for direction `(x, y, z)`: the major axis, ties to z
/// then y; then the standard table
///
/// | face | sc | tc | ma |
/// |---|---|---|---|
/// | +X | -z | -y | x |
/// | -X | +z | -y | x |
/// | +Y | +x | +z | y |
/// | -Y | +x | -z | y |
/// | +Z | +x | -y | z |
/// | -Z | -x | -y | z |
///
/// with `s = (sc / |ma| + 1) / 2`, `t = (tc / |ma| + 1) / 2`. A negative
/// zero counts as positive. A zero direction gives NaN `s`, `t` (sampled as 0).
pub fn cube_face(x: f64, y: f64, z: f64) -> (usize, f64, f64) {
    let (ax, ay, az) = (x.abs(), y.abs(), z.abs());
    let (face, sc, tc, ma) = if az >= ax && az >= ay {
        if z < 0.0 {
            (5, -x, -y, az)
        } else {
            (4, x, -y, az)
        }
    } else if ay >= ax {
        if y < 0.0 {
            (3, x, -z, ay)
        } else {
            (2, x, z, ay)
        }
    } else if x < 0.0 {
        (1, z, -y, ax)
    } else {
        (0, -z, -y, ax)
    };
    (face, 0.5 * (sc / ma + 1.0), 0.5 * (tc / ma + 1.0))
}

/// The direction through face coordinates `(sc, tc)` in [-1, 1] (beyond for
/// points outside the face) of `face`: the inverse of the table above.
fn face_direction(face: usize, sc: f64, tc: f64) -> [f64; 3] {
    match face {
        0 => [1.0, -tc, -sc],
        1 => [-1.0, -tc, sc],
        2 => [sc, 1.0, tc],
        3 => [sc, -1.0, -tc],
        4 => [sc, -tc, 1.0],
        _ => [-sc, -tc, -1.0],
    }
}

/// The texel of the cube for integer coordinates `(i, j)` on `face`, which
/// may lie one texel outside the face: seamless edge handling.
fn cube_texel(tex: &Texture, face: usize, i: i64, j: i64) -> [f64; 4] {
    let n = tex.width as i64;
    let inside = |k: i64| (0..n).contains(&k);
    match (inside(i), inside(j)) {
        (true, true) => tex.fetch(i, j, face as i64),
        (false, true) | (true, false) => {
            let nf = n as f64;
            let sc = 2.0 * (i as f64 + 0.5) / nf - 1.0;
            let tc = 2.0 * (j as f64 + 0.5) / nf - 1.0;
            let [x, y, z] = face_direction(face, sc, tc);
            let (f2, s2, t2) = cube_face(x, y, z);
            let i2 = ((s2 * nf).floor() as i64).clamp(0, n - 1);
            let j2 = ((t2 * nf).floor() as i64).clamp(0, n - 1);
            tex.fetch(i2, j2, f2 as i64)
        }
        (false, false) => {
            let (ci, cj) = (i.clamp(0, n - 1), j.clamp(0, n - 1));
            let a = tex.fetch(ci, cj, face as i64);
            let b = cube_texel(tex, face, i, cj);
            let c = cube_texel(tex, face, ci, j);
            [0, 1, 2, 3].map(|k| (a[k] + b[k] + c[k]) / 3.0)
        }
    }
}

/// Cube-map lookup in direction `(x, y, z)`.
pub fn sample_cube(tex: &Texture, sampler: &Sampler, x: f64, y: f64, z: f64) -> Result<[f64; 4], EvalError> {
    check_dim(tex, TexDim::Cube)?;
    let (face, s, t) = cube_face(x, y, z);
    let n = tex.width;
    let last = n as i64 - 1;
    match sampler.filter {
        Filter::Nearest => {
            let i = (unnormalize(s, n).floor() as i64).clamp(0, last);
            let j = (unnormalize(t, n).floor() as i64).clamp(0, last);
            Ok(tex.fetch(i, j, face as i64))
        }
        Filter::Linear => {
            let axis = |c: f64| {
                let v = unnormalize(c, n) - 0.5;
                let i0 = v.floor();
                // Directions give face coordinates in [0, 1]; keep the taps
                // within one texel of the face whatever the input.
                ((i0 as i64).clamp(-1, last), v - i0)
            };
            let (i0, a) = axis(s);
            let (j0, b) = axis(t);
            let mut acc = [0.0; 4];
            for (dj, wy) in [(0, 1.0 - b), (1, b)] {
                for (di, wx) in [(0, 1.0 - a), (1, a)] {
                    let w = wx * wy;
                    if w != 0.0 {
                        add_scaled(&mut acc, w, cube_texel(tex, face, i0 + di, j0 + dj));
                    }
                }
            }
            Ok(acc)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(v: f32) -> [f32; 4] {
        [v, v, v, 1.0]
    }

    /// 4×2 texture; texel (x, y) has red = x + 10 y, green = y.
    fn tex4x2() -> Texture {
        let mut t = Vec::new();
        for y in 0..2 {
            for x in 0..4 {
                t.push([(x + 10 * y) as f32, y as f32, 0.0, 1.0]);
            }
        }
        Texture::new_2d(4, 2, t).unwrap()
    }

    fn red(r: Result<[f64; 4], EvalError>) -> f64 {
        r.unwrap()[0]
    }

    #[test]
    fn construction_is_validated() {
        assert!(Texture::new_2d(2, 2, vec![grey(0.0); 3]).is_err());
        assert!(Texture::new_2d(0, 2, vec![]).is_err());
        assert!(Texture::new_3d(2, 2, 2, vec![grey(0.0); 8]).is_ok());
        assert!(Texture::new_cube(2, vec![grey(0.0); 24]).is_ok());
        assert!(Texture::new_cube(2, vec![grey(0.0); 23]).is_err());
        let mut t = tex4x2();
        t.texels.pop(); // public fields: sampling re-checks
        assert!(matches!(sample2d(&t, &Sampler::default(), 0.5, 0.5), Err(EvalError::InvalidTexture(_))));
        let bad = Texture { width: 2, height: 3, depth: 6, dims: TexDim::Cube, texels: vec![grey(0.0); 36] };
        assert!(bad.validate().is_err());
        let huge = Texture { width: u32::MAX, height: u32::MAX, depth: u32::MAX, dims: TexDim::D3, texels: vec![] };
        assert!(huge.validate().is_err());
        assert_eq!(huge.texel(5, 5, 5), None);
        assert!(sample3d(&huge, &Sampler::default(), 0.5, 0.5, 0.5).is_err());
        let deep2d = Texture { width: 1, height: 1, depth: 2, dims: TexDim::D2, texels: vec![grey(0.0); 2] };
        assert!(deep2d.validate().is_err());
    }

    #[test]
    fn wrap_formulas() {
        let got: Vec<i64> = (-5..9).map(|i| wrap(Wrap::Repeat, i, 4)).collect();
        assert_eq!(got, [3, 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3, 0]);
        let got: Vec<i64> = (-5..9).map(|i| wrap(Wrap::ClampToEdge, i, 4)).collect();
        assert_eq!(got, [0, 0, 0, 0, 0, 0, 1, 2, 3, 3, 3, 3, 3, 3]);
        let got: Vec<i64> = (-5..9).map(|i| wrap(Wrap::MirroredRepeat, i, 4)).collect();
        assert_eq!(got, [3, 3, 2, 1, 0, 0, 1, 2, 3, 3, 2, 1, 0, 0]);
        assert_eq!(wrap(Wrap::MirroredRepeat, 1, 1), 0);
        assert_eq!(wrap(Wrap::Repeat, i64::MIN, 3), i64::MIN.rem_euclid(3));
    }

    #[test]
    fn nearest_hits_texel_centres_and_cells() {
        let t = tex4x2();
        let s = Sampler::new(Filter::Nearest, Wrap::Repeat);
        for x in 0..4 {
            for y in 0..2 {
                let (sc, tc) = ((x as f64 + 0.5) / 4.0, (y as f64 + 0.5) / 2.0);
                assert_eq!(red(sample2d(&t, &s, sc, tc)), (x + 10 * y) as f64);
            }
        }
        // Cell boundaries belong to the texel on their right: floor(u).
        assert_eq!(red(sample2d(&t, &s, 0.25, 0.0)), 1.0);
        assert_eq!(red(sample2d(&t, &s, 0.2499, 0.0)), 0.0);
        // s = 1 is texel 4, which wraps.
        assert_eq!(red(sample2d(&t, &s, 1.0, 0.25)), 0.0);
        let c = Sampler::new(Filter::Nearest, Wrap::ClampToEdge);
        assert_eq!(red(sample2d(&t, &c, 1.0, 0.25)), 3.0);
        assert_eq!(red(sample2d(&t, &c, -3.0, 7.0)), 10.0);
        let m = Sampler::new(Filter::Nearest, Wrap::MirroredRepeat);
        assert_eq!(red(sample2d(&t, &m, 1.1, 0.25)), 3.0); // u = 4.4 → texel 4 → 3
        assert_eq!(red(sample2d(&t, &m, -0.1, 0.25)), 0.0); // u = -0.4 → texel -1 → 0
        assert_eq!(red(sample2d(&t, &m, -0.3, 0.25)), 1.0); // u = -1.2 → texel -2 → 1
    }

    #[test]
    fn bilinear_midpoints_and_edges() {
        let t = tex4x2();
        let lin = |w| Sampler::new(Filter::Linear, w);
        let r = Sampler::new(Filter::Linear, Wrap::Repeat);
        // Centres are exact.
        assert_eq!(sample2d(&t, &r, 0.625, 0.75).unwrap(), [12.0, 1.0, 0.0, 1.0]);
        // Halfway between texel 1 and 2 in s, between rows in t.
        assert_eq!(sample2d(&t, &r, 0.5, 0.5).unwrap(), [6.5, 0.5, 0.0, 1.0]);
        // A quarter of the way from texel 0 to texel 1: u = 0.75.
        assert_eq!(red(sample2d(&t, &r, 0.1875, 0.25)), 0.25);
        // At s = 0 the taps are texels -1 and 0, half each.
        assert_eq!(red(sample2d(&t, &r, 0.0, 0.25)), 1.5); // (3 + 0) / 2
        assert_eq!(red(sample2d(&t, &lin(Wrap::ClampToEdge), 0.0, 0.25)), 0.0);
        assert_eq!(red(sample2d(&t, &lin(Wrap::MirroredRepeat), 0.0, 0.25)), 0.0);
        // At s = 1: texels 3 and 4.
        assert_eq!(red(sample2d(&t, &r, 1.0, 0.25)), 1.5);
        assert_eq!(red(sample2d(&t, &lin(Wrap::ClampToEdge), 1.0, 0.25)), 3.0);
        assert_eq!(red(sample2d(&t, &lin(Wrap::MirroredRepeat), 1.0, 0.25)), 3.0);
        // t = 0 with repeat blends row 1 (wrapped from -1) and row 0.
        assert_eq!(sample2d(&t, &r, 0.125, 0.0).unwrap()[1], 0.5);
        assert_eq!(sample2d(&t, &lin(Wrap::ClampToEdge), 0.125, 0.0).unwrap()[1], 0.0);
    }

    #[test]
    fn zero_weight_taps_are_skipped() {
        let t = Texture::new_2d(2, 1, vec![grey(1.0), [f32::INFINITY, f32::NAN, 0.0, 1.0]]).unwrap();
        let s = Sampler::new(Filter::Linear, Wrap::ClampToEdge);
        assert_eq!(sample2d(&t, &s, 0.25, 0.5).unwrap(), [1.0, 1.0, 1.0, 1.0]);
        assert_eq!(sample2d(&t, &s, 0.5, 0.5).unwrap()[0], f64::INFINITY);
    }

    #[test]
    fn odd_coordinates_are_total() {
        let t = tex4x2();
        for filter in [Filter::Nearest, Filter::Linear] {
            for w in [Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat] {
                let s = Sampler::new(filter, w);
                for c in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300, 5e-324] {
                    let v = sample2d(&t, &s, c, c).unwrap();
                    assert!(v.iter().all(|x| x.is_finite()), "{filter:?} {w:?} {c}");
                }
            }
        }
        // NaN counts as 0.
        let n = Sampler::new(Filter::Nearest, Wrap::Repeat);
        assert_eq!(red(sample2d(&t, &n, f64::NAN, f64::NAN)), 0.0);
    }

    #[test]
    fn dimension_is_checked() {
        let t = tex4x2();
        let s = Sampler::default();
        assert!(matches!(sample3d(&t, &s, 0.0, 0.0, 0.0), Err(EvalError::TextureDim { .. })));
        assert!(matches!(sample_cube(&t, &s, 1.0, 0.0, 0.0), Err(EvalError::TextureDim { .. })));
    }

    /// 2×2×2 texture, texel (x, y, z) = x + 2 y + 4 z.
    fn tex3() -> Texture {
        let texels = (0..8).map(|i| grey(i as f32)).collect();
        Texture::new_3d(2, 2, 2, texels).unwrap()
    }

    #[test]
    fn sample3d_nearest_and_trilinear() {
        let t = tex3();
        let n = Sampler::new(Filter::Nearest, Wrap::ClampToEdge);
        assert_eq!(red(sample3d(&t, &n, 0.75, 0.25, 0.75)), 5.0);
        assert_eq!(red(sample3d(&t, &n, 0.25, 0.75, 0.25)), 2.0);
        let l = Sampler::new(Filter::Linear, Wrap::ClampToEdge);
        // The centre of the cube averages all eight: 3.5.
        assert_eq!(red(sample3d(&t, &l, 0.5, 0.5, 0.5)), 3.5);
        // Centre of texel (1, 0, 1) exactly.
        assert_eq!(red(sample3d(&t, &l, 0.75, 0.25, 0.75)), 5.0);
        // Midway in r only, at the centre of column (0, 1).
        assert_eq!(red(sample3d(&t, &l, 0.25, 0.75, 0.5)), 4.0); // (2 + 6) / 2
                                                                 // Trilinear at u = 0.75 (α = 0.25) in every axis: 0.25 * (1 + 2 + 4) = 1.75.
        assert_eq!(red(sample3d(&t, &l, 0.375, 0.375, 0.375)), 1.75);
        // Repeat in r: r = 0 blends layer 1 (wrapped) and layer 0.
        let mut lr = l;
        lr.wrap_r = Wrap::Repeat;
        assert_eq!(red(sample3d(&t, &lr, 0.25, 0.25, 0.0)), 2.0); // (0 + 4) / 2
        assert_eq!(red(sample3d(&t, &l, 0.25, 0.25, 0.0)), 0.0);
    }

    #[test]
    fn projective_divide() {
        assert_eq!(projective(1.0, 2.0, 3.0, 2.0), (0.5, 1.0, 1.5));
        let (s, _, _) = projective(1.0, 0.0, 0.0, 0.0);
        assert_eq!(s, f64::INFINITY);
    }

    #[test]
    fn cube_face_selection() {
        let f = |x, y, z| cube_face(x, y, z);
        assert_eq!(f(1.0, 0.0, 0.0), (0, 0.5, 0.5));
        assert_eq!(f(-1.0, 0.0, 0.0), (1, 0.5, 0.5));
        assert_eq!(f(0.0, 1.0, 0.0), (2, 0.5, 0.5));
        assert_eq!(f(0.0, -1.0, 0.0), (3, 0.5, 0.5));
        assert_eq!(f(0.0, 0.0, 1.0), (4, 0.5, 0.5));
        assert_eq!(f(0.0, 0.0, -1.0), (5, 0.5, 0.5));
        // Orientation of each face's s and t.
        assert_eq!(f(1.0, -0.5, -0.5), (0, 0.75, 0.75)); // sc = -z, tc = -y
        assert_eq!(f(-1.0, -0.5, 0.5), (1, 0.75, 0.75)); // sc = z, tc = -y
        assert_eq!(f(0.5, 1.0, 0.5), (2, 0.75, 0.75)); // sc = x, tc = z
        assert_eq!(f(0.5, -1.0, -0.5), (3, 0.75, 0.75)); // sc = x, tc = -z
        assert_eq!(f(0.5, -0.5, 1.0), (4, 0.75, 0.75)); // sc = x, tc = -y
        assert_eq!(f(-0.5, -0.5, -1.0), (5, 0.75, 0.75)); // sc = -x, tc = -y
                                                          // Scale does not matter.
        assert_eq!(f(10.0, -5.0, -5.0), (0, 0.75, 0.75));
        // Ties: z over y over x.
        assert_eq!(f(1.0, 1.0, 1.0).0, 4);
        assert_eq!(f(1.0, -1.0, 0.0).0, 3);
        assert_eq!(f(-1.0, 0.0, -1.0).0, 5);
        assert_eq!(f(0.0, 0.0, -0.0).0, 4); // -0 counts as positive
        assert!(f(0.0, 0.0, 0.0).1.is_nan());
    }

    /// 2×2 faces; texel (i, j) of face f has red = 10 f + i + 2 j.
    fn cube2() -> Texture {
        let mut t = Vec::new();
        for f in 0..6 {
            for j in 0..2 {
                for i in 0..2 {
                    t.push(grey((10 * f + i + 2 * j) as f32));
                }
            }
        }
        Texture::new_cube(2, t).unwrap()
    }

    #[test]
    fn cube_nearest() {
        let t = cube2();
        let n = Sampler::default();
        assert_eq!(red(sample_cube(&t, &n, 1.0, -0.5, -0.5)), 3.0); // +X, s = t = 0.75 → (1, 1)
        assert_eq!(red(sample_cube(&t, &n, 1.0, 0.5, 0.5)), 0.0); // +X (0, 0)
        assert_eq!(red(sample_cube(&t, &n, 0.5, -0.5, 1.0)), 43.0); // +Z (1, 1)
        assert_eq!(red(sample_cube(&t, &n, 0.5, 0.5, -1.0)), 50.0); // -Z sc = -x: (0, 0)
        assert_eq!(red(sample_cube(&t, &n, 0.5, 1.0, -0.5)), 21.0); // +Y (1, 0)
        assert_eq!(red(sample_cube(&t, &n, -0.5, -1.0, -0.5)), 32.0); // -Y (0, 1)
        assert_eq!(red(sample_cube(&t, &n, -1.0, -0.5, -0.5)), 12.0); // -X sc = z: (0, 1)
                                                                      // Just inside the +X/-Z edge: still the last column of +X.
        assert_eq!(red(sample_cube(&t, &n, 1.0, -0.5, -1.0 + 1e-12)), 3.0);
        // Wrap modes are ignored.
        let r = Sampler::new(Filter::Nearest, Wrap::Repeat);
        assert_eq!(red(sample_cube(&t, &r, 1.0, -0.5, -0.5)), 3.0);
    }

    #[test]
    fn cube_linear_inside_a_face() {
        let t = cube2();
        let l = Sampler::new(Filter::Linear, Wrap::Repeat);
        // Face centre: the average of the four texels of +Z: 40 + 1.5.
        assert_eq!(red(sample_cube(&t, &l, 0.0, 0.0, 1.0)), 41.5);
        // Texel centre (1, 1) of +Z.
        assert_eq!(red(sample_cube(&t, &l, 0.5, -0.5, 1.0)), 43.0);
    }

    #[test]
    fn cube_linear_across_an_edge() {
        let t = cube2();
        let l = Sampler::new(Filter::Linear, Wrap::ClampToEdge);
        // Exactly on the +X/-Z edge, row 1: |x| = |z| ties to -Z (s = 0,
        // t = 0.75), whose taps are column -1, which is column 1 of +X
        // (texel 3), and column 0 (texel 52). Seen from +X (just inside,
        // below) the taps are the same two texels: the point of seamless
        // filtering.
        let v = red(sample_cube(&t, &l, 1.0, -0.5, -1.0));
        assert_eq!(v, (3.0 + 52.0) / 2.0);
        let just_x = red(sample_cube(&t, &l, 1.0, -0.5, -(1.0 - 1e-9)));
        assert!((just_x - 27.5).abs() < 1e-6, "{just_x}");
        // +Y's t = 1 edge (z = +1) meets +Z's t = 0 row (y = +1).
        // From +Y at s = 0.75 (column 1), t = 1: taps row 1 of +Y (23) and
        // row 2, which is row 0 of +Z at column 1 (41).
        let v = red(sample_cube(&t, &l, 0.5, 1.0, 1.0 - 1e-9));
        assert!((v - 32.0).abs() < 1e-6, "{v}");
    }

    #[test]
    fn cube_linear_corner_averages_three() {
        let t = cube2();
        let l = Sampler::new(Filter::Linear, Wrap::ClampToEdge);
        // A hair inside +X next to its corner with +Y and -Z: s ≈ 1, t ≈ 0,
        // so the taps are columns 1, 2 and rows -1, 0 of +X, each weight ≈ 1/4.
        let e = 1e-9;
        let v = red(sample_cube(&t, &l, 1.0, 1.0 - e, -(1.0 - e)));
        // (1, 0) is inside: 1. (2, 0) is column 0, row 0 of -Z: 50.
        // (1, -1) is on +Y: its x = +1 column (1), row 0 (the -Z side): 21.
        // (2, -1) is outside in both directions: the cube corner, the
        // average of the three texels that meet there: (1 + 50 + 21) / 3.
        assert_eq!(cube_texel(&t, 0, 1, 0)[0], 1.0);
        assert_eq!(cube_texel(&t, 0, 2, 0)[0], 50.0);
        assert_eq!(cube_texel(&t, 0, 1, -1)[0], 21.0);
        assert_eq!(cube_texel(&t, 0, 2, -1)[0], 24.0);
        assert!((v - (1.0 + 50.0 + 21.0 + 24.0) / 4.0).abs() < 1e-6, "{v}");
    }
}
