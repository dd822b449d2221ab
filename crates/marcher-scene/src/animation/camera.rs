//! The camera's motion: keyed eye and target points on curves, the up vector carried along
//! the path without flips, or an orbit.
//!
//! The up vector is transported along the path by the rotation that turns one view
//! direction into the next (a rotation-minimising frame, Wang et al. 2008, by the double
//! reflection's limit: small steps of the minimal rotation), so it never flips when the
//! camera passes over the top of what it looks at, as re-orthogonalising a fixed up vector
//! does. Where a key gives an up vector, the twist between the transported one and the
//! key's is spread over the segment before that key (smoothly, with zero rate at the keys),
//! so the camera meets every key's up exactly.

use super::curve::{Curve, Ease, Interpolation};
use glam::DVec3;

/// Sub-steps of the transport per segment between keys.
const STEPS: usize = 64;

/// A camera key made ready: frame, eye, target, and up where the key gives one.
pub type Placed = (f64, [f64; 3], [f64; 3], Option<[f64; 3]>);

/// A keyed camera path.
#[derive(Clone, Debug)]
pub struct CameraPath {
    eye: Curve,
    target: Curve,
    frames: Vec<f64>,
    /// The up vector of each key, where it gives one.
    ups: Vec<Option<DVec3>>,
    /// The up vector where the first key gives none.
    first_up: DVec3,
}

fn v3(v: &[f64]) -> DVec3 {
    DVec3::new(v[0], v[1], v[2])
}

/// `u` with its component along the unit `f` removed, normalised; `None` where `u` is
/// (nearly) along `f`.
fn across(u: DVec3, f: DVec3) -> Option<DVec3> {
    let r = u - u.dot(f) * f;
    (r.length() > 1e-9 * u.length().max(1e-300)).then(|| r.normalize())
}

/// `u` turned by the smallest rotation that takes the unit `a` to the unit `b`.
fn transport(u: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let c = a.dot(b);
    if c <= -1.0 + 1e-12 {
        return u;
    }
    let v = a.cross(b);
    u * c + v.cross(u) + v * (v.dot(u) / (1.0 + c))
}

/// `u` turned by `angle` about the unit axis `f`.
fn turn(u: DVec3, f: DVec3, angle: f64) -> DVec3 {
    let (s, c) = angle.sin_cos();
    u * c + f.cross(u) * s + f * (f.dot(u) * (1.0 - c))
}

impl CameraPath {
    /// The path through `keys` (frame, eye, target, up), frames strictly increasing.
    pub fn new(
        keys: &[Placed],
        kind: Interpolation,
        ease: Ease,
        looped: bool,
        first_up: [f64; 3],
    ) -> Self {
        let curve = |pick: fn(&Placed) -> [f64; 3]| {
            Curve::new(
                keys.iter().map(|k| (k.0, pick(k).to_vec())).collect(),
                kind,
                ease,
                looped,
            )
        };
        CameraPath {
            eye: curve(|k| k.1),
            target: curve(|k| k.2),
            frames: keys.iter().map(|k| k.0).collect(),
            ups: keys.iter().map(|k| k.3.map(DVec3::from)).collect(),
            first_up: DVec3::from(first_up),
        }
    }

    /// The view direction at `frame`, or `None` where the eye is at the target.
    fn forward(&self, frame: f64) -> Option<DVec3> {
        (v3(&self.target.at(frame)) - v3(&self.eye.at(frame))).try_normalize()
    }

    /// Carries `up` (across the view direction at `from`) along the path to `to`, in
    /// `steps` equal steps.
    fn carry(&self, mut up: DVec3, from: f64, to: f64, steps: usize) -> DVec3 {
        let mut f_prev = self.forward(from);
        for k in 1..=steps {
            let frame = from + (to - from) * k as f64 / steps as f64;
            let f = self.forward(frame);
            if let (Some(a), Some(b)) = (f_prev, f) {
                up = transport(up, a, b);
                up = across(up, b).unwrap_or(up);
            }
            if f.is_some() {
                f_prev = f;
            }
        }
        up
    }

    /// The key's up vector across the view direction there, where it gives one that is
    /// not along the view.
    fn keyed_up(&self, i: usize) -> Option<DVec3> {
        let up = match (i, self.ups[i]) {
            (_, Some(u)) => u,
            (0, None) => self.first_up,
            _ => return None,
        };
        across(up, self.forward(self.frames[i])?)
    }

    /// Eye, target and up at `frame`.
    pub fn at(&self, frame: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let eye = self.eye.at(frame);
        let target = self.target.at(frame);
        let frame = self.eye.folded(frame);
        let n = self.frames.len();
        let clamped = frame.clamp(self.frames[0], self.frames[n - 1]);
        // Up at key 0, then carried key by key to the segment that holds the frame.
        let mut up = self
            .keyed_up(0)
            .or_else(|| {
                self.forward(self.frames[0])
                    .and_then(|f| across(DVec3::Y, f))
            })
            .unwrap_or(DVec3::Y);
        let mut i = 0;
        while i + 1 < n && self.frames[i + 1] <= clamped {
            let end = self.carry(up, self.frames[i], self.frames[i + 1], STEPS);
            up = self.keyed_up(i + 1).unwrap_or(end);
            i += 1;
        }
        if i + 1 < n && clamped > self.frames[i] {
            let (f0, f1) = (self.frames[i], self.frames[i + 1]);
            let s = (clamped - f0) / (f1 - f0);
            let steps = ((s * STEPS as f64).ceil() as usize).max(1);
            let here = self.carry(up, f0, clamped, steps);
            // The twist still to make by the next key, spread by a smoothstep.
            if let (Some(want), Some(fwd)) = (self.keyed_up(i + 1), self.forward(clamped)) {
                let end = self.carry(up, f0, f1, STEPS);
                let f_end = self.forward(f1).unwrap_or(fwd);
                let twist = end.cross(want).dot(f_end).atan2(end.dot(want));
                up = turn(here, fwd, twist * s * s * (3.0 - 2.0 * s));
            } else {
                up = here;
            }
        }
        (
            [eye[0], eye[1], eye[2]],
            [target[0], target[1], target[2]],
            up.to_array(),
        )
    }
}

