//! The path tracer (`render.mode = "path"`): packets of paths, one per lane, followed bounce
//! by bounce with the same marcher, normals and shadow rays as the direct renderer.
//!
//! At each surface a path samples every light (next-event estimation: a shadow ray towards a
//! point of the light, the sun's disc or a point light's ball), then continues in a direction
//! drawn from the material: the glossy lobe with probability F (Schlick's factor at the
//! incoming ray), else the cosine-weighted diffuse lobe. The background (the environment)
//! lights whatever the continued rays reach; it is not in the lights' list, so nothing is
//! counted twice. From the third bounce Russian roulette ends a path with probability
//! 1 − min(1, max throughput), and the survivors are scaled up to keep the mean.
//!
//! Units follow the direct renderer's: a light of radiance R makes a white diffuse surface
//! facing it R·cos θ bright (the diffuse BRDF albedo/π times the irradiance πR), so a
//! diffuse-only scene lit by one sun has the direct renderer's picture as its mean, and a
//! white surface in a uniform environment of 1 renders 1 (tested).
//!
//! Every decision draws from a four-dimensional Owen-scrambled Sobol sequence
//! ([`sobol4`]) indexed by the path's sample number, seeded by the pixel's index in the whole
//! image and by what the decision is (the camera, a bounce's direction, a light's point), so
//! a pixel is a pure function of the scene and its coordinates: the same bytes for any
//! thread count, tile or lane width.

use super::{Kernel, Lanes3, MAX_LANES, PixelValue, schlick, stopped, unpack};
use crate::lane::{Mask, Real, V3};
use crate::march::{sphere_exits, sphere_intervals, sphere_trace};
use crate::normal::estimate_normal;
use crate::packet::Lanes;
use crate::sample::{Hash, concentric, sobol4};
use crate::shade::ao::frame;
use crate::shade::hard_shadow;
use core::sync::atomic::AtomicBool;
use glam::Vec3;

/// The path tracer's settings, as prepared for the kernel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct PathSettings {
    /// The first sample index traced.
    pub first: u32,
    /// Paths per pixel.
    pub count: u32,
    /// Most surface interactions of a path.
    pub bounces: u32,
    /// The material's reflectance at normal incidence (Schlick's F₀); 0 for none.
    pub reflectance: f32,
    /// The glossy lobe's exponent n of cosⁿ about the mirror direction; +∞ for a mirror.
    pub exponent: f32,
}

impl PathSettings {
    /// The lobe exponent of `roughness` (0 a mirror): 2/r² − 2, the Blinn exponent of a
    /// Beckmann surface of that roughness.
    pub fn exponent_of(roughness: f32) -> f32 {
        if roughness > 0.0 {
            (2.0 / (roughness * roughness) - 2.0).max(0.0)
        } else {
            f32::INFINITY
        }
    }
}

/// Which of a path's decisions a Sobol set serves: its index among the pixel's sets.
#[derive(Clone, Copy)]
enum Draw {
    /// The image point and the lens point.
    Camera,
    /// The direction out of bounce `b`, the lobe and Russian roulette.
    Bounce(u32),
    /// Light `l`'s point at bounce `b`.
    Light(u32, u32),
    /// The environment map's direction at bounce `b`.
    Environment(u32),
}

impl Draw {
    fn set(self) -> u32 {
        match self {
            Draw::Camera => 0,
            Draw::Bounce(b) => 1 + b,
            Draw::Light(b, l) => 0x1000 + b * 64 + l,
            Draw::Environment(b) => 0x800 + b,
        }
    }
}

/// One path sample of every lane: its radiance, and the first hit's AOVs.
struct PathSample<T: Real> {
    color: V3<T>,
    depth: T,
    normal: V3<T>,
    steps: T,
    albedo: V3<T>,
}

