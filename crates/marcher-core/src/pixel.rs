//! The per-pixel kernel: a pixel's colour and AOVs as a pure function of the scene and the
//! pixel's coordinates. Everything the kernel needs is prepared once in [`Kernel::new`];
//! [`Kernel::pixels`] allocates nothing.
//!
//! One source serves every lane width: [`Kernel::pixels`] traces a tile of `T::LANES`
//! neighbouring pixels at once — camera rays, marching, refinement, normals, shadow rays,
//! Phong and the colour sums over lanes with masks; only what has no lane form (orbit
//! traps, a gradient background, attenuation, a fractional exponent, marching without a
//! DE's normals) runs lane by lane in scalar code. With `T = f32` it is the scalar
//! reference; with the `simd` packets the SIMD engine; all give the same bits (tested).

use crate::camera::{Camera, CameraF64};
use crate::environment::Environment;
use crate::fractal::{Fractal, PlaneView};
use crate::lane::{Field, Mask, Real, Solid, V3};
use crate::march::{
    Epsilon, March, MarchLimits, brute_march, brute_random, sphere_exits, sphere_interval,
    sphere_intervals, sphere_trace,
};
use crate::normal::{NormalMethod, estimate_normal};
use crate::packet::{Lanes, MAX_LANES};
use crate::sample::{disc_point, grid_offset};
use crate::scene::{
    EpsilonMode, LightKind, MarchMethod, OcclusionMode, Precision, RenderMode, Scene, SpecularModel,
};
use crate::shade::ao::{hemisphere_direction, occlusion_de, occlusion_rays};
use crate::shade::fog::{fog_share, through_fog};
use crate::shade::glow::add_glow;
use crate::shade::{TrapColoring, hard_shadow, phong, phong_lanes, soft_shadow};
use core::sync::atomic::AtomicBool;
use glam::{DVec3, Vec3};

mod path;
use path::PathSettings;

/// Whether `stop` is set.
#[inline(always)]
pub(crate) fn stopped(stop: Option<&AtomicBool>) -> bool {
    stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
}

/// One pixel's result.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PixelValue {
    /// Mean colour of the pixel's samples, linear light.
    pub color: Vec3,
    /// Distance along the ray to the surface; +∞ where the ray missed.
    pub depth: f32,
    /// Unit surface normal (zero where the ray missed).
    pub normal: Vec3,
    /// Marching steps the ray took.
    pub steps: u32,
    /// What ambient occlusion left of the ambient light: 1 open (and where the ray missed,
    /// or occlusion is off), 0 closed in.
    pub ao: f32,
    /// The surface's diffuse colour (the orbit trap's, where it colours); the background
    /// where the ray missed.
    pub albedo: Vec3,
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

/// A rectangle of pixels traced together: `w`×`h` pixels from (`x0`, `y0`), laid over the
/// lanes `cols` to a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    /// Left column.
    pub x0: u32,
    /// Top row.
    pub y0: u32,
    /// Lanes per row of the lane grid.
    pub cols: u32,
    /// Pixels across (at most `cols`).
    pub w: u32,
    /// Pixels down.
    pub h: u32,
}

impl Tile {
    /// The single pixel (`x`, `y`).
    pub fn single(x: u32, y: u32) -> Tile {
        Tile {
            x0: x,
            y0: y,
            cols: 1,
            w: 1,
            h: 1,
        }
    }
}

/// The hit points of a packet: where, the normal there, the hit threshold and the rays'
/// directions, with the normals' lanes unpacked for the per-lane work.
#[derive(Clone, Copy)]
struct Hit<T: Real> {
    p: V3<T>,
    n: V3<T>,
    eps: T,
    /// The rays' directions.
    rd: V3<T>,
}

/// The hit lanes of a march, shaded: their colour before the medium, and what the AOVs and
/// the reflections need.
struct Shaded<T: Real> {
    color: V3<T>,
    n: V3<T>,
    albedo: V3<T>,
    /// What ambient occlusion left; `None` when it is off.
    open: Option<T>,
    at: Hit<T>,
}

/// Schlick's Fresnel factor F₀ + (1 − F₀)(1 − cos θ)⁵ for rays `d` meeting the surface of
/// normal `n`, per lane.
#[inline(always)]
fn schlick<T: Real>(n: V3<T>, d: V3<T>, f0: f32) -> T {
    let one = T::splat(1.0);
    let c = (-n.dot(d)).clamp(T::splat(0.0), one);
    let m = one - c;
    let m5 = m * m * m * m * m;
    m5.mul_add(T::splat(1.0 - f0), T::splat(f0))
}

/// One sample of every lane of a packet: its colour and AOVs, still in lanes.
#[derive(Clone, Copy)]
struct Traced<T: Real> {
    color: V3<T>,
    /// +∞ where the ray missed.
    depth: T,
    /// Zero where the ray missed.
    normal: V3<T>,
    steps: T,
    /// 1 where the ray missed.
    ao: T,
    /// The background where the ray missed.
    albedo: V3<T>,
}

/// Ambient occlusion as prepared for the kernel.
#[derive(Clone, Copy, Debug)]
struct Occlusion {
    mode: OcclusionMode,
    samples: u32,
    step: f32,
    length: f32,
    /// The material's strength.
    strength: f32,
}

