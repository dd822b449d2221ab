//! The scene: plain data, the same for every front end and file form.
//!
//! Every field has a default, so a scene naming only its fractal is complete. Files speak
//! degrees and linear-light colours; `marcher-scene` reads and writes them.

use crate::camera::PixelOrigin;
use crate::fractal::Fractal;
use crate::normal::NormalMethod;

#[cfg(feature = "serde")]
use serde::{Deserialize, Serialize};

/// The scene-file format version this build reads and writes.
pub const SCENE_VERSION: u32 = 1;

/// A complete scene.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Scene {
    /// Format version; must be 1.
    pub version: u32,
    /// Image size and supersampling.
    pub image: Image,
    /// Direct lighting or path tracing.
    pub render: RenderSpec,
    /// The viewpoint.
    pub camera: CameraSpec,
    /// Sphere-tracing settings.
    pub march: MarchSpec,
    /// The fractal and its parameters.
    pub fractal: Fractal,
    /// Surface reflectance.
    pub material: Material,
    /// Shadows and attenuation.
    pub lighting: Lighting,
    /// Ambient occlusion.
    pub ao: Occlusion,
    /// Distance fog.
    pub fog: Fog,
    /// Volumetric glow near the surface.
    pub glow: Glow,
    /// The lights (`[[light]]` tables).
    #[cfg_attr(feature = "serde", serde(rename = "light"))]
    pub lights: Vec<Light>,
    /// A half-space that cuts the fractal open.
    pub clip: Clip,
    /// Orbit-trap colouring.
    pub orbit_trap: OrbitTrap,
    /// What rays that miss see.
    pub background: Background,
    /// Pixel encoding of the output.
    pub output: Output,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            version: SCENE_VERSION,
            image: Image::default(),
            render: RenderSpec::default(),
            camera: CameraSpec::default(),
            march: MarchSpec::default(),
            fractal: Fractal::default(),
            material: Material::default(),
            lighting: Lighting::default(),
            ao: Occlusion::default(),
            fog: Fog::default(),
            glow: Glow::default(),
            lights: vec![Light::default()],
            clip: Clip::default(),
            orbit_trap: OrbitTrap::default(),
            background: Background::default(),
            output: Output::default(),
        }
    }
}

/// How the picture is lit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum RenderMode {
    /// Phong with shadows, ambient occlusion, the sky light and mirror reflections: one
    /// deterministic estimate per sample, no noise.
    #[default]
    Direct,
    /// Global illumination by path tracing: diffuse and glossy bounces, light sampled at
    /// every bounce, Monte Carlo noise that falls as more paths are traced.
    Path,
}

/// Direct lighting or path tracing, and the path tracer's settings.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct RenderSpec {
    /// The method.
    pub mode: RenderMode,
    /// Paths per pixel (`path` mode).
    pub samples: u32,
    /// Most surface interactions of a path (`path` mode): 1 is direct light only.
    pub bounces: u32,
}

impl Default for RenderSpec {
    fn default() -> Self {
        RenderSpec {
            mode: RenderMode::Direct,
            samples: 64,
            bounces: 5,
        }
    }
}

/// Image size and supersampling.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// N for N×N supersampling per pixel (the seed's AntialiasingSideSamples).
    pub samples: u32,
}

impl Default for Image {
    fn default() -> Self {
        Image {
            width: 640,
            height: 480,
            samples: 1,
        }
    }
}

/// The pinhole camera.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct CameraSpec {
    /// Eye position.
    pub eye: [f64; 3],
    /// The point looked at (centre of the image).
    pub target: [f64; 3],
    /// World direction that appears upward in the image.
    pub up: [f64; 3],
    /// Vertical field of view in degrees.
    pub fov_y_deg: f64,
    /// Rays through pixel centres (`center`) or top-left corners (`corner`).
    pub pixel_origin: PixelOrigin,
    /// Radius of the thin lens, in scene units; 0 is a pinhole (everything sharp).
    pub aperture: f64,
    /// Distance of the plane in focus along the view direction; 0 focuses on the target.
    pub focus_distance: f64,
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            eye: [0.0, 0.0, 3.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_deg: 45.0,
            pixel_origin: PixelOrigin::Center,
            aperture: 0.0,
            focus_distance: 0.0,
        }
    }
}