impl Kernel {
    /// The pixels at (`px[k]`, `py[k]`) of the lanes, path traced: each the mean of the
    /// paths `first..first + count`; the AOVs (depth and steps of the first path, the mean
    /// normal and albedo of the first hits) written to `out[slot[k]]`.
    #[inline(always)]
    pub(super) fn path_pixels<T: Lanes>(
        &self,
        path: PathSettings,
        at: impl Fn(usize) -> (u32, u32),
        slot: impl Fn(usize) -> Option<usize>,
        out: &mut [PixelValue],
        stop: Option<&AtomicBool>,
    ) {
        let pixel = |k: usize| {
            let (x, y) = at(k);
            y.wrapping_mul(self.width).wrapping_add(x)
        };
        let zero = V3::splat(Vec3::ZERO);
        let (mut sum, mut normals, mut albedos) = (zero, zero, zero);
        let mut first = None;
        for s in path.first..path.first.saturating_add(path.count) {
            if stopped(stop) {
                return;
            }
            let u = |k: usize| sobol4(s, seed(pixel(k), Draw::Camera));
            let mut us = [[0.0f32; 4]; MAX_LANES];
            for (k, v) in us.iter_mut().enumerate().take(T::LANES) {
                *v = u(k);
            }
            let (ro, rd) = self.camera_rays::<T>(
                |k| (at(k).0 as f32 + us[k][0], at(k).1 as f32 + us[k][1]),
                |k| concentric(us[k][2], us[k][3]),
            );
            let traced = self.trace_path::<T>(path, ro, rd, s, &pixel);
            sum = sum + traced.color;
            normals = normals + traced.normal;
            albedos = albedos + traced.albedo;
            if first.is_none() {
                first = Some((unpack(traced.depth), unpack(traced.steps)));
            }
        }
        let Some((depth, steps)) = first else {
            return;
        };
        let inv = T::splat(1.0 / path.count.max(1) as f32);
        let (color, normal, albedo) = (
            Lanes3::of(sum * inv),
            Lanes3::of(normals * inv),
            Lanes3::of(albedos * inv),
        );
        for k in 0..T::LANES {
            if let Some(j) = slot(k) {
                out[j] = PixelValue {
                    color: color.at(k) * self.exposure,
                    depth: depth[k],
                    normal: normal.at(k),
                    steps: steps[k] as u32,
                    ao: 1.0,
                    albedo: albedo.at(k),
                };
            }
        }
    }

