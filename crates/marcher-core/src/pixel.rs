//! The per-pixel kernel: a pixel's colour and AOVs as a pure function of the scene and the
//! pixel's coordinates. Everything the kernel needs is prepared once in [`Kernel::new`];
//! [`Kernel::pixel`] allocates nothing.

use crate::camera::Camera;
use crate::fractal::Fractal;
use crate::lane::V3;
use crate::march::{Epsilon, MarchLimits, sphere_interval, sphere_trace};
use crate::normal::{NormalMethod, estimate_normal};
use crate::sample::grid_offset;
use crate::scene::{EpsilonMode, LightKind, Scene, SpecularModel};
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
        }
    }

    /// Pixel (`px`, `py`), counted from the top-left: the mean of its N×N samples; the AOVs
    /// come from the sample nearest the pixel centre.
    pub fn pixel(&self, px: u32, py: u32) -> PixelValue {
        let n = self.samples;
        let middle = (n / 2) * n + n / 2;
        let mut sum = Vec3::ZERO;
        let mut aov = None;
        for i in 0..n * n {
            let (dx, dy) = grid_offset(i, n);
            let s = self.trace(self.camera.direction(px as f32 + dx, py as f32 + dy));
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

    /// Traces one camera ray along unit direction `rd`.
    pub fn trace(&self, rd: Vec3) -> PixelValue {
        let ro = self.camera.eye;
        let miss = |steps| PixelValue {
            color: self.background(rd),
            depth: f32::INFINITY,
            normal: Vec3::ZERO,
            steps,
        };
        let Some((t_near, t_exit)) = sphere_interval(ro, rd, self.bound) else {
            return miss(0);
        };
        let de = |p: V3<f32>| self.fractal.de(p, &mut ());
        let t_far = t_exit.min(self.max_distance);
        let m = sphere_trace(
            de,
            V3::splat(ro),
            V3::splat(rd),
            t_near,
            t_far,
            self.eps,
            &self.limits,
        );
        let steps = m.steps as u32;
        if !m.hit {
            return miss(steps);
        }
        let p = ro + rd * m.t;
        let eps = self.eps.at(m.t);
        let de_at = |q: Vec3| self.fractal.de_at(q);
        let de_p = match self.normal {
            NormalMethod::Forward => de_at(p),
            NormalMethod::Central => 0.0,
        };
        let n = estimate_normal(de_at, p, de_p, eps, self.normal);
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
        let de = |q: Vec3| self.fractal.de_at(q);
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
                let t_max = exit.min(dist);
                if light.radius > 0.0 {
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
