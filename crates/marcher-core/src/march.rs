//! Sphere tracing (Hart, Sandin & Kauffman 1989; Hart 1996).
//!
//! From the ray's entry into the bounding sphere, step by the distance estimate: the
//! estimate is the radius of a sphere that holds no surface (an *unbounding* sphere), so a
//! step of at most that length can never cross the surface. The ray hits once the estimate
//! falls below the epsilon, then bisection refines the hit to the epsilon level so shading
//! and shadow rays start from a consistent surface. Written over the lane type with masks.

use crate::lane::{Field, Mask, Real, Solid, V3};

/// The hit threshold along a ray: ε(t) = `base` + `per_t`·t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Epsilon {
    /// Constant part, in scene units.
    pub base: f32,
    /// Growth per unit of distance: the pixel footprint times the detail in pixels.
    pub per_t: f32,
}

impl Epsilon {
    /// ε at distance `t`.
    #[inline(always)]
    pub fn at<T: Real>(self, t: T) -> T {
        t.mul_add(T::splat(self.per_t), T::splat(self.base))
    }
}

/// Limits of one march.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchLimits {
    /// Most distance-estimate steps per ray.
    pub max_steps: u32,
    /// Fraction of the estimate taken per step, in (0, 1].
    pub step_scale: f32,
    /// Bisection steps that refine a hit.
    pub refine_steps: u32,
    /// Over-relaxation ω ∈ [1, 2): steps of ω times the estimate while the unbounding
    /// spheres overlap (Keinert et al. 2014); 1 is plain sphere tracing.
    pub relaxation: f32,
    /// Width of the glowing shell per unit distance (`shade::glow`); 0 gathers no glow.
    pub glow_per_t: f32,
}

/// Where the lanes of a packet whose ray is done are evaluated while the others march on:
/// far outside every fractal, so their orbit escapes at the first iteration and does not
/// hold the packet's iteration loop, as it would at the surface where such a ray stopped.
/// Their estimates are never read; the other lanes' are unchanged to the bit.
#[inline(always)]
pub(crate) fn parked<T: Real>(going: T::Mask, p: V3<T>) -> V3<T> {
    let far = T::splat(1e10);
    V3::select(going, p, V3::new(far, far, far))
}

/// What one marching step at distance `t`, with distance estimate `d`, adds to the glow
/// sum (`shade::glow`), for a glowing shell `per_t`·t wide.
#[inline(always)]
pub fn glow_step<T: Real>(d: T, t: T, per_t: f32) -> T {
    let width = (t * T::splat(per_t)).max(T::splat(1e-30));
    (-(d.max(T::splat(0.0)) / width)).exp()
}

/// The outcome of a march, per lane.
#[derive(Clone, Copy, Debug)]
pub struct March<T: Real> {
    /// Lanes whose ray reached the surface.
    pub hit: T::Mask,
    /// Distance along the ray: the refined hit, or where the march stopped.
    pub t: T,
    /// Distance-estimate evaluations spent stepping (refinement not counted).
    pub steps: T,
    /// The glow gathered on the way (`shade::glow`), 0 unless `glow_per_t` asks for it.
    pub glow: T,
}