    /// Follows the paths of sample `s` from the camera rays `ro + t·rd`.
    #[inline(always)]
    fn trace_path<T: Lanes>(
        &self,
        path: PathSettings,
        mut ro: V3<T>,
        mut rd: V3<T>,
        s: u32,
        pixel: &impl Fn(usize) -> u32,
    ) -> PathSample<T> {
        let (zero, one) = (T::splat(0.0), T::splat(1.0));
        let black = V3::new(zero, zero, zero);
        let mut color = black;
        let mut throughput = V3::new(one, one, one);
        let mut alive = T::Mask::splat(true);
        let mut first = PathSample {
            color: black,
            depth: T::splat(f32::INFINITY),
            normal: black,
            steps: zero,
            albedo: black,
        };
        let reflectance = path.reflectance;
        // The density with which each lane's ray was drawn by the material (+∞ for the
        // camera's rays and a mirror's, which no light sample could have drawn), for the
        // multiple-importance weights of the environment that both find.
        let mut drawn = [f32::INFINITY; MAX_LANES];
        for bounce in 0..=path.bounces {
            let (near, far) = sphere_intervals(ro, rd, self.bound, self.max_distance);
            let far = T::select(alive, far, near);
            let m = sphere_trace(self, ro, rd, near, far, self.eps, &self.limits);
            // The segment's medium, then what the rays that left the scene see.
            let (keep, add) = self.medium_affine(&m);
            let environment = self.background_lanes(rd);
            let missed = alive & !m.hit;
            let environment = match &self.environment {
                Some(env) if bounce > 0 && missed.any() => {
                    // The power heuristic against the environment's own samples.
                    let d = Lanes3::of(rd);
                    let w = T::from_lanes(|k| {
                        let b = drawn[k];
                        if !b.is_finite() || !missed.lane(k) {
                            return 1.0;
                        }
                        let e = env.pdf(d.at(k));
                        b * b / (b * b + e * e)
                    });
                    environment * w
                }
                _ => environment,
            };
            let seen = V3::select(missed, environment * keep, black) + add;
            color = V3::select(alive, color + mul3(throughput, seen), color);
            let hits = alive & m.hit;
            if bounce == 0 {
                first.depth = T::select(m.hit, m.t, first.depth);
                first.steps = m.steps;
                first.albedo = V3::select(m.hit, first.albedo, environment);
            }
            if bounce == path.bounces || !hits.any() {
                break;
            }
            throughput = throughput * keep;
            let p = ro.along(rd, m.t);
            let eps = self.eps.at(m.t);
            let n = estimate_normal(self, p, eps, self.normal);
            let albedo = self.albedo_at(&m, p);
            if bounce == 0 {
                first.normal = V3::select(m.hit, n, black);
                first.albedo = V3::select(m.hit, albedo, first.albedo);
            }
            let f = if reflectance > 0.0 {
                T::select(hits, schlick(n, rd, reflectance), zero)
            } else {
                zero
            };
            let mirror = rd - n * (T::splat(2.0) * rd.dot(n));
            // Next-event estimation: every light, through its shadow ray.
            for (l, light) in self.lights.iter().enumerate() {
                let draw = Draw::Light(bounce, l as u32);
                let (dir, dist) = self.light_sample::<T>(light, p, s, draw, pixel);
                let cos = n.dot(dir);
                let facing = hits & cos.gt(zero);
                if !facing.any() {
                    continue;
                }
                let visible = if self.shadows {
                    let t_max = sphere_exits(p, dir, self.bound)
                        .min(dist)
                        .min(T::splat(self.max_distance));
                    hard_shadow(self, p, dir, t_max, eps, self.limits.max_steps, facing)
                } else {
                    T::select(facing, one, zero)
                };
                let lit = facing & visible.gt(zero);
                if !lit.any() {
                    continue;
                }
                // (1 − F)·albedo·cos θ + F·(n + 2)/2·cosⁿ α·cos θ, α from the mirror
                // direction (nothing from a mirror: a light is a point of it).
                let diffuse = albedo * ((one - f) * cos);
                let glossy = if reflectance > 0.0 && path.exponent.is_finite() {
                    let (a, e) = (unpack(mirror.dot(dir)), path.exponent);
                    let lobe = T::from_lanes(|k| a[k].max(0.0).powf(e));
                    f * T::splat(0.5 * (e + 2.0)) * lobe * cos
                } else {
                    zero
                };
                let r = V3::splat(light.radiance) * visible;
                let add = V3::new(
                    r.x * (diffuse.x + glossy),
                    r.y * (diffuse.y + glossy),
                    r.z * (diffuse.z + glossy),
                );
                color = V3::select(lit, color + mul3(throughput, add), color);
            }
            let (nl, ml, fl, al, tl) = (
                Lanes3::of(n),
                Lanes3::of(mirror),
                unpack(f),
                Lanes3::of(albedo),
                Lanes3::of(throughput),
            );
            // Next-event estimation of the environment map: a direction drawn by its
            // luminance, weighted against the material's own draws.
            if let Some(env) = &self.environment {
                let mut dirs = [Vec3::Y; MAX_LANES];
                let mut gain = [Vec3::ZERO; MAX_LANES];
                for k in 0..T::LANES {
                    if !hits.lane(k) {
                        continue;
                    }
                    let u = sobol4(s, seed(pixel(k), Draw::Environment(bounce)));
                    let Some((d, l, pdf_e)) = env.sample(u[0], u[1]) else {
                        continue;
                    };
                    let lobes = Lobes {
                        n: nl.at(k),
                        mirror: ml.at(k),
                        f: fl[k],
                        albedo: al.at(k),
                        exponent: path.exponent,
                    };
                    let (f_cos, pdf_b) = lobes.eval(d);
                    if pdf_e > 0.0 && f_cos.max_element() > 0.0 {
                        let w = pdf_e / (pdf_e * pdf_e + pdf_b * pdf_b);
                        (dirs[k], gain[k]) = (d, l * f_cos * w);
                    }
                }
                let dir = Lanes3::from_fn(T::LANES, |k| dirs[k]).packed::<T>();
                let g = Lanes3::from_fn(T::LANES, |k| gain[k]).packed::<T>();
                let toward = hits & (g.x + g.y + g.z).gt(zero);
                if toward.any() {
                    let t_max = sphere_exits(p, dir, self.bound).min(T::splat(self.max_distance));
                    let open = hard_shadow(self, p, dir, t_max, eps, self.limits.max_steps, toward);
                    let lit = toward & open.gt(zero);
                    color = V3::select(lit, color + mul3(throughput, g * open), color);
                }
            }
            // The next direction, drawn per lane from the material.
            let mut dirs = [Vec3::Z; MAX_LANES];
            let mut weights = [Vec3::ZERO; MAX_LANES];
            for k in 0..T::LANES {
                if !hits.lane(k) {
                    continue;
                }
                let u = sobol4(s, seed(pixel(k), Draw::Bounce(bounce)));
                let lobes = Lobes {
                    n: nl.at(k),
                    mirror: ml.at(k),
                    f: fl[k],
                    albedo: al.at(k),
                    exponent: path.exponent,
                };
                let (d, mut w, pdf) = lobes.scatter(u);
                drawn[k] = pdf;
                if bounce >= 2 {
                    let q = (tl.at(k) * w).max_element().clamp(0.05, 1.0);
                    w = if u[3] < q { w / q } else { Vec3::ZERO };
                }
                (dirs[k], weights[k]) = (d, w);
            }
            let w = Lanes3::from_fn(T::LANES, |k| weights[k]).packed::<T>();
            throughput = mul3(throughput, w);
            alive = hits & (w.x + w.y + w.z).gt(zero);
            if !alive.any() {
                break;
            }
            ro = p.along(n, T::splat(2.0) * eps);
            rd = Lanes3::from_fn(T::LANES, |k| dirs[k]).packed();
        }
        first.color = color;
        first
    }

