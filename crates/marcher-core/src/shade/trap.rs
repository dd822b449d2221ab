//! Orbit traps (Quilez, "Geometric orbit traps"; Pickover's stalks): while a formula
//! iterates, keep the orbit's closest approach to simple shapes — the coordinate axes'
//! planes, the origin, a point — and colour the surface from those distances.

use crate::fractal::Orbit;
use crate::lane::{Real, V3};
use crate::palette::cosine_palette;
use crate::quat::Quat;
use crate::scene::{OrbitTrap, TrapMode};
use crate::shade::Texture;
use glam::Vec3;
use std::sync::Arc;

/// The minimum distances an orbit came to each trap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trap<T> {
    /// min |x|: distance to the plane x = 0.
    pub x: T,
    /// min |y|: distance to the plane y = 0.
    pub y: T,
    /// min |z|: distance to the plane z = 0.
    pub z: T,
    /// min |q|: distance to the origin (4D norm of the orbit point).
    pub origin: T,
    /// min distance to the trap point.
    pub point: T,
    trap_point: V3<T>,
}

impl<T: Real> Trap<T> {
    /// A recorder with nothing seen yet, trapping also at `point`.
    pub fn new(point: Vec3) -> Self {
        let far = T::splat(f32::MAX);
        Trap {
            x: far,
            y: far,
            z: far,
            origin: far,
            point: far,
            trap_point: V3::splat(point),
        }
    }
}

impl<T: Real> Orbit<T> for Trap<T> {
    #[inline(always)]
    fn visit(&mut self, q: Quat<T>, active: T::Mask) {
        let keep = |old: T, new: T| T::select(active, old.min(new), old);
        self.x = keep(self.x, q.r.abs());
        self.y = keep(self.y, q.i.abs());
        self.z = keep(self.z, q.j.abs());
        self.origin = keep(self.origin, q.norm());
        let d = V3::new(q.r, q.i, q.j) - self.trap_point;
        self.point = keep(self.point, d.length());
    }
}

/// A scene's trap colouring, prepared for the kernel.
#[derive(Clone, Debug)]
pub struct TrapColoring {
    mode: TrapMode,
    point: Vec3,
    scale: f32,
    blend: f32,
    palette: [Vec3; 4],
    texture: Option<Arc<Texture>>,
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

impl TrapColoring {
    /// The colouring of `spec`, or `None` when orbit traps are off.
    pub fn new(spec: &OrbitTrap) -> Option<Self> {
        spec.enabled.then(|| TrapColoring {
            mode: spec.mode,
            point: v3(spec.point),
            scale: spec.scale as f32,
            blend: spec.blend as f32,
            palette: [
                spec.palette.a,
                spec.palette.b,
                spec.palette.c,
                spec.palette.d,
            ]
            .map(v3),
            texture: spec.texture_image.clone(),
        })
    }

    /// A fresh recorder for one orbit.
    pub fn recorder<T: Real>(&self) -> Trap<T> {
        Trap::new(self.point)
    }

    /// The diffuse colour of a surface point whose orbit gave `trap` (a one-lane recorder:
    /// f32, or f64 for deep zooms).
    pub fn diffuse<T: Real>(&self, trap: &Trap<T>, material: Vec3) -> Vec3 {
        debug_assert_eq!(T::LANES, 1, "a one-lane recorder");
        let trap = Trap {
            x: trap.x.lane(0),
            y: trap.y.lane(0),
            z: trap.z.lane(0),
            origin: trap.origin.lane(0),
            point: trap.point.lane(0),
            trap_point: V3::splat(self.point),
        };
        let s = self.scale;
        let [a, b, c, d] = self.palette;
        let color = match self.mode {
            TrapMode::Axes => {
                (Vec3::new(trap.x, trap.y, 0.5 * trap.origin) * s).clamp(Vec3::ZERO, Vec3::ONE)
            }
            TrapMode::Origin => cosine_palette(trap.origin * s, a, b, c, d),
            TrapMode::Planes => cosine_palette(trap.x.min(trap.y).min(trap.z) * s, a, b, c, d),
            TrapMode::Point => cosine_palette(trap.point * s, a, b, c, d),
            TrapMode::Texture => {
                let (u, v) = (trap.x * s, trap.y * s);
                match &self.texture {
                    Some(t) => t.sample(u, v),
                    None => checker(u, v),
                }
            }
        };
        material.lerp(color.max(Vec3::ZERO), self.blend)
    }
}

/// The built-in texture: an 8×8 checker of two warm tones per unit square.
fn checker(u: f32, v: f32) -> Vec3 {
    let odd = ((u * 8.0).floor() as i64 + (v * 8.0).floor() as i64).rem_euclid(2) == 1;
    if odd {
        Vec3::new(0.8, 0.45, 0.12)
    } else {
        Vec3::new(0.1, 0.25, 0.6)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trap_keeps_the_closest_approach_of_active_lanes_only() {
        let mut t = Trap::<f32>::new(Vec3::new(1.0, 0.0, 0.0));
        t.visit(Quat::new(0.5, -2.0, 3.0, 0.0), true);
        t.visit(Quat::new(-0.2, 1.0, -0.1, 0.0), true);
        t.visit(Quat::new(0.0, 0.0, 0.0, 0.0), false);
        assert_eq!((t.x, t.y, t.z), (0.2, 1.0, 0.1));
        assert!((t.origin - (0.04f32 + 1.0 + 0.01).sqrt()).abs() < 1e-6);
        assert!(
            (t.point - (1.44f32 + 1.0 + 0.01).sqrt()).abs() < 1e-6,
            "{}",
            t.point
        );
    }
}