/// Traces rays `ro + t·rd` for t in [`t_near`, `t_far`] against the distance estimate `de`.
///
/// With over-relaxation (ω > 1) a step may reach past the unbounding sphere; it is kept
/// only if the sphere at its end overlaps the one it started from (d + d_prev ≥ step), which
/// proves the segment between them free of surface. Otherwise the lane falls back to the
/// plain step from the previous point and marches unrelaxed from then on.
#[inline(always)]
pub fn sphere_trace<T: Real>(
    de: &impl Field<T>,
    ro: V3<T>,
    rd: V3<T>,
    t_near: T,
    t_far: T,
    eps: Epsilon,
    limits: &MarchLimits,
) -> March<T> {
    let one = T::splat(1.0);
    let scale = T::splat(limits.step_scale);
    let mut omega = T::splat(limits.relaxation.max(1.0));
    let relaxing = limits.relaxation > 1.0;
    let glowing = limits.glow_per_t > 0.0;
    let mut glow = T::splat(0.0);
    let mut t = t_near;
    let mut t_prev = t_near;
    let mut d_prev = T::splat(0.0);
    let mut steps = T::splat(0.0);
    let mut hit = T::Mask::splat(false);
    let mut active = t_near.lt(t_far);
    for _ in 0..limits.max_steps {
        if !active.any() {
            break;
        }
        let d = de.de(parked(active, ro.along(rd, t)));
        steps = T::select(active, steps + one, steps);
        if glowing {
            let add = glow_step(d, t, limits.glow_per_t);
            glow = T::select(active, glow + add, glow);
        }
        let mut ok = active;
        if relaxing {
            // The relaxed step overshot the spheres' union: redo it plainly, relax no more.
            let failed = active & omega.gt(one) & (d + d_prev).lt(t - t_prev) & t_prev.lt(t);
            t = T::select(failed, d_prev.mul_add(scale, t_prev), t);
            omega = T::select(failed, one, omega);
            ok = active & !failed;
        }
        let reached = ok & d.lt(eps.at(t));
        hit = hit | reached;
        active = active & !reached;
        let stepping = ok & !reached;
        t_prev = T::select(stepping, t, t_prev);
        d_prev = T::select(stepping, d, d_prev);
        let plain = d.mul_add(scale, t);
        let next = if relaxing {
            let relaxed = (d * omega).mul_add(scale, t);
            // A relaxed step that would leave the interval is unchecked by any later
            // sphere: take the plain step there instead.
            T::select(relaxed.lt(t_far), relaxed, plain)
        } else {
            plain
        };
        t = T::select(stepping, next, t);
        active = active & t.lt(t_far);
    }
    if hit.any() && limits.refine_steps > 0 {
        // The level ε lies between the last point outside (t_prev) and the hit (t). After a
        // long last step (an exact estimate reaches a surface it faces in one), bisection
        // could not bring that bracket down to ε's scale, and the hit would stay below the
        // level — where shadow rays, which start ε off, meet the surface at once. So the
        // bracket starts 2ε before the hit instead wherever that point is outside.
        let near = t - T::splat(2.0) * eps.at(t);
        let tighter = hit & near.gt(t_prev);
        let tighter = if tighter.any() {
            tighter & !de.de(parked(tighter, ro.along(rd, near))).lt(eps.at(near))
        } else {
            tighter
        };
        let (mut a, mut b) = (T::select(tighter, near, t_prev), t);
        let half = T::splat(0.5);
        for _ in 0..limits.refine_steps {
            let m = (a + b) * half;
            let inside = de.de(ro.along(rd, m)).lt(eps.at(m));
            b = T::select(hit & inside, m, b);
            a = T::select(hit & !inside, m, a);
        }
        t = T::select(hit, b, t);
    }
    March {
        hit,
        t,
        steps,
        glow,
    }
}

/// [`sphere_interval`] over lanes, with the same operations in the same order: (near, far)
/// per lane with far clipped to `far_limit`, and (0, 0) where the ray misses.
#[inline(always)]
pub fn sphere_intervals<T: Real>(ro: V3<T>, rd: V3<T>, r: f32, far_limit: f32) -> (T, T) {
    let zero = T::splat(0.0);
    let b = ro.x * rd.x + ro.y * rd.y + ro.z * rd.z;
    let c = (ro.x * ro.x + ro.y * ro.y + ro.z * ro.z) - T::splat(r * r);
    let disc = b * b - c;
    let s = disc.sqrt();
    let (t0, t1) = (-b - s, -b + s);
    let meets = !disc.lt(zero) & t1.gt(zero);
    (
        T::select(meets, t0.max(zero), zero),
        T::select(meets, t1.min(T::splat(far_limit)), zero),
    )
}

/// Where the rays `ro + t·rd` (unit `rd`) leave the sphere of radius `r` about the origin,
/// per lane: [`sphere_interval`]'s far end with its operations in its order, 0 where a ray
/// misses or the sphere lies behind.
#[inline(always)]
pub fn sphere_exits<T: Real>(ro: V3<T>, rd: V3<T>, r: f32) -> T {
    let zero = T::splat(0.0);
    let b = ro.x * rd.x + ro.y * rd.y + ro.z * rd.z;
    let c = (ro.x * ro.x + ro.y * ro.y + ro.z * ro.z) - T::splat(r * r);
    let disc = b * b - c;
    let t1 = -b + disc.sqrt();
    T::select(!disc.lt(zero) & t1.gt(zero), t1, zero)
}