    /// A direction from the points `p` towards a point of `light` for the path sample `s`,
    /// and the distance there (+∞ for a directional light): within the sun's disc of its
    /// angular radius, or within a point light's ball of its radius.
    #[inline(always)]
    fn light_sample<T: Lanes>(
        &self,
        light: &super::PreparedLight,
        p: V3<T>,
        s: u32,
        draw: Draw,
        pixel: &impl Fn(usize) -> u32,
    ) -> (V3<T>, T) {
        let mut us = [[0.0f32; 4]; MAX_LANES];
        if light.radius > 0.0 {
            for (k, u) in us.iter_mut().enumerate().take(T::LANES) {
                *u = sobol4(s, seed(pixel(k), draw));
            }
        }
        let one = T::splat(1.0);
        match light.emitter {
            super::Emitter::Directional(l) => {
                if light.radius <= 0.0 {
                    return (V3::splat(l), T::splat(f32::INFINITY));
                }
                let (t, b) = frame(l);
                let cos_max = light.radius.cos();
                let d = Lanes3::from_fn(T::LANES, |k| {
                    let [u0, u1, ..] = us[k];
                    let c = 1.0 - u0 * (1.0 - cos_max);
                    let r = (1.0 - c * c).max(0.0).sqrt();
                    let (sn, cs) = (core::f32::consts::TAU * u1).sin_cos();
                    (t * (r * cs) + b * (r * sn) + l * c).normalize()
                });
                (d.packed(), T::splat(f32::INFINITY))
            }
            super::Emitter::Point(pos) => {
                let target = if light.radius > 0.0 {
                    Lanes3::from_fn(T::LANES, |k| pos + ball_point(us[k]) * light.radius).packed()
                } else {
                    V3::splat(pos)
                };
                let to = target - p;
                let d = to.length();
                (to * (one / d.max(T::splat(1e-12))), d)
            }
        }
    }
}

/// Componentwise product of two colours in lanes.
#[inline(always)]
fn mul3<T: Real>(a: V3<T>, b: V3<T>) -> V3<T> {
    V3::new(a.x * b.x, a.y * b.y, a.z * b.z)
}