/// The medium between the eye and the surface: glow and fog, as prepared for the kernel.
#[derive(Clone, Copy, Debug)]
struct Medium {
    /// Intensity × colour of a full glow; `None` when off.
    glow: Option<(f32, Vec3)>,
    /// (density, colour, start); `None` when off.
    fog: Option<(f32, Vec3, f32)>,
}

/// A scene prepared for rendering at its image size.
#[derive(Clone, Debug)]
pub struct Kernel {
    camera: Camera,
    /// The camera in f64, for `precision = "f64"`.
    camera_f64: CameraF64,
    precision: Precision,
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
    /// The environment map, which replaces the colour and the gradient.
    environment: Option<Environment>,
    /// How strongly the background lights the surfaces; 0 when it does not.
    sky_light: f32,
    occlusion: Occlusion,
    medium: Medium,
    /// 2^exposure.
    exposure: f32,
    /// The thin lens: (radius, distance of the plane in focus); `None` for a pinhole.
    lens: Option<(f32, f32)>,
    /// Mirror reflections: (the material's reflectance F₀, the bounce limit); `None` off.
    reflection: Option<(f32, u32)>,
    /// The path tracer's settings; `None` for direct lighting.
    path: Option<PathSettings>,
    samples: u32,
    trap: Option<TrapColoring>,
    /// The view of a formula of the complex plane, drawn instead of marching.
    plane: Option<PlaneView>,
    /// The clipping half-space n·p ≤ d as (unit n, d).
    clip: Option<(Vec3, f32)>,
    /// The same in f64, for `precision = "f64"`.
    clip_f64: Option<(DVec3, f64)>,
    width: u32,
    height: u32,
}

