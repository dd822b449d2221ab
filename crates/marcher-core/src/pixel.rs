//! The per-pixel kernel: a pixel's colour and AOVs as a pure function of the scene and the
//! pixel's coordinates. Everything the kernel needs is prepared once in [`Kernel::new`];
//! [`Kernel::pixel`] allocates nothing.

use crate::camera::Camera;
use crate::fractal::{Fractal, PlaneView};
use crate::lane::{Real, V3};
use crate::march::{
    Epsilon, March, MarchLimits, brute_march, brute_random, sphere_interval, sphere_trace,
};
use crate::normal::{NormalMethod, estimate_normal};
use crate::sample::grid_offset;
use crate::scene::{EpsilonMode, LightKind, MarchMethod, Scene, SpecularModel};
use crate::shade::{TrapColoring, hard_shadow, phong, soft_shadow};
use glam::Vec3;

/// One pixel's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelValue {
    /// Mean colour of the pixel's samples, linear light.
    pub color: Vec3,
    /// Distance along the ray to the surface; +∞ where the ray missed.
    pub depth: f32,
    /// Unit surface normal (zero where the ray missed).
    pub normal: Vec3,
    /// Marching steps the ray took.
    pub steps: u32,
}

#[derive(Clone, Copy, Debug)]
enum Emitter {
    /// Unit direction towards the light.
    Directional(Vec3),
    Point(Vec3),
}

#[derive(Clone, Copy, Debug)]
struct PreparedLight {
    emitter: Emitter,
    radiance: Vec3,
    /// Scene units for point lights, radians for directional ones.
    radius: f32,
}

/// A scene prepared for rendering at its image size.
#[derive(Clone, Debug)]
pub struct Kernel {
    camera: Camera,
    fractal: Fractal,
    bound: f32,
    eps: Epsilon,
    limits: MarchLimits,
    method: MarchMethod,
    brute_steps: u32,
    max_distance: f32,
    normal: NormalMethod,
    ambient: Vec3,
    diffuse: Vec3,
    specular: Vec3,
    exponent: f32,
    model: SpecularModel,
    lights: Vec<PreparedLight>,
    shadows: bool,
    /// ln of the per-channel attenuation; `None` when nothing is attenuated.
    ln_attenuation: Option<Vec3>,
    background: Vec3,
    background_top: Option<Vec3>,
    samples: u32,
    trap: Option<TrapColoring>,
    /// The view of a formula of the complex plane, drawn instead of marching.
    plane: Option<PlaneView>,
    /// The clipping half-space n·p ≤ d as (unit n, d).
    clip: Option<(Vec3, f32)>,
    width: u32,
    height: u32,
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

impl Kernel {
    /// Prepares `scene` (assumed valid, see `marcher-scene`) for rendering.
    pub fn new(scene: &Scene) -> Self {
        let img = &scene.image;
        let cam = &scene.camera;
        let camera = Camera::new(
            v3(cam.eye),
            v3(cam.target),
            v3(cam.up),
            cam.fov_y_deg as f32,
            img.width,
            img.height,
            cam.pixel_origin,
        );
        let m = &scene.march;
        let eps = match m.epsilon_mode {
            EpsilonMode::Pixel => Epsilon {
                base: 0.0,
                per_t: m.epsilon as f32 * camera.pixel_angle(),
            },
            EpsilonMode::Absolute => Epsilon {
                base: m.epsilon as f32,
                per_t: 0.0,
            },
        };
        let lights = scene
            .lights
            .iter()
            .map(|l| PreparedLight {
                emitter: match l.kind {
                    LightKind::Directional => Emitter::Directional(
                        v3(l.direction
                            .unwrap_or(crate::scene::Light::DEFAULT_DIRECTION))
                        .normalize_or(Vec3::Y),
                    ),
                    LightKind::Point => Emitter::Point(v3(l
                        .position
                        .unwrap_or(crate::scene::Light::DEFAULT_POSITION))),
                },
                radiance: v3(l.color) * l.intensity as f32,
                radius: match l.kind {
                    LightKind::Directional => (l.radius as f32).to_radians(),
                    LightKind::Point => l.radius as f32,
                },
            })
            .collect();
        let att = v3(scene.lighting.attenuation);
        let mat = &scene.material;
        Kernel {
            camera,
            bound: scene.fractal.bounding_radius(),
            fractal: scene.fractal.clone(),
            eps,
            limits: MarchLimits {
                max_steps: m.max_steps,
                step_scale: m.step_scale as f32,
                refine_steps: m.refine_steps,
            },
            method: m.method,
            brute_steps: m.brute_steps.max(1),
            max_distance: m.max_distance as f32,
            normal: m.normal,
            ambient: v3(mat.ambient),
            diffuse: v3(mat.diffuse),
            specular: v3(mat.specular),
            exponent: mat.exponent as f32,
            model: mat.specular_model,
            lights,
            shadows: scene.lighting.shadows,
            ln_attenuation: (att != Vec3::ONE)
                .then(|| att.max(Vec3::splat(1e-6)).min(Vec3::ONE).ln()),
            background: v3(scene.background.color),
            background_top: scene.background.top.map(v3),
            samples: img.samples.max(1),
            trap: TrapColoring::new(&scene.orbit_trap),
            plane: scene.fractal.plane(),
            clip: scene.clip.enabled.then(|| {
                let n = v3(scene.clip.normal);
                let len = n.length().max(1e-12);
                (n / len, scene.clip.offset as f32)
            }),
            width: img.width,
            height: img.height,
        }
    }