/// The seed of a pixel's Sobol set for `draw`.
#[inline(always)]
fn seed(pixel: u32, draw: Draw) -> u32 {
    Hash::new(pixel, 0x7a7e_0000 ^ draw.set()).bits()
}

/// A point of the unit ball from three uniform numbers (radius ∛u₀, direction from u₁, u₂).
fn ball_point(u: [f32; 4]) -> Vec3 {
    let r = u[0].cbrt();
    let z = 1.0 - 2.0 * u[1];
    let s = (1.0 - z * z).max(0.0).sqrt();
    let (sn, cs) = (core::f32::consts::TAU * u[2]).sin_cos();
    Vec3::new(s * cs, s * sn, z) * r
}

/// A surface point's material as the path tracer samples it: the glossy lobe (chosen with
/// probability `f`, Schlick's factor at the incoming ray) about the `mirror` direction, a
/// mirror for an infinite `exponent`, and the diffuse lobe of `albedo`, about unit normal
/// `n`.
struct Lobes {
    n: Vec3,
    mirror: Vec3,
    f: f32,
    albedo: Vec3,
    exponent: f32,
}

impl Lobes {
    /// The BRDF times cos θ towards unit direction `d` (physical units: the diffuse BRDF is
    /// albedo/π), and the density per steradian with which [`scatter`](Self::scatter) draws
    /// `d` (the mirror's share left out: no other sample finds a mirror direction).
    fn eval(&self, d: Vec3) -> (Vec3, f32) {
        let cos = self.n.dot(d);
        if cos <= 0.0 {
            return (Vec3::ZERO, 0.0);
        }
        let inv_pi = core::f32::consts::FRAC_1_PI;
        let mut f_cos = self.albedo * ((1.0 - self.f) * cos * inv_pi);
        let mut pdf = (1.0 - self.f) * cos * inv_pi;
        if self.f > 0.0 && self.exponent.is_finite() {
            let e = self.exponent;
            let lobe = self.mirror.dot(d).max(0.0).powf(e) * (0.5 * inv_pi);
            f_cos += Vec3::splat(self.f * (e + 2.0) * lobe * cos);
            pdf += self.f * (e + 1.0) * lobe;
        }
        (f_cos, pdf)
    }

    /// The direction a path leaves in, drawn from uniform numbers `u`, the weight it carries
    /// (BRDF × cos θ / density, for the lobe drawn), and the density of drawing it (+∞ for
    /// the mirror): the glossy lobe with probability `f` (a direction below the surface
    /// weighs nothing), else the diffuse lobe, cosine-weighted, whose weight is the albedo.
    fn scatter(&self, u: [f32; 4]) -> (Vec3, Vec3, f32) {
        let (n, exponent) = (self.n, self.exponent);
        let (u0, u1) = (u[0], u[1]);
        let (sn, cs) = (core::f32::consts::TAU * u1).sin_cos();
        if u[2] < self.f {
            if !exponent.is_finite() {
                return (self.mirror, Vec3::ONE, f32::INFINITY);
            }
            // cos α = u₀^(1/(n+1)): the density (n + 1)/(2π)·cosⁿ α about the mirror
            // direction.
            let c = u0.powf(1.0 / (exponent + 1.0));
            let r = (1.0 - c * c).max(0.0).sqrt();
            let (t, b) = frame(self.mirror);
            let d = (t * (r * cs) + b * (r * sn) + self.mirror * c).normalize();
            let cos = d.dot(n);
            if cos <= 0.0 {
                return (d, Vec3::ZERO, 0.0);
            }
            let w = Vec3::splat((exponent + 2.0) / (exponent + 1.0) * cos);
            return (d, w, self.eval(d).1);
        }
        // Malley's method: a point of the disc lifted onto the hemisphere.
        let r = u0.sqrt();
        let (t, b) = frame(n);
        let d = t * (r * cs) + b * (r * sn) + n * (1.0 - u0).max(0.0).sqrt();
        (d, self.albedo, self.eval(d).1)
    }
}
