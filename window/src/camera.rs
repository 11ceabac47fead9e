//! The user's camera moves: orbit and zoom about the target, pan across
//! the view.

use rtsl_preview::math::{add, cross, dot, length, normalize, scale, sub};
use rtsl_preview::scene::Camera;

/// Turns the camera about its target by `yaw` (about the up axis) and
/// `pitch` degrees, and moves it towards the target by `zoom` (scroll
/// units, positive closer), keeping it off the target and the up axis.
pub fn orbit(c: &mut Camera, yaw: f64, pitch: f64, zoom: f64) {
    let offset = sub(c.eye, c.target);
    let up = normalize(c.up);
    let r = length(offset).max(1e-6);
    let rotate = |v: [f64; 3], axis: [f64; 3], deg: f64| {
        let (s, co) = deg.to_radians().sin_cos();
        add(add(scale(v, co), scale(cross(axis, v), s)), scale(axis, dot(axis, v) * (1.0 - co)))
    };
    let mut v = rotate(offset, up, -yaw);
    let side = normalize(cross(up, v));
    let pitched = rotate(v, side, -pitch);
    // Not over the pole: the view would lose its up direction.
    if dot(normalize(pitched), up).abs() < 0.99 {
        v = pitched;
    }
    let r2 = (r * (-zoom * 0.002).exp()).clamp(c.near * 1.5, c.far * 0.9);
    c.eye = add(c.target, scale(normalize(v), r2));
}

/// Moves eye and target together across the view: `dx` right and `dy`
/// down, in thousandths of the distance to the target (pixels of a drag).
pub fn pan(c: &mut Camera, dx: f64, dy: f64) {
    let forward = normalize(sub(c.target, c.eye));
    let right = normalize(cross(forward, c.up));
    let up = cross(right, forward);
    let r = length(sub(c.eye, c.target)) * 0.002;
    let shift = add(scale(right, -dx * r), scale(up, dy * r));
    c.eye = add(c.eye, shift);
    c.target = add(c.target, shift);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera { eye: [0.0, 0.0, 3.0], ..Default::default() }
    }

    #[test]
    fn orbiting_keeps_the_distance_and_zooming_changes_it() {
        let mut c = camera();
        orbit(&mut c, 90.0, 0.0, 0.0);
        assert!((length(sub(c.eye, c.target)) - 3.0).abs() < 1e-9);
        assert!((c.eye[0].abs() - 3.0).abs() < 1e-9 && c.eye[2].abs() < 1e-9, "{:?}", c.eye);
        orbit(&mut c, 0.0, 0.0, 200.0);
        assert!(length(sub(c.eye, c.target)) < 3.0);
        // Never through the pole, never into the near plane.
        let mut c = camera();
        orbit(&mut c, 0.0, 120.0, 0.0);
        assert!(rtsl_preview::math::look_at(c.eye, c.target, c.up).is_some(), "{:?}", c.eye);
        orbit(&mut c, 0.0, 0.0, 1e6);
        assert!(length(sub(c.eye, c.target)) >= c.near * 1.5 - 1e-9);
    }

    #[test]
    fn panning_moves_eye_and_target_together_across_the_view() {
        let mut c = camera();
        pan(&mut c, 100.0, 0.0);
        // Dragged right: the scene follows the pointer, so the camera goes left.
        assert!(c.target[0] < 0.0 && c.target[1].abs() < 1e-12, "{:?}", c.target);
        assert!((sub(c.eye, c.target)[2] - 3.0).abs() < 1e-12, "the view direction is kept");
        pan(&mut c, 0.0, 100.0);
        assert!(c.target[1] > 0.0, "{:?}", c.target);
    }
}
