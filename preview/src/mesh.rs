//! Geometry: the built-in shapes (quad, plane, sphere, cube, torus), OBJ
//! files, and the view-aligned slices a volume is drawn with. Every vertex
//! has a position, a unit normal, tangent and binormal (the right-handed
//! frame `B = N × T`) and a texture coordinate.

use crate::math::{add, cross, dot, length, normalize, scale, sub, Vec3};

/// An OBJ face corner: position, texture coordinate and normal indices.
type Corner = (usize, Option<usize>, Option<usize>);

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub tangents: Vec<Vec3>,
    pub binormals: Vec<Vec3>,
    /// `(u, v)`: [0, 1] across each built-in shape.
    pub uvs: Vec<[f64; 2]>,
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    fn push(&mut self, p: Vec3, n: Vec3, t: Vec3, uv: [f64; 2]) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        self.tangents.push(t);
        self.binormals.push(normalize(cross(n, t)));
        self.uvs.push(uv);
        self.positions.len() as u32 - 1
    }

    /// A grid of `(nu + 1) × (nv + 1)` vertices from `f(u, v)` = (position,
    /// normal, tangent), two triangles per cell, counter-clockwise seen from
    /// the normal's side.
    fn grid(nu: u32, nv: u32, f: impl Fn(f64, f64) -> (Vec3, Vec3, Vec3)) -> Mesh {
        let mut m = Mesh::default();
        for j in 0..=nv {
            for i in 0..=nu {
                let (u, v) = (i as f64 / nu as f64, j as f64 / nv as f64);
                let (p, n, t) = f(u, v);
                m.push(p, n, t, [u, v]);
            }
        }
        let at = |i: u32, j: u32| j * (nu + 1) + i;
        for j in 0..nv {
            for i in 0..nu {
                m.triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                m.triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
        m
    }

    /// The square [-1, 1]² at z = 0 facing +z, `(u, v)` = [0, 1]² with v up.
    pub fn quad(segments: u32) -> Mesh {
        let n = segments.max(1);
        Mesh::grid(n, n, |u, v| ([2.0 * u - 1.0, 2.0 * v - 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]))
    }

    /// The square [-1, 1]² at y = 0 facing +y (a floor).
    pub fn plane(segments: u32) -> Mesh {
        let n = segments.max(1);
        Mesh::grid(n, n, |u, v| ([2.0 * u - 1.0, 0.0, 1.0 - 2.0 * v], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]))
    }

    /// The unit sphere: `u` around the y axis, `v` from the south pole up.
    /// The tangent follows `u`; at the poles, where that direction is not
    /// defined by the surface, it is the one of the vertex's longitude.
    /// With `zero_pole_normals` the poles' normals are zero vectors (a
    /// degenerate mesh, for the hard cases).
    pub fn sphere(segments: [u32; 2], zero_pole_normals: bool) -> Mesh {
        let (nu, nv) = (segments[0].max(3), segments[1].max(2));
        Mesh::grid(nu, nv, |u, v| {
            let (phi, theta) = (u * std::f64::consts::TAU, (v - 0.5) * std::f64::consts::PI);
            let p = [theta.cos() * phi.sin(), theta.sin(), theta.cos() * phi.cos()];
            let pole = v == 0.0 || v == 1.0;
            let n = if pole && zero_pole_normals { [0.0; 3] } else { p };
            (p, n, [phi.cos(), 0.0, -phi.sin()])
        })
    }

    /// A torus around the y axis: `radii` = (ring, tube).
    pub fn torus(segments: [u32; 2], radii: [f64; 2]) -> Mesh {
        let (nu, nv) = (segments[0].max(3), segments[1].max(3));
        let [big, small] = radii;
        Mesh::grid(nu, nv, |u, v| {
            let (phi, theta) = (u * std::f64::consts::TAU, v * std::f64::consts::TAU);
            let ring = [phi.sin(), 0.0, phi.cos()];
            let n = add(scale(ring, theta.cos()), [0.0, theta.sin(), 0.0]);
            let p = add(scale(ring, big), scale(n, small));
            (p, n, [phi.cos(), 0.0, -phi.sin()])
        })
    }

    /// The cube [-1, 1]³, four vertices per face (flat normals), each face
    /// with `(u, v)` over [0, 1]².
    pub fn cube() -> Mesh {
        let mut m = Mesh::default();
        let axes: [(Vec3, Vec3); 6] = [
            ([1.0, 0.0, 0.0], [0.0, 0.0, -1.0]),
            ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
            ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]),
            ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
            ([0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]),
        ];
        for (n, t) in axes {
            let b = cross(n, t);
            let base = m.positions.len() as u32;
            for (u, v) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
                let p = add(n, add(scale(t, 2.0 * u - 1.0), scale(b, 2.0 * v - 1.0)));
                m.push(p, n, t, [u, v]);
            }
            m.triangles.push([base, base + 1, base + 2]);
            m.triangles.push([base, base + 2, base + 3]);
        }
        m
    }

    /// `count` polygons perpendicular to `view_dir` (object space, towards
    /// the eye) through the cube [-1, 1]³, ordered back to front: what a
    /// volume is rendered with. Returns the mesh and the slices' spacing.
    pub fn slices(view_dir: Vec3, count: u32) -> (Mesh, f64) {
        let d = normalize(view_dir);
        let corners: Vec<Vec3> = (0..8)
            .map(|i| [(i & 1) as f64 * 2.0 - 1.0, (i >> 1 & 1) as f64 * 2.0 - 1.0, (i >> 2 & 1) as f64 * 2.0 - 1.0])
            .collect();
        let (lo, hi) =
            corners.iter().fold((f64::MAX, f64::MIN), |(lo, hi), c| (lo.min(dot(*c, d)), hi.max(dot(*c, d))));
        let count = count.max(1);
        let step = (hi - lo) / count as f64;
        let mut edges = Vec::new();
        for i in 0..8usize {
            for bit in [1, 2, 4] {
                if i & bit == 0 {
                    edges.push((corners[i], corners[i | bit]));
                }
            }
        }
        let t = normalize(if d[0].abs() < 0.9 { cross(d, [1.0, 0.0, 0.0]) } else { cross(d, [0.0, 1.0, 0.0]) });
        let b = cross(d, t);
        let mut m = Mesh::default();
        for k in 0..count {
            // Back (far from the eye) first.
            let h = lo + step * (k as f64 + 0.5);
            let mut points: Vec<Vec3> = edges
                .iter()
                .filter_map(|&(a, e)| {
                    let (da, de) = (dot(a, d) - h, dot(e, d) - h);
                    (da * de < 0.0 || (da == 0.0 && de != 0.0)).then(|| add(a, scale(sub(e, a), da / (da - de))))
                })
                .collect();
            if points.len() < 3 {
                continue;
            }
            let centre = scale(points.iter().fold([0.0; 3], |s, p| add(s, *p)), 1.0 / points.len() as f64);
            points.sort_by(|p, q| {
                let angle = |x: &Vec3| dot(sub(*x, centre), b).atan2(dot(sub(*x, centre), t));
                angle(p).total_cmp(&angle(q))
            });
            let first = m.positions.len() as u32;
            for p in &points {
                m.push(*p, d, t, [0.5 * p[0] + 0.5, 0.5 * p[1] + 0.5]);
            }
            for i in 1..points.len() as u32 - 1 {
                m.triangles.push([first, first + i, first + i + 1]);
            }
        }
        (m, step)
    }

    /// A Wavefront OBJ file: `v`, `vt`, `vn` and `f` (polygons fanned into
    /// triangles, negative indices counted from the end); normals are
    /// computed (area-weighted) when the file has none, tangents from the
    /// texture coordinates where they are usable.
    pub fn obj(text: &str) -> Result<Mesh, (usize, String)> {
        let (mut v, mut vt, mut vn) = (Vec::new(), Vec::new(), Vec::new());
        let mut corners: Vec<[Corner; 3]> = Vec::new();
        for (line_no, line) in text.lines().enumerate() {
            let line_no = line_no + 1;
            let mut words = line.split_whitespace();
            let numbers = |words: std::str::SplitWhitespace, n: usize| -> Result<Vec<f64>, (usize, String)> {
                let xs: Vec<f64> = words
                    .take(n)
                    .map(|w| w.parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|e| (line_no, e.to_string()))?;
                if xs.len() < n.min(2) || xs.iter().any(|x| !x.is_finite()) {
                    return Err((line_no, format!("expected {n} numbers")));
                }
                Ok(xs)
            };
            match words.next() {
                Some("v") => {
                    let x = numbers(words, 3)?;
                    v.push([x[0], x[1], *x.get(2).unwrap_or(&0.0)]);
                }
                Some("vt") => {
                    let x = numbers(words, 2)?;
                    vt.push([x[0], x[1]]);
                }
                Some("vn") => {
                    let x = numbers(words, 3)?;
                    vn.push([x[0], x[1], *x.get(2).unwrap_or(&0.0)]);
                }
                Some("f") => {
                    let index = |s: Option<&str>, len: usize| -> Result<Option<usize>, (usize, String)> {
                        let Some(s) = s.filter(|s| !s.is_empty()) else { return Ok(None) };
                        let i: i64 = s.parse().map_err(|_| (line_no, format!("`{s}` is not an index")))?;
                        let at = if i < 0 { len as i64 + i } else { i - 1 };
                        if at < 0 || at >= len as i64 {
                            return Err((line_no, format!("index {i} is outside the {len} defined so far")));
                        }
                        Ok(Some(at as usize))
                    };
                    let mut poly = Vec::new();
                    for w in words {
                        let mut parts = w.split('/');
                        let p = index(parts.next(), v.len())?
                            .ok_or((line_no, "a face corner needs a position".to_string()))?;
                        poly.push((p, index(parts.next(), vt.len())?, index(parts.next(), vn.len())?));
                    }
                    if poly.len() < 3 {
                        return Err((line_no, "a face needs at least three corners".into()));
                    }
                    for i in 1..poly.len() - 1 {
                        corners.push([poly[0], poly[i], poly[i + 1]]);
                    }
                }
                _ => {}
            }
        }
        if corners.is_empty() {
            return Err((0, "the file has no faces".into()));
        }
        let mut m = Mesh::default();
        for tri in &corners {
            let [a, b, c] = tri.map(|(p, _, _)| v[p]);
            let face = cross(sub(b, a), sub(c, a));
            let uv = tri.map(|(_, t, _)| t.map(|t| vt[t]));
            let tangent = match uv {
                [Some(ta), Some(tb), Some(tc)] => {
                    let (du1, dv1, du2, dv2) = (tb[0] - ta[0], tb[1] - ta[1], tc[0] - ta[0], tc[1] - ta[1]);
                    let det = du1 * dv2 - du2 * dv1;
                    (det != 0.0).then(|| normalize(scale(sub(scale(sub(b, a), dv2), scale(sub(c, a), dv1)), 1.0 / det)))
                }
                _ => None,
            };
            let base = m.positions.len() as u32;
            for &(p, t, n) in tri {
                let normal = normalize(n.map_or(face, |n| vn[n]));
                let guess = if normal[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
                let t0 = tangent.unwrap_or(guess);
                // The tangent made perpendicular to this corner's normal.
                let mut tan = normalize(sub(t0, scale(normal, dot(t0, normal))));
                if length(tan) == 0.0 {
                    tan = normalize(cross(normal, cross(guess, normal)));
                }
                m.push(v[p], normal, tan, t.map_or([0.0, 0.0], |t| vt[t]));
            }
            m.triangles.push([base, base + 1, base + 2]);
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames_are_orthonormal(m: &Mesh) {
        for i in 0..m.positions.len() {
            let (n, t, b) = (m.normals[i], m.tangents[i], m.binormals[i]);
            if length(n) == 0.0 {
                continue;
            }
            assert!((length(n) - 1.0).abs() < 1e-9 && (length(t) - 1.0).abs() < 1e-9 && (length(b) - 1.0).abs() < 1e-9);
            assert!(dot(n, t).abs() < 1e-9 && dot(n, b).abs() < 1e-9 && dot(t, b).abs() < 1e-9, "vertex {i}");
        }
    }

    #[test]
    fn built_in_shapes_have_orthonormal_frames_and_outward_faces() {
        for m in [
            Mesh::quad(2),
            Mesh::plane(3),
            Mesh::sphere([16, 8], false),
            Mesh::torus([12, 8], [1.0, 0.3]),
            Mesh::cube(),
        ] {
            frames_are_orthonormal(&m);
            for t in &m.triangles {
                let [a, b, c] = t.map(|i| m.positions[i as usize]);
                let face = cross(sub(b, a), sub(c, a));
                let n = m.normals[t[0] as usize];
                if length(face) > 1e-12 && length(n) > 0.0 {
                    assert!(dot(face, n) > 0.0, "triangle {t:?} faces inwards");
                }
            }
        }
        let s = Mesh::sphere([16, 8], true);
        assert_eq!(s.normals.iter().filter(|n| length(**n) == 0.0).count(), 2 * 17);
    }

    #[test]
    fn slices_are_ordered_back_to_front_and_cover_the_cube() {
        let (m, step) = Mesh::slices([0.3, 0.2, 1.0], 16);
        assert!(step > 0.0);
        let d = normalize([0.3, 0.2, 1.0]);
        let heights: Vec<f64> = m.positions.iter().map(|p| dot(*p, d)).collect();
        assert!(heights.windows(2).all(|w| w[1] >= w[0] - 1e-9), "back to front");
        assert!(m.positions.iter().all(|p| p.iter().all(|c| c.abs() <= 1.0 + 1e-9)));
    }

    #[test]
    fn obj_faces_are_fanned_and_bad_indices_reported() {
        let m = Mesh::obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n")
            .unwrap();
        assert_eq!(m.triangles.len(), 2);
        frames_are_orthonormal(&m);
        assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
        assert_eq!(m.tangents[0], [1.0, 0.0, 0.0]);
        assert_eq!(Mesh::obj("v 0 0 0\nf 1 2 3\n").unwrap_err().0, 2);
        assert!(Mesh::obj("v 0 0 x\n").is_err());
        assert!(Mesh::obj("# nothing\n").is_err());
    }
}