/// How the hit epsilon is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum EpsilonMode {
    /// `epsilon` is in pixels: ε(t) = epsilon · t · (pixel footprint at distance 1), so
    /// detail is resolved to about a pixel at any distance.
    #[default]
    Pixel,
    /// `epsilon` is in scene units, the same at every distance.
    Absolute,
}

/// How rays find the surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum MarchMethod {
    /// Sphere tracing with the distance estimate.
    #[default]
    Sphere,
    /// Without a distance estimate: `brute_steps` equal steps and the inside test, then
    /// bisection; normals from neighbouring depths, shadows by the same stepping.
    Brute,
    /// Without a distance estimate: Christensen's random sampling, `brute_steps` samples
    /// per ray, deterministic per pixel.
    BruteRandom,
}

/// The number type rays are traced in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Precision {
    /// Single precision, in SIMD packets: the fast default, good down to fields of view of
    /// about 0.01 degrees near unit coordinates.
    #[default]
    F32,
    /// Double precision for deep zooms: camera rays, marching, normals, shadows and orbit
    /// traps in f64, from the same formula source, in f64 packets where the CPU has AVX2
    /// or AVX-512.
    F64,
}

/// Sphere-tracing settings.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct MarchSpec {
    /// Sphere tracing, or one of the methods that need no distance estimate.
    pub method: MarchMethod,
    /// Steps (`brute`) or samples (`brute_random`) per ray of the methods without a DE.
    pub brute_steps: u32,
    /// Most steps per ray (the seed's RayMarchingIterations).
    pub max_steps: u32,
    /// The hit epsilon (the seed's EpsilonOfDistanceEstimator), in pixels or scene units.
    pub epsilon: f64,
    /// What `epsilon` is measured in.
    pub epsilon_mode: EpsilonMode,
    /// Rays give up beyond this distance from the eye.
    pub max_distance: f64,
    /// Fraction of the distance estimate taken per step, in (0, 1].
    pub step_scale: f64,
    /// Over-relaxation ω in [1, 2): longer steps while they provably cross no surface
    /// (Keinert et al. 2014), falling back to plain steps where they would; 1 turns it off.
    pub relaxation: f64,
    /// Bisection steps refining each hit to the epsilon level.
    pub refine_steps: u32,
    /// Gradient sampling for normals.
    pub normal: NormalMethod,
    /// Single (`f32`) or double (`f64`) precision.
    pub precision: Precision,
}

impl Default for MarchSpec {
    fn default() -> Self {
        MarchSpec {
            method: MarchMethod::Sphere,
            brute_steps: 1000,
            max_steps: 512,
            epsilon: 1.0,
            epsilon_mode: EpsilonMode::Pixel,
            max_distance: 50.0,
            step_scale: 1.0,
            relaxation: 1.0,
            refine_steps: 12,
            normal: NormalMethod::Central,
            precision: Precision::F32,
        }
    }
}

/// Specular highlight model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SpecularModel {
    /// Blinn–Phong: (N·H)ⁿ with H the half vector of light and view.
    #[default]
    Blinn,
    /// Phong: (R·V)ⁿ with R the light reflected about N.
    Phong,
}

/// Phong reflectance of the surface (linear-light colours).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Material {
    /// Ambient colour, added unlit and unshadowed.
    pub ambient: [f64; 3],
    /// Diffuse colour.
    pub diffuse: [f64; 3],
    /// Specular colour.
    pub specular: [f64; 3],
    /// Specular exponent (shininess).
    pub exponent: f64,
    /// Highlight model.
    pub specular_model: SpecularModel,
    /// How strongly ambient occlusion darkens this material's ambient light: the
    /// occlusion found (0 open, 1 closed in) times this, taken from 1 and clamped to 0.
    pub occlusion: f64,
    /// Mirror reflectance at normal incidence (Schlick's F₀), 0 to 1; 0 reflects nothing.
    pub reflectance: f64,
    /// How far the path tracer's reflections spread about the mirror direction, 0 (a
    /// mirror) to 1.
    pub roughness: f64,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            ambient: [0.04, 0.04, 0.05],
            diffuse: [0.7, 0.7, 0.7],
            specular: [0.4, 0.4, 0.4],
            exponent: 40.0,
            specular_model: SpecularModel::Blinn,
            occlusion: 1.0,
            reflectance: 0.0,
            roughness: 0.0,
        }
    }
}