    /// The distance estimate of the fractal cut by the clipping half-space.
    #[inline]
    fn de<T: Real>(&self, p: V3<T>) -> T {
        let d = self.fractal.de(p, &mut ());
        match self.clip {
            None => d,
            Some((n, offset)) => d.max(V3::splat(n).dot(p) - T::splat(offset)),
        }
    }

    /// The scalar distance estimate of the (clipped) fractal.
    #[inline]
    fn de_at(&self, q: Vec3) -> f32 {
        self.de(V3::<f32>::splat(q))
    }

    /// The inside test of the fractal cut by the clipping half-space.
    #[inline]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let inside = self.fractal.inside(p);
        match self.clip {
            None => inside,
            Some((n, offset)) => inside & V3::splat(n).dot(p).le(T::splat(offset)),
        }
    }

    /// Pixel (`px`, `py`), counted from the top-left: the mean of its N×N samples; the AOVs
    /// come from the sample nearest the pixel centre.
    pub fn pixel(&self, px: u32, py: u32) -> PixelValue {
        if let Some(view) = self.plane {
            return self.plane_pixel(view, px, py);
        }
        let n = self.samples;
        let middle = (n / 2) * n + n / 2;
        let mut sum = Vec3::ZERO;
        let mut aov = None;
        for i in 0..n * n {
            let (dx, dy) = grid_offset(i, n);
            let seed = (py * self.width + px).wrapping_mul(n * n).wrapping_add(i);
            let (x, y) = (px as f32 + dx, py as f32 + dy);
            let s = self.trace(x, y, seed);
            sum += s.color;
            if i == middle {
                aov = Some(s);
            }
        }
        let aov = aov.expect("the middle sample exists");
        PixelValue {
            color: sum / (n * n) as f32,
            ..aov
        }
    }