/// An orbit: the eye, target and up turned about an axis through `center`, by `degrees`
/// over the animation's frames (frame `frames` would be frame 0 again).
#[derive(Clone, Debug)]
pub struct OrbitPath {
    pub(crate) center: DVec3,
    pub(crate) axis: DVec3,
    pub(crate) degrees: f64,
    pub(crate) frames: f64,
    pub(crate) eye: DVec3,
    pub(crate) target: DVec3,
    pub(crate) up: DVec3,
}

impl OrbitPath {
    /// Eye, target and up at `frame`.
    pub fn at(&self, frame: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        let angle = (self.degrees * frame / self.frames).to_radians();
        let q = glam::DQuat::from_axis_angle(self.axis, angle);
        (
            (self.center + q * (self.eye - self.center)).to_array(),
            (self.center + q * (self.target - self.center)).to_array(),
            (q * self.up).to_array(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The camera's right vector (view × up) at `frame`.
    fn right(p: &CameraPath, frame: f64) -> DVec3 {
        let (e, t, u) = p.at(frame);
        (DVec3::from(t) - DVec3::from(e))
            .cross(DVec3::from(u))
            .normalize()
    }

    #[test]
    fn the_up_vector_never_flips_over_the_top() {
        // The eye climbs over the target's pole and down the other side, the world's up
        // fixed at +y: re-orthogonalising +y would flip the picture at the top.
        let keys = [
            (0.0, [0.0, 0.0, 4.0], [0.0; 3], Some([0.0, 1.0, 0.0])),
            (20.0, [0.0, 3.9, 0.8], [0.0; 3], None),
            (40.0, [0.0, 3.9, -0.8], [0.0; 3], None),
            (60.0, [0.0, 0.0, -4.0], [0.0; 3], None),
        ];
        let p = CameraPath::new(
            &keys,
            Interpolation::CatmullRom,
            Ease::None,
            false,
            [0.0; 3],
        );
        let mut worst: f64 = 1.0;
        for k in 0..600 {
            let (a, b) = (k as f64 * 0.1, (k + 1) as f64 * 0.1);
            let (_, _, ua) = p.at(a);
            let (_, _, ub) = p.at(b);
            worst = worst.min(DVec3::from(ua).dot(DVec3::from(ub)));
            assert!(
                right(&p, a).dot(right(&p, b)) > 0.99,
                "the image turned at {a}"
            );
        }
        assert!(
            worst > 0.99,
            "up turned by acos({worst}) in a tenth of a frame"
        );
        // The naive up (+y made perpendicular to the view) does flip on this path, so the
        // path tests what it should.
        let naive = |f: f64| {
            let (e, t, _) = p.at(f);
            let fwd = (DVec3::from(t) - DVec3::from(e)).normalize();
            fwd.cross(across(DVec3::Y, fwd).unwrap())
        };
        assert!(naive(25.0).dot(naive(35.0)) < 0.0);
    }

    #[test]
    fn keyed_up_vectors_are_met_at_their_keys() {
        let up1 = DVec3::new(1.0, 1.0, 0.0).normalize();
        let keys = [
            (0.0, [0.0, 0.0, 4.0], [0.0; 3], Some([0.0, 1.0, 0.0])),
            (30.0, [4.0, 0.0, 0.0], [0.0; 3], Some(up1.to_array())),
            (50.0, [0.0, 0.0, -4.0], [0.0; 3], None),
        ];
        let p = CameraPath::new(
            &keys,
            Interpolation::CatmullRom,
            Ease::InOut,
            false,
            [0.0; 3],
        );
        let (_, _, u0) = p.at(0.0);
        assert!((DVec3::from(u0) - DVec3::Y).length() < 1e-12);
        let (e, t, u) = p.at(30.0);
        let fwd = (DVec3::from(t) - DVec3::from(e)).normalize();
        let want = across(up1, fwd).unwrap();
        assert!((DVec3::from(u) - want).length() < 1e-9, "{u:?} {want:?}");
        // Just before the key it is nearly there (no jump).
        let (_, _, before) = p.at(29.99);
        assert!(DVec3::from(before).dot(want) > 0.9999);
    }

    #[test]
    fn an_orbit_comes_back_to_its_start() {
        let o = OrbitPath {
            center: DVec3::ZERO,
            axis: DVec3::Y,
            degrees: 360.0,
            frames: 48.0,
            eye: DVec3::new(0.0, 1.0, 3.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
        };
        let (e0, _, _) = o.at(0.0);
        let (e12, _, u12) = o.at(12.0);
        let (e48, _, _) = o.at(48.0);
        assert!((DVec3::from(e12) - DVec3::new(3.0, 1.0, 0.0)).length() < 1e-12);
        assert!((DVec3::from(e48) - DVec3::from(e0)).length() < 1e-12);
        assert!((DVec3::from(u12) - DVec3::Y).length() < 1e-12);
    }
}