/// Shadows and attenuation.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Lighting {
    /// March towards each light to find shadows (the seed's Shadow).
    pub shadows: bool,
    /// Per-channel transmittance per unit distance (the seed's ATTENUATION): light is
    /// scaled by attenuationᵈ over a distance d. `[1, 1, 1]` attenuates nothing.
    pub attenuation: [f64; 3],
    /// Most mirror reflections followed from a camera ray.
    pub reflection_bounces: u32,
}

impl Default for Lighting {
    fn default() -> Self {
        Lighting {
            shadows: true,
            attenuation: [1.0, 1.0, 1.0],
            reflection_bounces: 3,
        }
    }
}

/// How ambient occlusion is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum OcclusionMode {
    /// No ambient occlusion.
    #[default]
    Off,
    /// From the distance estimate at a few points along the normal (fast, smooth).
    De,
    /// From rays cast over the hemisphere about the normal, cosine-weighted (exact, noisy
    /// at few rays).
    Rays,
}

/// Ambient occlusion: how much of the open sky above a surface point the fractal hides,
/// which darkens the ambient light there.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Occlusion {
    /// The method.
    pub mode: OcclusionMode,
    /// `de`: points along the normal; `rays`: rays over the hemisphere.
    pub samples: u32,
    /// `de`: spacing of the points along the normal, in scene units.
    pub step: f64,
    /// `rays`: how far a ray looks for the surface, in scene units.
    pub length: f64,
}

impl Default for Occlusion {
    fn default() -> Self {
        Occlusion {
            mode: OcclusionMode::Off,
            samples: 5,
            step: 0.02,
            length: 0.2,
        }
    }
}

/// Distance fog: the colour seen through a distance d of it is mixed towards its own colour
/// by 1 − e^(−density·(d − start)).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Fog {
    /// Extinction per scene unit; 0 turns the fog off.
    pub density: f64,
    /// Its colour (linear light), which rays that miss see wherever there is fog.
    pub color: [f64; 3],
    /// Distance from the eye where the fog begins.
    pub start: f64,
}

impl Default for Fog {
    fn default() -> Self {
        Fog {
            density: 0.0,
            color: [0.5, 0.55, 0.6],
            start: 0.0,
        }
    }
}

/// Volumetric glow: light a ray gathers while it passes close to the surface, summed over
/// its marching steps, so that it grows with the steps taken near the surface and with how
/// close the ray comes.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Glow {
    /// Brightness of a full glow; 0 turns the glow off.
    pub intensity: f64,
    /// Its colour (linear light).
    pub color: [f64; 3],
    /// Width of the glowing shell about the surface, in pixels at the step's distance.
    pub radius: f64,
}

impl Default for Glow {
    fn default() -> Self {
        Glow {
            intensity: 0.0,
            color: [0.4, 0.6, 1.0],
            radius: 8.0,
        }
    }
}

/// Kind of light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum LightKind {
    /// Light from a direction, infinitely far (the sun).
    #[default]
    Directional,
    /// Light from a point (or a sphere of `radius`) in the scene.
    Point,
}

/// One light.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Light {
    /// Directional or point.
    #[cfg_attr(feature = "serde", serde(rename = "type"))]
    pub kind: LightKind,
    /// Directional lights: the direction *towards* the light (need not be unit length).
    pub direction: Option<[f64; 3]>,
    /// Point lights: the position.
    pub position: Option<[f64; 3]>,
    /// Colour (linear light).
    pub color: [f64; 3],
    /// Multiplies the colour.
    pub intensity: f64,
    /// Soft shadows: a point light's radius in scene units, or a directional light's
    /// angular radius in degrees; 0 gives hard shadows.
    pub radius: f64,
}