    /// Pixel (`px`, `py`) of a formula of the complex plane: the mean colour of its N×N
    /// samples; depth 0 where the centre sample lies in the set, +∞ where it escaped.
    fn plane_pixel(&self, view: PlaneView, px: u32, py: u32) -> PixelValue {
        let n = self.samples;
        let middle = (n / 2) * n + n / 2;
        let scale = view.width as f64 / self.width as f64;
        let (half_w, half_h) = (0.5 * self.width as f64, 0.5 * self.height as f64);
        let mut sum = Vec3::ZERO;
        let mut inside_at_centre = false;
        for i in 0..n * n {
            let (dx, dy) = grid_offset(i, n);
            let x = view.center[0] as f64 + (px as f64 + dx as f64 - half_w) * scale;
            let y = view.center[1] as f64 - (py as f64 + dy as f64 - half_h) * scale;
            let (color, inside) = self.fractal.plane_color(x, y, scale);
            sum += color;
            if i == middle {
                inside_at_centre = inside;
            }
        }
        PixelValue {
            color: sum / (n * n) as f32,
            depth: if inside_at_centre { 0.0 } else { f32::INFINITY },
            normal: Vec3::ZERO,
            steps: 0,
        }
    }

    /// Finds where the camera ray `ro + t·rd` meets the surface, by the scene's method;
    /// `seed` drives random sampling.
    fn find_surface(&self, ro: Vec3, rd: Vec3, seed: u32) -> Option<March<f32>> {
        let (t_near, t_exit) = sphere_interval(ro, rd, self.bound)?;
        let t_far = t_exit.min(self.max_distance);
        let inside = |p: V3<f32>| self.inside(p);
        let refine = self.limits.refine_steps.max(16);
        Some(match self.method {
            MarchMethod::Sphere => {
                let de = |p: V3<f32>| self.de(p);
                sphere_trace(
                    de,
                    V3::splat(ro),
                    V3::splat(rd),
                    t_near,
                    t_far,
                    self.eps,
                    &self.limits,
                )
            }
            MarchMethod::Brute => brute_march(
                inside,
                V3::splat(ro),
                V3::splat(rd),
                t_near,
                t_far,
                self.brute_steps,
                refine,
            ),
            MarchMethod::BruteRandom => {
                let inside = |p: Vec3| inside(V3::splat(p));
                brute_random(
                    inside,
                    ro,
                    rd,
                    (t_near, t_far),
                    self.brute_steps,
                    refine,
                    seed,
                )
            }
        })
    }

    /// The normal at `p` without a distance estimate, from neighbouring depths (the paper's
    /// first method): the cross product of the surface points seen through rays one pixel
    /// to either side and above and below — central differences where both neighbours hit,
    /// one-sided ones at silhouettes, facing the eye.
    fn normal_from_depths(&self, x: f32, y: f32, p: Vec3, rd: Vec3, seed: u32) -> Vec3 {
        let ro = self.camera.eye;
        let near = |dx: f32, dy: f32| {
            let d = self.camera.direction(x + dx, y + dy);
            let m = self.find_surface(ro, d, seed)?;
            m.hit.then(|| ro + d * m.t)
        };
        let span = |a: Option<Vec3>, b: Option<Vec3>| match (a, b) {
            (Some(a), Some(b)) => Some(b - a),
            (Some(a), None) => Some(p - a),
            (None, Some(b)) => Some(b - p),
            (None, None) => None,
        };
        let across = span(near(-1.0, 0.0), near(1.0, 0.0));
        let down = span(near(0.0, -1.0), near(0.0, 1.0));
        match (across, down) {
            (Some(a), Some(b)) => {
                let n = a.cross(b).normalize_or(-rd);
                if n.dot(rd) > 0.0 { -n } else { n }
            }
            _ => -rd,
        }
    }

    /// The unit direction of the camera ray through image point (`x`, `y`).
    pub fn direction(&self, x: f32, y: f32) -> Vec3 {
        self.camera.direction(x, y)
    }

