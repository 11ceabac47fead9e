//! The few matrix operations a scene needs, in f64, row-major (as the IR's
//! matrices are): object transforms, the camera's look-at and projection.

pub type Vec3 = [f64; 3];
pub type Mat4 = [[f64; 4]; 4];

pub const IDENTITY: Mat4 = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];

pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub fn scale(a: Vec3, k: f64) -> Vec3 {
    [a[0] * k, a[1] * k, a[2] * k]
}

pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub fn length(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// `a / |a|`, or zero for a zero vector.
pub fn normalize(a: Vec3) -> Vec3 {
    let l = length(a);
    if l > 0.0 {
        scale(a, 1.0 / l)
    } else {
        [0.0; 3]
    }
}

pub fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, c) in row.iter_mut().enumerate() {
            *c = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

pub fn transform(m: &Mat4, v: [f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for (i, o) in out.iter_mut().enumerate() {
        *o = (0..4).map(|k| m[i][k] * v[k]).sum();
    }
    out
}

pub fn translation(t: Vec3) -> Mat4 {
    let mut m = IDENTITY;
    for i in 0..3 {
        m[i][3] = t[i];
    }
    m
}

pub fn scaling(s: Vec3) -> Mat4 {
    let mut m = IDENTITY;
    for i in 0..3 {
        m[i][i] = s[i];
    }
    m
}

/// Rotation by `deg` degrees about axis `axis` (0 = x, 1 = y, 2 = z),
/// counter-clockwise looking down the axis.
pub fn rotation(axis: usize, deg: f64) -> Mat4 {
    let (s, c) = deg.to_radians().sin_cos();
    let (i, j) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let mut m = IDENTITY;
    m[i][i] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m[j][j] = c;
    m
}

/// Object to world: scale, then rotate about x, y, z (degrees), then
/// translate.
pub fn object_transform(translate: Vec3, rotate: Vec3, scale_by: Vec3) -> Mat4 {
    let r = mul(&rotation(2, rotate[2]), &mul(&rotation(1, rotate[1]), &rotation(0, rotate[0])));
    mul(&translation(translate), &mul(&r, &scaling(scale_by)))
}

/// World to eye: the eye at the origin looking down -z, `up` towards +y.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Option<Mat4> {
    let f = normalize(sub(target, eye));
    let s = normalize(cross(f, up));
    if length(f) == 0.0 || length(s) == 0.0 {
        return None;
    }
    let u = cross(s, f);
    Some([
        [s[0], s[1], s[2], -dot(s, eye)],
        [u[0], u[1], u[2], -dot(u, eye)],
        [-f[0], -f[1], -f[2], dot(f, eye)],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// Eye to clip with depth in [0, 1] (wgpu's convention, which the back
/// ends keep): `fov_y` in degrees, `aspect` = width / height.
pub fn perspective(fov_y: f64, aspect: f64, near: f64, far: f64) -> Mat4 {
    let f = 1.0 / (fov_y.to_radians() / 2.0).tan();
    [
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, far / (near - far), near * far / (near - far)],
        [0.0, 0.0, -1.0, 0.0],
    ]
}

/// The inverse by Gauss–Jordan elimination with partial pivoting, `None`
/// when singular.
pub fn invert(m: &Mat4) -> Option<Mat4> {
    let mut a = *m;
    let mut inv = IDENTITY;
    for col in 0..4 {
        let pivot = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[pivot][col] == 0.0 || !a[pivot][col].is_finite() {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let k = 1.0 / a[col][col];
        for j in 0..4 {
            a[col][j] *= k;
            inv[col][j] *= k;
        }
        for i in (0..4).filter(|&i| i != col) {
            let f = a[i][col];
            for j in 0..4 {
                a[i][j] -= f * a[col][j];
                inv[i][j] -= f * inv[col][j];
            }
        }
    }
    Some(inv)
}

/// The upper-left 3×3.
pub fn upper3(m: &Mat4) -> [[f64; 3]; 3] {
    [[m[0][0], m[0][1], m[0][2]], [m[1][0], m[1][1], m[1][2]], [m[2][0], m[2][1], m[2][2]]]
}

/// The inverse transpose of a 3×3 (transforms normals), `None` when singular.
pub fn inverse_transpose3(m: &[[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let c = |r0: usize, c0: usize, r1: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    // Cofactor matrix: its transpose divided by the determinant is the
    // inverse, so the cofactors divided by it are the inverse transpose.
    let cof = [
        [c(1, 1, 2, 2), -c(1, 0, 2, 2), c(1, 0, 2, 1)],
        [-c(0, 1, 2, 2), c(0, 0, 2, 2), -c(0, 0, 2, 1)],
        [c(0, 1, 1, 2), -c(0, 0, 1, 2), c(0, 0, 1, 1)],
    ];
    let det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    Some(cof.map(|r| r.map(|x| x / det)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_undoes_a_transform() {
        let m = object_transform([1.0, -2.0, 3.0], [30.0, 45.0, -60.0], [2.0, 0.5, 1.5]);
        let inv = invert(&m).unwrap();
        let id = mul(&m, &inv);
        for (i, row) in id.iter().enumerate() {
            for (j, &c) in row.iter().enumerate() {
                assert!((c - IDENTITY[i][j]).abs() < 1e-12, "{id:?}");
            }
        }
        let it = inverse_transpose3(&upper3(&m)).unwrap();
        // n' = M^-T n stays perpendicular to transformed tangents.
        let (t, n) = ([1.0, 2.0, 0.0], [2.0, -1.0, 0.0]);
        let t2: Vec<f64> = (0..3).map(|i| (0..3).map(|k| m[i][k] * t[k]).sum()).collect();
        let n2: Vec<f64> = (0..3).map(|i| (0..3).map(|k| it[i][k] * n[k]).sum()).collect();
        assert!(dot([t2[0], t2[1], t2[2]], [n2[0], n2[1], n2[2]]).abs() < 1e-12);
        assert!(invert(&scaling([1.0, 0.0, 1.0])).is_none());
    }

    #[test]
    fn the_projection_maps_near_to_0_and_far_to_1() {
        let p = perspective(60.0, 1.0, 0.5, 20.0);
        let near = transform(&p, [0.0, 0.0, -0.5, 1.0]);
        let far = transform(&p, [0.0, 0.0, -20.0, 1.0]);
        assert!((near[2] / near[3]).abs() < 1e-12 && (far[2] / far[3] - 1.0).abs() < 1e-12);
        let v = look_at([0.0, 0.0, 5.0], [0.0; 3], [0.0, 1.0, 0.0]).unwrap();
        assert_eq!(transform(&v, [0.0, 0.0, 0.0, 1.0]), [0.0, 0.0, -5.0, 1.0]);
        assert!(look_at([0.0; 3], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]).is_none());
    }
}