impl Default for Light {
    fn default() -> Self {
        Light {
            kind: LightKind::Directional,
            direction: None,
            position: None,
            color: [1.0, 1.0, 1.0],
            intensity: 1.0,
            radius: 0.0,
        }
    }
}

impl Light {
    /// Direction towards a directional light when the scene gives none.
    pub const DEFAULT_DIRECTION: [f64; 3] = [0.5, 0.8, 0.6];
    /// Position of a point light when the scene gives none.
    pub const DEFAULT_POSITION: [f64; 3] = [2.0, 3.0, 3.0];
}

/// A clipping half-space: only the part of the fractal with normal·p ≤ offset is kept, so
/// the cut shows the inside of the set as a flat face.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Clip {
    /// Cut the fractal.
    pub enabled: bool,
    /// Normal of the cutting plane, pointing away from the part that is kept.
    pub normal: [f64; 3],
    /// The plane is normal·p = offset (with the normal made unit length).
    pub offset: f64,
}

impl Default for Clip {
    fn default() -> Self {
        Clip {
            enabled: false,
            normal: [0.0, 0.0, 1.0],
            offset: 0.0,
        }
    }
}

/// Which trap colours the surface; the numbers are the seed's OTType.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum TrapMode {
    /// 0: red, green, blue = the orbit's closest approach to the planes x = 0 and y = 0,
    /// and half its closest approach to the origin (the seed's example).
    #[default]
    Axes,
    /// 1: the cosine palette of the closest approach to the origin.
    Origin,
    /// 2: the cosine palette of the closest approach to any coordinate plane.
    Planes,
    /// 3: the cosine palette of the closest approach to `point`.
    Point,
    /// 4: the texture, at u, v = the closest approaches to the planes x = 0 and y = 0.
    Texture,
}

impl TrapMode {
    /// The mode with the seed's OTType number.
    pub fn from_number(n: u32) -> Option<Self> {
        [
            TrapMode::Axes,
            TrapMode::Origin,
            TrapMode::Planes,
            TrapMode::Point,
            TrapMode::Texture,
        ]
        .get(n as usize)
        .copied()
    }
}

/// The cosine palette colour(t) = a + b·cos(2π(c·t + d)).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Palette {
    /// Offset.
    pub a: [f64; 3],
    /// Amplitude.
    pub b: [f64; 3],
    /// Frequency per unit of t.
    pub c: [f64; 3],
    /// Phase, in turns.
    pub d: [f64; 3],
}

impl Default for Palette {
    fn default() -> Self {
        Palette {
            a: [0.5, 0.5, 0.5],
            b: [0.5, 0.5, 0.5],
            c: [1.0, 1.0, 1.0],
            d: [0.0, 0.1, 0.2],
        }
    }
}

/// Orbit-trap colouring: the colour from the trap replaces the material's diffuse colour
/// (blended by `blend`) under the same Phong shading.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct OrbitTrap {
    /// Colour by orbit traps (the seed's ActivateOT).
    pub enabled: bool,
    /// Which trap (the seed's OTType 0–4).
    pub mode: TrapMode,
    /// The trap point of mode `point`.
    pub point: [f64; 3],
    /// Trap distances are multiplied by this before they become colours or texture
    /// coordinates.
    pub scale: f64,
    /// 1 replaces the diffuse colour with the trap colour, 0 leaves the material as it is.
    pub blend: f64,
    /// The palette of modes `origin`, `planes` and `point`.
    pub palette: Palette,
    /// Mode `texture`: a PNG or JPEG, relative to the scene file; without one, a built-in
    /// checker pattern.
    pub texture: Option<String>,
    /// The decoded texture (loaded by `marcher-scene`; not part of the file).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub texture_image: Option<std::sync::Arc<crate::texture::Texture>>,
}