    /// Traces the camera ray through image point (`x`, `y`) (pixels from the top-left).
    pub fn trace(&self, x: f32, y: f32, seed: u32) -> PixelValue {
        let rd = self.camera.direction(x, y);
        let ro = self.camera.eye;
        let miss = |steps| PixelValue {
            color: self.background(rd),
            depth: f32::INFINITY,
            normal: Vec3::ZERO,
            steps,
        };
        let Some(m) = self.find_surface(ro, rd, seed) else {
            return miss(0);
        };
        let steps = m.steps as u32;
        if !m.hit {
            return miss(steps);
        }
        let p = ro + rd * m.t;
        let eps = self.eps.at(m.t);
        let de_at = |q: Vec3| self.de_at(q);
        let de_p = match self.normal {
            NormalMethod::Forward => de_at(p),
            NormalMethod::Central => 0.0,
        };
        let n = match self.method {
            MarchMethod::Sphere => estimate_normal(de_at, p, de_p, eps, self.normal),
            MarchMethod::Brute | MarchMethod::BruteRandom => {
                self.normal_from_depths(x, y, p, rd, seed)
            }
        };
        let diffuse = match &self.trap {
            None => self.diffuse,
            Some(coloring) => {
                let mut trap = coloring.recorder();
                self.fractal.de(V3::<f32>::splat(p), &mut trap);
                coloring.diffuse(&trap, self.diffuse)
            }
        };
        let mut color = self.shade(p, n, rd, eps, diffuse);
        if let Some(ln_a) = self.ln_attenuation {
            color *= (ln_a * m.t).exp();
        }
        PixelValue {
            color,
            depth: m.t,
            normal: n,
            steps,
        }
    }

    fn background(&self, rd: Vec3) -> Vec3 {
        match self.background_top {
            None => self.background,
            Some(top) => self
                .background
                .lerp(top, 0.5 * (1.0 + rd.dot(self.camera.up()))),
        }
    }

    /// Phong shading of surface point `p` with normal `n` and diffuse colour `diffuse`, seen
    /// along `rd`.
    fn shade(&self, p: Vec3, n: Vec3, rd: Vec3, eps: f32, diffuse: Vec3) -> Vec3 {
        let de = |q: Vec3| self.de_at(q);
        let v = -rd;
        let mut color = self.ambient;
        for light in &self.lights {
            let (l, dist) = match light.emitter {
                Emitter::Directional(l) => (l, f32::INFINITY),
                Emitter::Point(pos) => {
                    let to = pos - p;
                    let d = to.length();
                    (to / d.max(1e-12), d)
                }
            };
            if n.dot(l) <= 0.0 {
                continue; // facing away: unlit, and its shadow ray would start inside.
            }
            let mut radiance = light.radiance;
            if let (Some(ln_a), true) = (self.ln_attenuation, dist.is_finite()) {
                radiance *= (ln_a * dist).exp();
            }
            let visible = if self.shadows {
                let exit = sphere_interval(p, l, self.bound).map_or(0.0, |(_, t1)| t1);
                let t_max = exit.min(dist).min(self.max_distance);
                if self.method != MarchMethod::Sphere {
                    // Without a DE: the same fixed stepping with the inside test, hard-edged.
                    let inside = |q: V3<f32>| self.inside(q);
                    let dt = t_max / self.brute_steps as f32;
                    let (ro, rl) = (V3::splat(p), V3::splat(l));
                    let m = brute_march(inside, ro, rl, dt, t_max, self.brute_steps, 0);
                    if m.hit { 0.0 } else { 1.0 }
                } else if light.radius > 0.0 {
                    let angle = match light.emitter {
                        Emitter::Directional(_) => light.radius,
                        Emitter::Point(_) => (light.radius / dist.max(1e-6)).atan(),
                    };
                    soft_shadow(de, p, l, t_max, eps, angle, self.limits.max_steps)
                } else {
                    hard_shadow(de, p, l, t_max, eps, self.limits.max_steps)
                }
            } else {
                1.0
            };
            if visible > 0.0 {
                let reflected = phong(n, l, v, diffuse, self.specular, self.exponent, self.model);
                color += radiance * visible * reflected;
            }
        }
        color
    }
}