/// The sphere the rays are traced in: the fractal's bounding sphere, widened with the glow
/// on by five shell widths at the far side of the sphere, so that the glow's halo (e^(−5)
/// of a step's worth at that distance) does not end at the bounding sphere's edge.
fn glow_bound(scene: &Scene, camera: &Camera) -> f32 {
    let bound = scene.fractal.bounding_radius();
    if scene.glow.intensity <= 0.0 {
        return bound;
    }
    let far = camera.eye.length() + bound;
    bound + 5.0 * scene.glow.radius as f32 * camera.pixel_angle() * far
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
        let camera_f64 = CameraF64::new(
            DVec3::from_array(cam.eye),
            DVec3::from_array(cam.target),
            DVec3::from_array(cam.up),
            cam.fov_y_deg,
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
            camera_f64,
            precision: m.precision,
            bound: glow_bound(scene, &camera),
            fractal: scene.fractal.clone(),
            eps,
            limits: MarchLimits {
                max_steps: m.max_steps,
                step_scale: m.step_scale as f32,
                refine_steps: m.refine_steps,
                relaxation: m.relaxation as f32,
                glow_per_t: if scene.glow.intensity > 0.0 {
                    (scene.glow.radius as f32 * camera.pixel_angle()).max(1e-30)
                } else {
                    0.0
                },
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
            environment: scene.background.environment_image.clone().map(|map| {
                let b = &scene.background;
                Environment::new(
                    map,
                    b.environment_intensity as f32,
                    b.environment_rotation as f32,
                )
            }),
            sky_light: scene.background.light as f32,
            occlusion: Occlusion {
                mode: if mat.occlusion > 0.0 {
                    scene.ao.mode
                } else {
                    OcclusionMode::Off
                },
                samples: scene.ao.samples,
                step: scene.ao.step as f32,
                length: scene.ao.length as f32,
                strength: mat.occlusion as f32,
            },
            medium: Medium {
                glow: (scene.glow.intensity > 0.0)
                    .then(|| (scene.glow.intensity as f32, v3(scene.glow.color))),
                fog: (scene.fog.density > 0.0).then(|| {
                    (
                        scene.fog.density as f32,
                        v3(scene.fog.color),
                        scene.fog.start as f32,
                    )
                }),
            },
            exposure: (scene.output.exposure as f32).exp2(),
            reflection: (mat.reflectance > 0.0 && scene.lighting.reflection_bounces > 0)
                .then_some((mat.reflectance as f32, scene.lighting.reflection_bounces)),
            path: (scene.render.mode == RenderMode::Path).then(|| PathSettings {
                first: 0,
                count: scene.render.samples.max(1),
                bounces: scene.render.bounces,
                reflectance: mat.reflectance as f32,
                exponent: PathSettings::exponent_of(mat.roughness as f32),
            }),
            lens: (cam.aperture > 0.0).then(|| {
                let to_target =
                    (DVec3::from_array(cam.target) - DVec3::from_array(cam.eye)).length();
                let focus = if cam.focus_distance > 0.0 {
                    cam.focus_distance
                } else {
                    to_target
                };
                (cam.aperture as f32, focus.max(1e-9) as f32)
            }),
            samples: img.samples.max(1),
            trap: TrapColoring::new(&scene.orbit_trap),
            plane: scene.fractal.plane(),
            clip: scene.clip.enabled.then(|| {
                let n = v3(scene.clip.normal);
                let len = n.length().max(1e-12);
                (n / len, scene.clip.offset as f32)
            }),
            clip_f64: scene.clip.enabled.then(|| {
                let n = DVec3::from_array(scene.clip.normal);
                (n / n.length().max(1e-12), scene.clip.offset)
            }),
            width: img.width,
            height: img.height,
        }
    }

    /// With the path tracer, the kernel that traces the paths `first..first + count` of each
    /// pixel and gives their mean (the scene's own are `0..render.samples`): a progressive
    /// render adds such batches. Without it, `self` unchanged.
    pub fn with_path_samples(mut self, first: u32, count: u32) -> Self {
        if let Some(path) = &mut self.path {
            (path.first, path.count) = (first, count.max(1));
        }
        self
    }

    /// The number type the scene's rays are traced in: the engine traces `f64` scenes with
    /// `f64` lanes (packets of them where the CPU has AVX2 or AVX-512).
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// The distance estimate of the fractal cut by the clipping half-space.
    #[inline(always)]
    fn de<T: Lanes>(&self, p: V3<T>) -> T {
        let d = T::fractal_de(&self.fractal, p);
        if T::F64 {
            return match self.clip_f64 {
                None => d,
                Some((n, offset)) => d.max(splat_f64(n).dot(p) - T::splat_f64(offset)),
            };
        }
        match self.clip {
            None => d,
            Some((n, offset)) => d.max(V3::splat(n).dot(p) - T::splat(offset)),
        }
    }

    /// The inside test of the fractal cut by the clipping half-space.
    #[inline(always)]
    fn inside<T: Lanes>(&self, p: V3<T>) -> T::Mask {
        let inside = T::fractal_inside(&self.fractal, p);
        if T::F64 {
            return match self.clip_f64 {
                None => inside,
                Some((n, offset)) => inside & splat_f64(n).dot(p).le(T::splat_f64(offset)),
            };
        }
        match self.clip {
            None => inside,
            Some((n, offset)) => inside & V3::splat(n).dot(p).le(T::splat(offset)),
        }
    }

    /// Pixel (`px`, `py`), counted from the top-left, by the scalar path (in f64 where the
    /// scene asks for it).
    #[inline(always)]
    pub fn pixel(&self, px: u32, py: u32) -> PixelValue {
        let mut out = [PixelValue::default()];
        match self.precision {
            Precision::F32 => self.pixels::<f32>(Tile::single(px, py), &mut out, None),
            Precision::F64 => self.pixels::<f64>(Tile::single(px, py), &mut out, None),
        }
        out[0]
    }

    /// The pixels of `tile`, traced `T::LANES` at a time (lane k at column k mod
    /// `tile.cols`, row k div `tile.cols`): each the mean of its N×N samples, its AOVs
    /// from the sample nearest its centre. `out` holds the tile's `w`×`h` pixels row by
    /// row. Once `stop` is set the tile ends at its next sample, its pixels incomplete (a
    /// cancelled render's tiles are thrown away).
    ///
    /// This is the out-of-line entry for the scalar callers; the band layer's entry points
    /// inline [`direct_tile`](Self::direct_tile) or [`path_tile`](Self::path_tile), each into
    /// a function of its own (one function holding both took the compiler over twenty
    /// minutes to optimise).
    #[inline(never)]
    pub fn pixels<T: Lanes>(&self, tile: Tile, out: &mut [PixelValue], stop: Option<&AtomicBool>) {
        if self.path.is_some() {
            self.path_tile::<T>(tile, out, stop)
        } else {
            self.direct_tile::<T>(tile, out, stop)
        }
    }

    /// Whether the kernel path traces (`render.mode = "path"`).
    pub fn is_path(&self) -> bool {
        self.path.is_some()
    }

    /// The pixel of each lane of `tile` (lane k at column k mod `tile.cols`, row k div
    /// `tile.cols`; lanes past the tile's edge repeat its last column or row) and the slot
    /// of `out` it fills (`None` past the edge).
    #[inline(always)]
    fn lane_pixels<T: Lanes>(
        tile: Tile,
        out: &[PixelValue],
    ) -> (
        [u32; MAX_LANES],
        [u32; MAX_LANES],
        [Option<usize>; MAX_LANES],
    ) {
        let Tile { x0, y0, cols, w, h } = tile;
        let count = w as u64 * h as u64;
        assert!(
            w >= 1
                && h >= 1
                && w <= cols
                && cols as u64 * h as u64 <= T::LANES as u64
                && (T::LANES as u32).is_multiple_of(cols),
            "tile {tile:?} for {} lanes",
            T::LANES
        );
        assert!(out.len() as u64 == count && T::LANES <= MAX_LANES);
        // Lanes past the tile's edge repeat its last column or row; their results are
        // dropped.
        let (mut px, mut py) = ([0u32; MAX_LANES], [0u32; MAX_LANES]);
        let mut slots = [None; MAX_LANES];
        for r in 0..T::LANES as u32 / cols {
            for c in 0..cols {
                let k = (r * cols + c) as usize;
                (px[k], py[k]) = (x0 + c.min(w - 1), y0 + r.min(h - 1));
                slots[k] = (c < w && r < h).then_some((r * w + c) as usize);
            }
        }
        (px, py, slots)
    }

    /// [`pixels`](Self::pixels) by direct lighting: each pixel the mean of its N×N
    /// samples, its AOVs from the sample nearest its centre.
    #[inline(always)]
    pub fn direct_tile<T: Lanes>(
        &self,
        tile: Tile,
        out: &mut [PixelValue],
        stop: Option<&AtomicBool>,
    ) {
        let (px, py, slots) = Self::lane_pixels::<T>(tile, out);
        let at = |k: usize| (px[k], py[k]);
        let slot = |k: usize| slots[k];
        if let Some(view) = self.plane {
            for k in 0..T::LANES {
                if let Some(j) = slot(k) {
                    let (px, py) = at(k);
                    out[j] = self.plane_pixel(view, px, py, stop);
                }
            }
            return;
        }
        let n = self.samples;
        let middle = (n / 2) * n + n / 2;
        // The samples' colours are summed in lanes, and the AOVs kept from the middle one.
        let mut sum = V3::splat(Vec3::ZERO);
        let mut aov = None;
        for i in 0..n * n {
            if stopped(stop) {
                return;
            }
            let (dx, dy) = grid_offset(i, n);
            let seed = |k: usize| {
                let (px, py) = at(k);
                (py * self.width + px).wrapping_mul(n * n).wrapping_add(i)
            };
            // Each sample's point on the lens (with depth of field), from the pixel.
            let mut lens = [(0.0, 0.0); MAX_LANES];
            if self.lens.is_some() {
                for (k, l) in lens.iter_mut().enumerate().take(T::LANES) {
                    let (px, py) = at(k);
                    *l = disc_point(py.wrapping_mul(self.width).wrapping_add(px), i, n * n);
                }
            }
            let traced = self.trace_lanes::<T>(
                |k| (at(k).0 as f32 + dx, at(k).1 as f32 + dy),
                |k| lens[k],
                seed,
            );
            sum = sum + traced.color;
            if i == middle {
                aov = Some(traced);
            }
        }
        let aov = aov.expect("the middle sample is one of the samples");
        let color = Lanes3::of(V3::new(
            sum.x / T::splat((n * n) as f32),
            sum.y / T::splat((n * n) as f32),
            sum.z / T::splat((n * n) as f32),
        ));
        let (depth, normal, steps) = (unpack(aov.depth), Lanes3::of(aov.normal), unpack(aov.steps));
        let (ao, albedo) = (unpack(aov.ao), Lanes3::of(aov.albedo));
        for k in 0..T::LANES {
            if let Some(j) = slot(k) {
                out[j] = PixelValue {
                    color: color.at(k) * self.exposure,
                    depth: depth[k],
                    normal: normal.at(k),
                    steps: steps[k] as u32,
                    ao: ao[k],
                    albedo: albedo.at(k),
                };
            }
        }
    }

    /// [`pixels`](Self::pixels) by the path tracer (the kernel must have its settings: see
    /// [`is_path`](Self::is_path)).
    #[inline(always)]
    pub fn path_tile<T: Lanes>(
        &self,
        tile: Tile,
        out: &mut [PixelValue],
        stop: Option<&AtomicBool>,
    ) {
        let (px, py, slots) = Self::lane_pixels::<T>(tile, out);
        let Some(path) = self.path else {
            return self.pixels::<T>(tile, out, stop);
        };
        if let Some(view) = self.plane {
            for k in 0..T::LANES {
                if let Some(j) = slots[k] {
                    out[j] = self.plane_pixel(view, px[k], py[k], stop);
                }
            }
            return;
        }
        self.path_pixels::<T>(path, |k| (px[k], py[k]), |k| slots[k], out, stop)
    }

    /// Pixel (`px`, `py`) of a formula of the complex plane: the mean colour of its N×N
    /// samples; depth 0 where the centre sample lies in the set, +∞ where it escaped.
    fn plane_pixel(
        &self,
        view: PlaneView,
        px: u32,
        py: u32,
        stop: Option<&AtomicBool>,
    ) -> PixelValue {
        let n = self.samples;
        let middle = (n / 2) * n + n / 2;
        let scale = view.width as f64 / self.width as f64;
        let (half_w, half_h) = (0.5 * self.width as f64, 0.5 * self.height as f64);
        let mut sum = Vec3::ZERO;
        let mut inside_at_centre = false;
        for i in 0..n * n {
            if stopped(stop) {
                break;
            }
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
            color: sum / (n * n) as f32 * self.exposure,
            depth: if inside_at_centre { 0.0 } else { f32::INFINITY },
            normal: Vec3::ZERO,
            steps: 0,
            ao: 1.0,
            albedo: Vec3::ZERO,
        }
    }

    /// Where the rays `ro + t·rd`, t ∈ [`t_near`, `t_far`] per lane, meet the surface, by the
    /// scene's method; `seed` drives random sampling.
    #[inline(always)]
    fn find_surface<T: Lanes>(
        &self,
        ro: V3<T>,
        rd: V3<T>,
        t_near: T,
        t_far: T,
        seed: impl Fn(usize) -> u32,
    ) -> March<T> {
        let refine = self.limits.refine_steps.max(16);
        match self.method {
            MarchMethod::Sphere => {
                sphere_trace(self, ro, rd, t_near, t_far, self.eps, &self.limits)
            }
            MarchMethod::Brute => {
                brute_march(self, ro, rd, t_near, t_far, self.brute_steps, refine)
            }
            MarchMethod::BruteRandom => {
                let (near, far) = (unpack(t_near), unpack(t_far));
                let mut found = [March {
                    hit: false,
                    t: 0.0,
                    steps: 0.0,
                    glow: 0.0,
                }; MAX_LANES];
                for (k, f) in found.iter_mut().enumerate().take(T::LANES) {
                    if near[k] < far[k] {
                        let inside = |q: Vec3| self.inside(V3::<f32>::splat(q));
                        let (o, d) = (lane3(ro, k), lane3(rd, k));
                        let span = (near[k], far[k]);
                        *f = brute_random(inside, o, d, span, self.brute_steps, refine, seed(k));
                    }
                }
                let hit = T::from_lanes(|k| found[k].hit as u8 as f32).gt(T::splat(0.5));
                March {
                    hit,
                    t: T::from_lanes(|k| found[k].t),
                    steps: T::from_lanes(|k| found[k].steps),
                    glow: T::splat(0.0),
                }
            }
        }
    }

    /// The scalar ray through image point (`x`, `y`): where it meets the surface, if it does.
    fn hit_point(&self, x: f32, y: f32, seed: u32) -> Option<Vec3> {
        let (ro, rd) = (self.camera.eye, self.camera.direction(x, y));
        let (t0, t1) = sphere_interval(ro, rd, self.bound)?;
        let (near, far) = (t0, t1.min(self.max_distance));
        let m = self.find_surface::<f32>(V3::splat(ro), V3::splat(rd), near, far, |_| seed);
        m.hit.then(|| ro + rd * m.t)
    }

    /// The normal at `p` without a distance estimate, from neighbouring depths (the paper's
    /// first method): the cross product of the surface points seen through rays one pixel
    /// to either side and above and below — central differences where both neighbours hit,
    /// one-sided ones at silhouettes, facing the eye.
    fn normal_from_depths(&self, x: f32, y: f32, p: Vec3, rd: Vec3, seed: u32) -> Vec3 {
        let near = |dx: f32, dy: f32| self.hit_point(x + dx, y + dy, seed);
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

    /// The `T::LANES` camera rays through image points `xy(k)` from lens points `lens(k)` of
    /// the unit disc (where the camera has a lens): origins and unit directions.
    #[inline(always)]
    fn camera_rays<T: Lanes>(
        &self,
        xy: impl Fn(usize) -> (f32, f32),
        lens: impl Fn(usize) -> (f32, f32),
    ) -> (V3<T>, V3<T>) {
        // Every lane's ray at once, to the bit of the scalar camera and interval; in double
        // precision the eye and the directions too (at a deep zoom neighbouring pixels' f32
        // directions coincide).
        let (x, y) = (T::from_lanes(|k| xy(k).0), T::from_lanes(|k| xy(k).1));
        let (ro, rd) = if T::F64 {
            let camera = &self.camera_f64;
            (splat_f64(camera.eye), camera.directions(x, y))
        } else {
            (
                V3::<T>::splat(self.camera.eye),
                self.camera.directions(x, y),
            )
        };
        // With depth of field, from the sample's point on the lens through the pinhole ray's
        // point on the plane in focus.
        let (ro, rd) = match self.lens {
            None => (ro, rd),
            Some((radius, focus)) => {
                let lu = T::from_lanes(|k| lens(k).0 * radius);
                let lv = T::from_lanes(|k| lens(k).1 * radius);
                if T::F64 {
                    self.camera_f64.lens_rays(rd, lu, lv, focus as f64)
                } else {
                    self.camera.lens_rays(rd, lu, lv, focus)
                }
            }
        };
        (ro, rd)
    }

    /// Traces the `T::LANES` camera rays through image points `xy(k)`.
    #[inline(always)]
    fn trace_lanes<T: Lanes>(
        &self,
        xy: impl Fn(usize) -> (f32, f32),
        lens: impl Fn(usize) -> (f32, f32),
        seed: impl Fn(usize) -> u32,
    ) -> Traced<T> {
        let (ro, rd) = self.camera_rays::<T>(&xy, lens);
        let (near, far) = sphere_intervals(ro, rd, self.bound, self.max_distance);
        let m = self.find_surface(ro, rd, near, far, &seed);
        let zero = V3::splat(Vec3::ZERO);
        let background = self.background_lanes(rd);
        let missed = Traced {
            color: background,
            depth: T::splat(f32::INFINITY),
            normal: zero,
            steps: m.steps,
            ao: T::splat(1.0),
            albedo: background,
        };
        if !m.hit.any() {
            return Traced {
                color: self.through_medium(background, &m),
                ..missed
            };
        }
        let Shaded {
            color,
            n,
            albedo,
            open,
            at,
        } = self.shade(&m, ro, rd, &xy, &seed);
        let color = match self.reflection {
            Some(r) if self.method == MarchMethod::Sphere => {
                self.reflected(color, &m, &at, r, &xy, &seed)
            }
            _ => color,
        };
        Traced {
            color: self.through_medium(V3::select(m.hit, color, background), &m),
            depth: T::select(m.hit, m.t, missed.depth),
            normal: V3::select(m.hit, n, zero),
            steps: m.steps,
            ao: open.map_or(missed.ao, |open| T::select(m.hit, open, missed.ao)),
            albedo: V3::select(m.hit, albedo, background),
        }
    }

    /// The hit lanes of `m` on the rays `ro + t·rd` shaded: the normal, the albedo, ambient
    /// occlusion and the lights (with their shadow rays), and attenuation over the distance.
    #[inline(always)]
    fn shade<T: Lanes>(
        &self,
        m: &March<T>,
        ro: V3<T>,
        rd: V3<T>,
        xy: &impl Fn(usize) -> (f32, f32),
        seed: &impl Fn(usize) -> u32,
    ) -> Shaded<T> {
        let lanes = T::LANES;
        let p = ro.along(rd, m.t);
        let eps = self.eps.at(m.t);
        let n = match self.method {
            MarchMethod::Sphere => estimate_normal(self, p, eps, self.normal),
            MarchMethod::Brute | MarchMethod::BruteRandom => {
                let (p_lanes, d) = (Lanes3::of(p), Lanes3::of(rd));
                Lanes3::from_fn(lanes, |k| {
                    if m.hit.lane(k) {
                        let (x, y) = xy(k);
                        self.normal_from_depths(x, y, p_lanes.at(k), d.at(k), seed(k))
                    } else {
                        Vec3::ZERO
                    }
                })
                .packed()
            }
        };
        let albedo = self.albedo_at(m, p);
        let at = Hit { p, n, eps, rd };
        let open = self.open_sky(m, &at, seed);
        let mut color = match open {
            None => V3::splat(self.ambient),
            Some(open) => V3::splat(self.ambient) * open,
        };
        if self.sky_light > 0.0 {
            // The sky's light: the background's irradiance at the normal, scaled by what
            // occlusion left.
            let sky = self.sky_irradiance(n) * T::splat(self.sky_light);
            let sky = match open {
                None => sky,
                Some(open) => sky * open,
            };
            color = V3::new(
                albedo.x.mul_add(sky.x, color.x),
                albedo.y.mul_add(sky.y, color.y),
                albedo.z.mul_add(sky.z, color.z),
            );
        }
        for light in &self.lights {
            self.add_light(light, m, &at, albedo, &mut color);
        }
        if let Some(ln_a) = self.ln_attenuation {
            let (c, ts) = (Lanes3::of(color), unpack(m.t));
            color = Lanes3::from_fn(lanes, |k| c.at(k) * (ln_a * ts[k]).exp()).packed();
        }
        Shaded {
            color,
            n,
            albedo,
            open,
            at,
        }
    }

    /// The diffuse colour at the hit points `p` of `m`: the material's, or the orbit trap's
    /// (lane by lane, at the f64 point itself in double precision).
    #[inline(always)]
    fn albedo_at<T: Lanes>(&self, m: &March<T>, p: V3<T>) -> V3<T> {
        let lanes = T::LANES;
        match &self.trap {
            None => V3::splat(self.diffuse),
            Some(coloring) => {
                let p_lanes = Lanes3::of(p);
                Lanes3::from_fn(lanes, |k| {
                    if !m.hit.lane(k) {
                        self.diffuse
                    } else if T::F64 {
                        // The orbit of the f64 hit point itself.
                        let mut trap = coloring.recorder::<f64>();
                        let q = V3::new(p.x.lane_f64(k), p.y.lane_f64(k), p.z.lane_f64(k));
                        self.fractal.de(q, &mut trap);
                        coloring.diffuse(&trap, self.diffuse)
                    } else {
                        let mut trap = coloring.recorder::<f32>();
                        self.fractal.de(V3::<f32>::splat(p_lanes.at(k)), &mut trap);
                        coloring.diffuse(&trap, self.diffuse)
                    }
                })
                .packed()
            }
        }
    }

    /// The colour of the hit lanes of `m` with their reflections: (1 − F)·`local` + F·(what
    /// the mirrored ray sees, through the medium), F Schlick's Fresnel factor for the
    /// material's reflectance, followed up to the bounce limit (the last hit keeps its whole
    /// local colour). Reflected rays march from 2ε off the surface along the normal, with
    /// the scene's ε law counted from there.
    #[inline(always)]
    fn reflected<T: Lanes>(
        &self,
        local: V3<T>,
        m: &March<T>,
        at: &Hit<T>,
        (reflectance, bounces): (f32, u32),
        xy: &impl Fn(usize) -> (f32, f32),
        seed: &impl Fn(usize) -> u32,
    ) -> V3<T> {
        let (zero, one) = (T::splat(0.0), T::splat(1.0));
        let f = schlick(at.n, at.rd, reflectance);
        let mut acc = local * (one - f);
        let mut through = f;
        let mut active = m.hit;
        let mut here = *at;
        for bounce in 1..=bounces {
            let d = here.rd - here.n * (T::splat(2.0) * here.rd.dot(here.n));
            let ro = here.p.along(here.n, T::splat(2.0) * here.eps);
            let (near, far) = sphere_intervals(ro, d, self.bound, self.max_distance);
            let far = T::select(active, far, near);
            let m2 = sphere_trace(self, ro, d, near, far, self.eps, &self.limits);
            let (keep, add) = self.medium_affine(&m2);
            let background = self.background_lanes(d);
            let missed = active & !m2.hit;
            let seen = background * keep + add;
            acc = V3::select(missed, acc + seen * through, acc);
            let hits = active & m2.hit;
            if !hits.any() {
                break;
            }
            let s2 = self.shade(&m2, ro, d, xy, seed);
            let f2 = if bounce == bounces {
                zero
            } else {
                schlick(s2.n, d, reflectance)
            };
            let seen = s2.color * ((one - f2) * keep) + add;
            acc = V3::select(hits, acc + seen * through, acc);
            through = T::select(hits, through * keep * f2, through);
            active = hits;
            here = s2.at;
        }
        acc
    }

    /// What ambient occlusion leaves of the ambient light at the hit lanes of `m`: 1 −
    /// strength × occlusion, clamped to [0, 1]; `None` when occlusion is off.
    #[inline(always)]
    fn open_sky<T: Lanes>(
        &self,
        m: &March<T>,
        at: &Hit<T>,
        seed: &impl Fn(usize) -> u32,
    ) -> Option<T> {
        let o = &self.occlusion;
        let occluded = match o.mode {
            OcclusionMode::Off => return None,
            OcclusionMode::De => occlusion_de(self, at.p, at.n, o.step, o.samples),
            OcclusionMode::Rays => {
                let normals = Lanes3::of(at.n);
                let direction = |j: u32| {
                    Lanes3::from_fn(T::LANES, |k| {
                        hemisphere_direction(normals.at(k), seed(k), j, o.samples)
                    })
                    .packed()
                };
                let steps = self.limits.max_steps;
                occlusion_rays(
                    self, at.p, at.eps, o.length, o.samples, steps, m.hit, direction,
                )
            }
        };
        let (zero, one) = (T::splat(0.0), T::splat(1.0));
        Some(T::select(
            m.hit,
            occluded
                .mul_add(T::splat(-o.strength), one)
                .clamp(zero, one),
            one,
        ))
    }

    /// The background's light arriving at surfaces of unit normal `n` from the hemisphere
    /// above them, cosine-weighted (the Lambertian mean, so a white surface under a white
    /// sky of 1 gets 1): the colour itself, or for the gradient, which is linear in r·u,
    /// its value at the mean r·u = ⅔·n·u — exact, without sampling; for an environment map,
    /// its spherical harmonics' irradiance.
    #[inline(always)]
    fn sky_irradiance<T: Lanes>(&self, n: V3<T>) -> V3<T> {
        if let Some(env) = &self.environment {
            let n = Lanes3::of(n);
            return Lanes3::from_fn(T::LANES, |k| env.irradiance(n.at(k))).packed();
        }
        match self.background_top {
            None => V3::splat(self.background),
            Some(top) => {
                let u = V3::splat(self.camera.up());
                let w = n.dot(u).mul_add(T::splat(1.0 / 3.0), T::splat(0.5));
                let (b, d) = (self.background, top - self.background);
                V3::new(
                    w.mul_add(T::splat(d.x), T::splat(b.x)),
                    w.mul_add(T::splat(d.y), T::splat(b.y)),
                    w.mul_add(T::splat(d.z), T::splat(b.z)),
                )
            }
        }
    }

    /// What rays of direction `rd` that miss see, per lane.
    #[inline(always)]
    fn background_lanes<T: Lanes>(&self, rd: V3<T>) -> V3<T> {
        if self.background_top.is_none() && self.environment.is_none() {
            return V3::splat(self.background);
        }
        let d = Lanes3::of(rd);
        Lanes3::from_fn(T::LANES, |k| self.background(d.at(k))).packed()
    }

    /// The medium along the rays of `m` as an affine map c ↦ keep·c + add per lane: the
    /// glow gathered, then the fog up to the hit (all fog where they missed).
    #[inline(always)]
    fn medium_affine<T: Lanes>(&self, m: &March<T>) -> (T, V3<T>) {
        let (zero, one) = (T::splat(0.0), T::splat(1.0));
        let glow = match self.medium.glow {
            Some((intensity, glow)) => add_glow(V3::splat(Vec3::ZERO), m.glow, glow, intensity),
            None => V3::new(zero, zero, zero),
        };
        match self.medium.fog {
            None => (one, glow),
            Some((density, fog, start)) => {
                let t = T::select(m.hit, m.t, T::splat(f32::INFINITY));
                let share = fog_share(t, density, start);
                (one - share, through_fog(glow, fog, share))
            }
        }
    }

    /// `color` as the eye sees it through the medium along the rays of `m`: with the glow
    /// they gathered added, then through the fog up to the hit (all fog where they missed).
    #[inline(always)]
    fn through_medium<T: Lanes>(&self, color: V3<T>, m: &March<T>) -> V3<T> {
        if self.medium.glow.is_none() && self.medium.fog.is_none() {
            return color;
        }
        let (keep, add) = self.medium_affine(m);
        color * keep + add
    }

    /// Adds one light's reflection to the hit lanes of `color`: a shadow ray per lane
    /// facing it (hard, or soft from its radius), then Phong over the lanes.
    #[inline(always)]
    fn add_light<T: Lanes>(
        &self,
        light: &PreparedLight,
        m: &March<T>,
        at: &Hit<T>,
        albedo: V3<T>,
        color: &mut V3<T>,
    ) {
        let (p, n, eps, lanes) = (at.p, at.n, at.eps, T::LANES);
        let one = T::splat(1.0);
        let (l, dist) = match light.emitter {
            Emitter::Directional(l) => (V3::splat(l), T::splat(f32::INFINITY)),
            Emitter::Point(pos) => {
                let to = V3::splat(pos) - p;
                let d = to.length();
                (to * (one / d.max(T::splat(1e-12))), d)
            }
        };
        // Facing away: unlit, and its shadow ray would start inside.
        let facing = m.hit & n.dot(l).gt(T::splat(0.0));
        if !facing.any() {
            return;
        }
        let visible = if !self.shadows {
            T::select(facing, one, T::splat(0.0))
        } else {
            let t_max = sphere_exits(p, l, self.bound)
                .min(dist)
                .min(T::splat(self.max_distance));
            let de = self;
            let steps = self.limits.max_steps;
            match (self.method, light.emitter) {
                (MarchMethod::Sphere, _) if light.radius <= 0.0 => {
                    hard_shadow(de, p, l, t_max, eps, steps, facing)
                }
                (MarchMethod::Sphere, Emitter::Directional(_)) => {
                    let k = T::splat(1.0 / light.radius.tan().max(1e-6));
                    soft_shadow(de, p, l, t_max, eps, k, steps, facing)
                }
                (MarchMethod::Sphere, Emitter::Point(_)) => {
                    // 1/tan of the light's angular radius atan(radius/distance).
                    let k = dist * T::splat(1.0 / light.radius);
                    soft_shadow(de, p, l, t_max, eps, k, steps, facing)
                }
                // Without a DE: the same fixed stepping with the inside test, hard-edged.
                (MarchMethod::Brute | MarchMethod::BruteRandom, _) => {
                    // `brute_steps` samples in (0, t_max], the first one step from the surface.
                    let dt = t_max * T::splat(1.0 / (self.brute_steps + 1) as f32);
                    let blocked = brute_march(self, p, l, dt, t_max, self.brute_steps, 0).hit;
                    T::select(facing & !blocked, one, T::splat(0.0))
                }
            }
        };
        let lit = facing & visible.gt(T::splat(0.0));
        if !lit.any() {
            return;
        }
        // Phong for every lane at once where the exponent allows, else per lane.
        let view = V3::new(-at.rd.x, -at.rd.y, -at.rd.z);
        let spec = (self.specular, self.exponent, self.model);
        let reflected = match phong_lanes(n, l, view, albedo, spec.0, spec.1, spec.2) {
            Some(r) => r,
            None => {
                let (n, l, v, a) = (
                    Lanes3::of(n),
                    Lanes3::of(l),
                    Lanes3::of(view),
                    Lanes3::of(albedo),
                );
                Lanes3::from_fn(lanes, |k| {
                    phong(n.at(k), l.at(k), v.at(k), a.at(k), spec.0, spec.1, spec.2)
                })
                .packed()
            }
        };
        let radiance = match (self.ln_attenuation, light.emitter) {
            (Some(ln_a), Emitter::Point(_)) => {
                let dists = unpack(dist);
                Lanes3::from_fn(lanes, |k| light.radiance * (ln_a * dists[k]).exp()).packed()
            }
            _ => V3::splat(light.radiance),
        };
        // colour += radiance·visible·reflected, in that order, where lit.
        let add = |c: T, r: T, f: T| T::select(lit, c + r * visible * f, c);
        *color = V3::new(
            add(color.x, radiance.x, reflected.x),
            add(color.y, radiance.y, reflected.y),
            add(color.z, radiance.z, reflected.z),
        );
    }

    fn background(&self, rd: Vec3) -> Vec3 {
        if let Some(env) = &self.environment {
            return env.radiance(rd);
        }
        match self.background_top {
            None => self.background,
            Some(top) => self
                .background
                .lerp(top, 0.5 * (1.0 + rd.dot(self.camera.up()))),
        }
    }
}

impl<T: Lanes> Field<T> for Kernel {
    #[inline(always)]
    fn de(&self, p: V3<T>) -> T {
        Kernel::de(self, p)
    }
}

impl<T: Lanes> Solid<T> for Kernel {
    #[inline(always)]
    fn inside(&self, p: V3<T>) -> T::Mask {
        Kernel::inside(self, p)
    }
}

/// Every lane of a lane type, at once.
#[inline(always)]
fn unpack<T: Real>(v: T) -> [f32; MAX_LANES] {
    let mut out = [0.0; MAX_LANES];
    v.store(&mut out);
    out
}

/// Every lane of a lane vector, at once, for the per-lane (scalar) work.
#[derive(Clone, Copy)]
struct Lanes3 {
    x: [f32; MAX_LANES],
    y: [f32; MAX_LANES],
    z: [f32; MAX_LANES],
}

impl Lanes3 {
    #[inline(always)]
    fn of<T: Real>(v: V3<T>) -> Self {
        Lanes3 {
            x: unpack(v.x),
            y: unpack(v.y),
            z: unpack(v.z),
        }
    }
    #[inline(always)]
    fn at(&self, k: usize) -> Vec3 {
        Vec3::new(self.x[k], self.y[k], self.z[k])
    }
    /// The first `lanes` lanes `f(k)` (for the per-lane work), the rest zero.
    #[inline(always)]
    fn from_fn(lanes: usize, mut f: impl FnMut(usize) -> Vec3) -> Self {
        let mut out = Lanes3 {
            x: [0.0; MAX_LANES],
            y: [0.0; MAX_LANES],
            z: [0.0; MAX_LANES],
        };
        for k in 0..lanes {
            let v = f(k);
            (out.x[k], out.y[k], out.z[k]) = (v.x, v.y, v.z);
        }
        out
    }
    /// Back into a lane vector.
    #[inline(always)]
    fn packed<T: Real>(&self) -> V3<T> {
        V3::new(
            T::from_lanes(|k| self.x[k]),
            T::from_lanes(|k| self.y[k]),
            T::from_lanes(|k| self.z[k]),
        )
    }
}

/// Every lane of every component from an f64 vector, at the lane type's precision.
#[inline(always)]
fn splat_f64<T: Real>(v: DVec3) -> V3<T> {
    V3::new(T::splat_f64(v.x), T::splat_f64(v.y), T::splat_f64(v.z))
}

/// Lane `k` of a lane vector, as a scalar vector.
#[inline(always)]
fn lane3<T: Real>(v: V3<T>, k: usize) -> Vec3 {
    Vec3::new(v.x.lane(k), v.y.lane(k), v.z.lane(k))
}