impl Default for OrbitTrap {
    fn default() -> Self {
        OrbitTrap {
            enabled: false,
            mode: TrapMode::Axes,
            point: [1.0, 1.0, 1.0],
            scale: 1.0,
            blend: 1.0,
            palette: Palette::default(),
            texture: None,
            texture_image: None,
        }
    }
}

/// What rays that miss see: a colour, or a vertical gradient when `top` is set.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Background {
    /// The colour (the bottom of the gradient when `top` is set).
    pub color: [f64; 3],
    /// If set, the colour looking straight up; blended by the ray's elevation.
    pub top: Option<[f64; 3]>,
    /// How strongly the background lights the surfaces, as a sky all round them; 0 lights
    /// nothing.
    pub light: f64,
    /// An equirectangular environment map (Radiance `.hdr`, OpenEXR, PNG or JPEG), relative
    /// to the scene file: it replaces `color` and `top`.
    pub environment: Option<String>,
    /// Radiance multiplier of the environment map.
    pub environment_intensity: f64,
    /// Turn of the environment map about +y, in degrees.
    pub environment_rotation: f64,
    /// The decoded map (loaded by `marcher-scene`; not part of the file).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub environment_image: Option<std::sync::Arc<crate::environment::EnvironmentMap>>,
}

impl Default for Background {
    fn default() -> Self {
        Background {
            color: [0.02, 0.02, 0.03],
            top: None,
            light: 0.0,
            environment: None,
            environment_intensity: 1.0,
            environment_rotation: 0.0,
            environment_image: None,
        }
    }
}

/// Transfer function of the 8/16-bit output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Encoding {
    /// The sRGB curve (what displays expect).
    #[default]
    Srgb,
    /// Linear values written as they are (for comparison with linear renderers).
    Linear,
}

/// How linear light above 1 is brought into the displayable range before encoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ToneMap {
    /// Values are clipped at 1.
    #[default]
    None,
    /// x / (1 + x) per channel.
    Reinhard,
    /// The ACES filmic curve (Narkowicz's fit), per channel.
    Aces,
}

impl ToneMap {
    /// Linear light `x` mapped into [0, 1] by the curve (`None` leaves it as it is, for the
    /// encoder to clip); negative values and NaN give 0, +∞ gives 1.
    #[inline(always)]
    pub fn apply(self, x: f32) -> f32 {
        match self {
            ToneMap::None => x,
            ToneMap::Reinhard => {
                let x = if x > 0.0 { x.min(1e30) } else { 0.0 };
                x / (1.0 + x)
            }
            ToneMap::Aces => {
                let x = if x > 0.0 { x.min(1e18) } else { 0.0 };
                ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).min(1.0)
            }
        }
    }
}

/// What the encoders do to linear light (exposure already applied by the renderer): tone
/// map it, then encode it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Transfer {
    /// The transfer function of the 8/16-bit values.
    pub encoding: Encoding,
    /// The curve applied first.
    pub tone_map: ToneMap,
}

impl From<Encoding> for Transfer {
    fn from(encoding: Encoding) -> Self {
        Transfer {
            encoding,
            tone_map: ToneMap::None,
        }
    }
}

/// Pixel encoding of the output.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(Serialize, Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Output {
    /// Transfer function.
    pub encoding: Encoding,
    /// Bits per channel of the PNG: 8 or 16.
    pub bit_depth: u32,
    /// Exposure in stops: the renderer scales light by 2^exposure (the EXR's colour too),
    /// before the PNG's tone mapping.
    pub exposure: f64,
    /// The tone-mapping curve of the PNG (the EXR keeps linear light).
    pub tone_map: ToneMap,
    /// Denoise the colour with Open Image Denoise (guided by the albedo and normal) before
    /// writing it.
    pub denoise: bool,
}

impl Output {
    /// What the encoders do to linear light.
    pub fn transfer(&self) -> Transfer {
        Transfer {
            encoding: self.encoding,
            tone_map: self.tone_map,
        }
    }
}

impl Default for Output {
    fn default() -> Self {
        Output {
            encoding: Encoding::Srgb,
            bit_depth: 8,
            exposure: 0.0,
            tone_map: ToneMap::None,
            denoise: false,
        }
    }
}