/// The parameter interval where the ray `ro + t·rd` (unit `rd`) lies inside the sphere of
/// radius `r` about the origin, clipped to t ≥ 0; `None` if it misses.
#[inline]
pub fn sphere_interval(ro: glam::Vec3, rd: glam::Vec3, r: f32) -> Option<(f32, f32)> {
    let b = ro.dot(rd);
    let c = ro.length_squared() - r * r;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let (t0, t1) = (-b - s, -b + s);
    (t1 > 0.0).then_some((t0.max(0.0), t1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A parked lane's orbit leaves every formula at its first iteration (at the surface
    /// it would run all of them), even at the widest escape radius a scene may ask for.
    #[test]
    fn a_parked_lane_escapes_every_formula_at_once() {
        struct Count(u32);
        impl crate::fractal::Orbit<f32> for Count {
            fn visit(&mut self, _: crate::quat::Quat<f32>, active: bool) {
                self.0 += active as u32;
            }
        }
        let p = parked::<f32>(false, V3::splat(Vec3::new(0.1, 0.2, 0.3)));
        assert_eq!(p.to_glam(), Vec3::splat(1e10));
        let kept = parked::<f32>(true, V3::splat(Vec3::new(0.1, 0.2, 0.3)));
        assert_eq!(kept.to_glam(), Vec3::new(0.1, 0.2, 0.3));
        for info in crate::FORMULAS {
            let mut f = crate::fractal::Fractal::from_tag(info.tag).unwrap();
            // Formulas without an escape radius refuse it.
            let _ = f.set("escape_radius", &crate::params::ParamValue::Float(1.0e6));
            let mut visits = Count(0);
            f.de(p, &mut visits);
            // One iteration per formula: a combination runs each of its members once.
            let formulas = match &f {
                crate::fractal::Fractal::Combine(c) => c.members().len() as u32,
                _ => 1,
            };
            assert!(
                visits.0 <= formulas,
                "{}: {} iterations at the parked point",
                info.tag,
                visits.0
            );
            let mut near = Count(0);
            f.de(V3::splat(Vec3::new(0.05, 0.02, 0.01)), &mut near);
            assert!(near.0 >= visits.0, "{}", info.tag);
        }
    }

    fn unit_sphere(p: V3<f32>) -> f32 {
        p.length() - 1.0
    }

    const LIMITS: MarchLimits = MarchLimits {
        max_steps: 200,
        step_scale: 1.0,
        refine_steps: 20,
        relaxation: 1.0,
        glow_per_t: 0.0,
    };

    /// A ray that meets an exact sphere head-on reaches it in one step, from far away; the
    /// refined hit still lies at the ε level (where a shadow ray that starts ε off, at a
    /// slant, is clear of the surface), not below it.
    #[test]
    fn a_hit_reached_in_one_long_step_is_refined_to_the_epsilon_level() {
        let eps = Epsilon {
            base: 1e-3,
            per_t: 0.0,
        };
        let limits = MarchLimits {
            refine_steps: 10,
            ..LIMITS
        };
        for (z, dir) in [(4.5f32, Vec3::NEG_Z), (4.5, Vec3::new(0.01, 0.0, -1.0))] {
            let ro = V3::<f32>::splat(Vec3::new(0.0, 0.0, z));
            let rd = V3::splat(dir.normalize());
            let m = sphere_trace(&unit_sphere, ro, rd, 0.0, 10.0, eps, &limits);
            let d = unit_sphere(ro.along(rd, m.t));
            assert!(m.hit && m.steps <= 2.0, "{} steps", m.steps);
            assert!(d < 1e-3 && d > 0.9e-3, "the hit's estimate {d}, ε 1e-3");
        }
    }

    #[test]
    fn a_relaxed_step_never_jumps_out_of_the_interval_past_a_surface() {
        // A small ball just before the far end: a step of 1.9·d from the start would leave
        // [0, 10] before any sphere could check the segment.
        let ball = |p: V3<f32>| (p - V3::new(0.0, 0.0, -9.5)).length() - 0.4;
        let eps = Epsilon {
            base: 1e-5,
            per_t: 0.0,
        };
        let relaxed = MarchLimits {
            relaxation: 1.9,
            ..LIMITS
        };
        let o = V3::<f32>::splat(Vec3::ZERO);
        let m = sphere_trace(&ball, o, V3::splat(Vec3::NEG_Z), 0.0, 10.0, eps, &relaxed);
        assert!(
            m.hit && (m.t - 9.1).abs() < 1e-3,
            "hit {} at {}",
            m.hit,
            m.t
        );
    }

    #[test]
    fn over_relaxation_falls_back_and_still_hits_the_thin_plate() {
        let slab = |p: V3<f32>| p.z.abs() - 0.01;
        let eps = Epsilon {
            base: 1e-5,
            per_t: 0.0,
        };
        let ro = V3::<f32>::splat(Vec3::new(0.0, 0.0, 1.0));
        let rd = V3::splat(Vec3::new(1.0, 0.0, -0.05).normalize());
        let relaxed = MarchLimits {
            max_steps: 10_000,
            relaxation: 1.6,
            ..LIMITS
        };
        let m = sphere_trace(&slab, ro, rd, 0.0, 100.0, eps, &relaxed);
        assert!(m.hit);
        assert!((1.0 + rd.z * m.t - 0.01).abs() < 1e-4);
        let plain = sphere_trace(
            &slab,
            ro,
            rd,
            0.0,
            100.0,
            eps,
            &MarchLimits {
                relaxation: 1.0,
                ..relaxed
            },
        );
        assert!((m.t - plain.t).abs() < 1e-3, "{} vs {}", m.t, plain.t);
        assert!(
            m.steps < plain.steps,
            "relaxed {} steps, plain {}",
            m.steps,
            plain.steps
        );
        let ball = sphere_trace(
            &unit_sphere,
            V3::splat(Vec3::new(0.0, 0.0, 3.0)),
            V3::splat(Vec3::NEG_Z),
            0.0,
            10.0,
            eps,
            &relaxed,
        );
        assert!(ball.hit && (ball.t - 2.0).abs() < 1e-4, "t = {}", ball.t);
    }

    #[test]
    fn a_ray_at_the_sphere_hits_at_its_surface() {
        let eps = Epsilon {
            base: 1e-4,
            per_t: 0.0,
        };
        let ro = V3::<f32>::splat(Vec3::new(0.0, 0.0, 3.0));
        let rd = V3::splat(Vec3::NEG_Z);
        let m = sphere_trace(&unit_sphere, ro, rd, 0.0, 10.0, eps, &LIMITS);
        assert!(m.hit);
        assert!((m.t - 2.0).abs() < 2e-4, "t = {}", m.t);
        assert!(m.steps >= 1.0);
    }

    #[test]
    fn a_ray_beside_the_sphere_misses_and_stops_at_t_far() {
        let eps = Epsilon {
            base: 1e-4,
            per_t: 0.0,
        };
        let ro = V3::<f32>::splat(Vec3::new(1.5, 0.0, 3.0));
        let rd = V3::splat(Vec3::NEG_Z);
        let m = sphere_trace(&unit_sphere, ro, rd, 0.0, 10.0, eps, &LIMITS);
        assert!(!m.hit);
        assert!(m.t >= 10.0);
    }

    #[test]
    fn steps_never_cross_the_surface_of_a_thin_plate() {
        // A slab |z| < 0.01 seen obliquely: a crossing step would miss it.
        let slab = |p: V3<f32>| p.z.abs() - 0.01;
        let eps = Epsilon {
            base: 1e-5,
            per_t: 0.0,
        };
        let ro = V3::<f32>::splat(Vec3::new(0.0, 0.0, 1.0));
        let rd = V3::splat(Vec3::new(1.0, 0.0, -0.05).normalize());
        let m = sphere_trace(
            &slab,
            ro,
            rd,
            0.0,
            100.0,
            eps,
            &MarchLimits {
                max_steps: 10_000,
                ..LIMITS
            },
        );
        assert!(m.hit);
        let z = 1.0 + rd.z * m.t;
        assert!((z - 0.01).abs() < 1e-4, "hit at z = {z}");
    }

    #[test]
    fn pixel_epsilon_grows_with_distance() {
        let eps = Epsilon {
            base: 0.0,
            per_t: 0.01,
        };
        assert_eq!(eps.at(2.0f32), 0.02);
    }

    #[test]
    fn sphere_interval_clips_to_the_front() {
        let (a, b) = sphere_interval(Vec3::new(0.0, 0.0, 3.0), Vec3::NEG_Z, 1.0).unwrap();
        assert!((a - 2.0).abs() < 1e-6 && (b - 4.0).abs() < 1e-6);
        let (a, _) = sphere_interval(Vec3::ZERO, Vec3::X, 1.0).unwrap();
        assert_eq!(a, 0.0);
        assert!(sphere_interval(Vec3::new(0.0, 2.0, 3.0), Vec3::NEG_Z, 1.0).is_none());
        assert!(sphere_interval(Vec3::new(0.0, 0.0, 3.0), Vec3::Z, 1.0).is_none());
    }
}

/// Marching without a distance estimate, from an inside/outside test alone: `steps` equal
/// steps across [`t_near`, `t_far`], the first inside sample is the hit, then `refine`
/// bisection steps between it and the last sample outside; the result is the outside end
/// of that bracket, so shading and shadow rays start outside the surface. Detail thinner
/// than a step can be missed: the price of needing no estimate.
#[inline(always)]
pub fn brute_march<T: Real>(
    inside: &impl Solid<T>,
    ro: V3<T>,
    rd: V3<T>,
    t_near: T,
    t_far: T,
    steps: u32,
    refine: u32,
) -> March<T> {
    let dt = (t_far - t_near) * T::splat(1.0 / steps.max(1) as f32);
    let one = T::splat(1.0);
    let mut t = t_near;
    let mut count = T::splat(0.0);
    let mut hit = T::Mask::splat(false);
    let mut active = t_near.lt(t_far);
    for _ in 0..=steps {
        if !active.any() {
            break;
        }
        let reached = active & inside.inside(ro.along(rd, t));
        count = T::select(active, count + one, count);
        hit = hit | reached;
        active = active & !reached;
        t = T::select(active, t + dt, t);
        active = active & t.le(t_far);
    }
    if hit.any() {
        let (mut a, mut b) = ((t - dt).max(t_near), t);
        let half = T::splat(0.5);
        for _ in 0..refine {
            let m = (a + b) * half;
            let is_in = inside.inside(ro.along(rd, m));
            b = T::select(hit & is_in, m, b);
            a = T::select(hit & !is_in, m, a);
        }
        t = T::select(hit, a, t);
    }
    March {
        hit,
        t,
        steps: count,
        glow: T::splat(0.0),
    }
}

/// Christensen's random sampling ("Rendering 3D fractals without a distance estimator",
/// 2011): sample the ray at `samples` pseudo-random distances in `span` = [t_near, t_far]; each
/// inside sample becomes the new far end, so later samples only look nearer. The closest
/// inside sample is refined by `refine` bisection steps against the farthest outside
/// sample before it, and the outside end of the bracket is returned. The samples are a
/// pure function of `seed` (one per pixel and sample).
pub fn brute_random(
    inside: impl Fn(glam::Vec3) -> bool,
    ro: glam::Vec3,
    rd: glam::Vec3,
    span: (f32, f32),
    samples: u32,
    refine: u32,
    seed: u32,
) -> March<f32> {
    let (t_near, t_far) = span;
    let mut far = t_far;
    let mut best: Option<f32> = None;
    let mut outside_before = t_near;
    for i in 0..samples {
        let t = t_near + (far - t_near) * crate::sample::Hash::new(seed, i).unit(0);
        if inside(ro + rd * t) {
            far = t;
            best = Some(t);
        } else if t > outside_before {
            outside_before = t;
        }
        // Outside samples beyond the current hit say nothing about the front.
        if best.is_some_and(|b| outside_before > b) {
            outside_before = t_near;
        }
    }
    let Some(mut b) = best else {
        return March {
            hit: false,
            t: t_far,
            steps: samples as f32,
            glow: 0.0,
        };
    };
    let mut a = outside_before;
    for _ in 0..refine {
        let m = 0.5 * (a + b);
        if inside(ro + rd * m) { b = m } else { a = m }
    }
    March {
        hit: true,
        t: a,
        steps: samples as f32,
        glow: 0.0,
    }
}

#[cfg(test)]
mod brute_tests {
    use super::*;
    use glam::Vec3;

    fn in_unit_sphere(p: V3<f32>) -> bool {
        p.dot(p) <= 1.0
    }

    #[test]
    fn fixed_steps_find_the_sphere_and_refine_to_its_surface() {
        let ro = V3::<f32>::splat(Vec3::new(0.0, 0.0, 3.0));
        let rd = V3::splat(Vec3::NEG_Z);
        let m = brute_march(&in_unit_sphere, ro, rd, 1.0, 5.0, 100, 20);
        assert!(m.hit && (m.t - 2.0).abs() < 1e-4, "t = {}", m.t);
        let beside = V3::<f32>::splat(Vec3::new(1.2, 0.0, 3.0));
        assert!(!brute_march(&in_unit_sphere, beside, rd, 1.0, 5.0, 100, 20).hit);
    }

    #[test]
    fn random_sampling_finds_the_front_surface_deterministically() {
        let inside = |p: Vec3| p.length_squared() <= 1.0;
        let m = brute_random(
            inside,
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::NEG_Z,
            (1.0, 5.0),
            200,
            30,
            7,
        );
        assert!(m.hit && (m.t - 2.0).abs() < 1e-3, "t = {}", m.t);
        let again = brute_random(
            inside,
            Vec3::new(0.0, 0.0, 3.0),
            Vec3::NEG_Z,
            (1.0, 5.0),
            200,
            30,
            7,
        );
        assert_eq!(m.t, again.t);
    }
}
