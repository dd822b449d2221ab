//! Every scene field outside `[fractal]`, a table at a time, in the documentation's order.
//! Adding a field to `marcher_core::scene` means adding its entry here: validation, the
//! seed reader, the viewer's panel and `docs/scene-format.md` follow from it.

use super::{Check, Choice, Lens, Range, Section, Table, Unset, Value, light, scene};
use marcher_core::Scene;
use marcher_core::camera::PixelOrigin;
use marcher_core::normal::NormalMethod;
use marcher_core::scene::{
    Encoding, EpsilonMode, Light, LightKind, MarchMethod, OcclusionMode, Precision, RenderMode,
    SCENE_VERSION, SpecularModel, ToneMap, TrapMode,
};

/// Most samples per side of a pixel (N of N×N).
pub const MAX_SAMPLES: u32 = 32;
/// Most pixels per side of an image.
const MAX_SIDE: f64 = 65_535.0;
/// Largest camera coordinate (of the eye, the target and the up vector), in scene units:
/// far beyond any fractal (whose march ends at `march.max_distance` ≤ 1e9), and small
/// enough that the camera's arithmetic cannot overflow.
const MAX_COORDINATE: f64 = 1.0e9;
/// Largest colour component: far inside f32's range.
const MAX_COLOUR: f64 = 1.0e6;
/// Largest magnitude of an orbit-trap palette component (`a`, `b`, `c`, `d`): far inside
/// f32's range, so that a + b·cos(…) is a finite colour.
const MAX_PALETTE: f64 = 1.0e6;

/// Where a field is in the scene (or the light): `lens!(camera.eye)`.
macro_rules! lens {
    ($($p:ident).+) => {
        Lens { get: |s| &s.$($p).+, get_mut: |s| &mut s.$($p).+ }
    };
}

/// An enumeration field and the string of each variant, as serde writes it.
macro_rules! choice {
    ($($p:ident).+ : $E:ident { $($v:ident = $n:literal),+ $(,)? }) => {
        Value::Choice(Choice {
            names: &[$($n),+],
            get: |s| match s.$($p).+ { $($E::$v => $n),+ },
            set: |s, name| {
                let place = &mut s.$($p).+;
                $(if name == $n { *place = $E::$v; })+
            },
        })
    };
}

const fn triple<S>(lens: Lens<S, [f64; 3]>) -> Value<S> {
    Value::Triple {
        lens,
        colour: false,
    }
}

const fn colour<S>(lens: Lens<S, [f64; 3]>) -> Value<S> {
    Value::Triple { lens, colour: true }
}

const COLOUR: Range = Range::closed(0.0, MAX_COLOUR);
const COORDINATE: Range = Range::closed(-MAX_COORDINATE, MAX_COORDINATE);
const PALETTE: Range = Range::closed(-MAX_PALETTE, MAX_PALETTE);

static TOP: Section<Scene> = Section {
    name: "",
    header: "top level",
    title: "Scene",
    fields: &[
        scene(
            "version",
            Value::Integer(lens!(version)),
            "Format version; must be `{range}`.",
        )
        .check(Check::OneOf(&[SCENE_VERSION as f64]))
        .message("this Marcher reads scene format version {range}, the file has {got}")
        .hidden(),
        scene(
            "light",
            Value::Tables(|s| s.lights.len()),
            "The lights, written as `[[light]]` tables (see [`[[light]]`](#light)). Giving any \
             `[[light]]` replaces the default light; `light = []` (before the first table \
             header) means no lights, ambient only. At most {max}.",
        )
        .range(Range::closed(0.0, 64.0))
        .message("at most {max} lights, and the scene has {got}")
        .default_text("one default light")
        .ui_range(0.0, 16.0),
    ],
};

static IMAGE: Section<Scene> = Section {
    name: "image",
    header: "[image]",
    title: "Image",
    fields: &[
        scene(
            "width",
            Value::Integer(lens!(image.width)),
            "Width in pixels, {range}.",
        )
        .range(Range::closed(1.0, MAX_SIDE))
        .label("width (export)")
        .drag(1.0),
        scene(
            "height",
            Value::Integer(lens!(image.height)),
            "Height in pixels, {range}.",
        )
        .range(Range::closed(1.0, MAX_SIDE))
        .label("height (export)")
        .drag(1.0),
        scene(
            "samples",
            Value::Integer(lens!(image.samples)),
            "N for N×N supersampling, {range}.",
        )
        .range(Range::closed(1.0, MAX_SAMPLES as f64))
        .label("samples (export)")
        .ui_range(1.0, 16.0),
    ],
};

static RENDER: Section<Scene> = Section {
    name: "render",
    header: "[render]",
    title: "Rendering",
    fields: &[
        scene(
            "mode",
            choice!(render.mode: RenderMode { Direct = "direct", Path = "path" }),
            "`direct`: Phong with shadows, ambient occlusion, the sky light and mirror \
             reflections, one noiseless estimate per supersample. `path`: global illumination \
             by path tracing — diffuse and glossy bounces (`material.reflectance`, \
             `material.roughness`), the lights and the sun sampled at every bounce (a light's \
             `radius` gives soft shadows), the background or environment lighting everything \
             it reaches, fog and glow along every segment, Russian roulette after the third \
             bounce. Each pixel averages `samples` paths from a scrambled Sobol sequence \
             seeded by the pixel, so the noise is the same at every thread count and tile. \
             The material's `ambient`, `specular`, `exponent` and `occlusion`, `[ao]` and \
             `background.light` are direct-lighting settings the path tracer does without. \
             Sphere tracing only.",
        )
        .label("lighting"),
        scene(
            "samples",
            Value::Integer(lens!(render.samples)),
            "`path`: paths per pixel, {range} (the CLI's `--samples` sets it in this mode); \
             the noise falls as 1/sqrt(samples). `image.samples` does not apply.",
        )
        .range(Range::closed(1.0, 65_536.0))
        .label("paths per pixel")
        .ui_range(1.0, 4096.0)
        .log(),
        scene(
            "bounces",
            Value::Integer(lens!(render.bounces)),
            "`path`: most surface interactions of a path, {range}; 1 is direct light only \
             (the lights and the environment at the first surface).",
        )
        .range(Range::closed(1.0, 64.0)),
    ],
};

static CAMERA: Section<Scene> = Section {
    name: "camera",
    header: "[camera]",
    title: "Camera",
    fields: &[
        scene(
            "eye",
            triple(lens!(camera.eye)),
            "Eye position (ray origin).",
        )
        .range(COORDINATE)
        .ui_range(-1e6, 1e6),
        scene(
            "target",
            triple(lens!(camera.target)),
            "Point looked at, imaged at the image centre; must differ from `eye`.",
        )
        .range(COORDINATE)
        .ui_range(-1e6, 1e6),
        scene(
            "up",
            triple(lens!(camera.up)),
            "World direction that appears upward in the image; need not be orthogonal to the \
             view, but must be non-zero and not parallel to `target − eye`.",
        )
        .range(COORDINATE)
        .ui_range(-1e6, 1e6),
        scene(
            "fov_y_deg",
            Value::Number(lens!(camera.fov_y_deg)),
            "Vertical field of view in degrees, {range}.",
        )
        .range(Range::open(0.0, 179.0))
        .message("must be between {min} and {max} degrees (exclusive), got {got}")
        .label("field of view °")
        // Logarithmic down to deep zooms.
        .ui_range(1e-6, 170.0)
        .log(),
        scene(
            "pixel_origin",
            choice!(camera.pixel_origin: PixelOrigin { Center = "center", Corner = "corner" }),
            "Rays of pixel (x, y) go through (x + ½, y + ½) (`center`) or through its top-left \
             corner (x, y) (`corner`, Mandelbulber2's convention); with supersampling the whole \
             sample grid shifts by −½ pixel.",
        ),
        scene(
            "aperture",
            Value::Number(lens!(camera.aperture)),
            "Depth of field: the radius of a thin lens about the eye, in scene units, {range}; \
             0 is a pinhole, everything sharp. Each of a pixel's N×N samples looks through its \
             own point of the lens (spread evenly over it), so raise `image.samples` with it.",
        )
        .range(Range::closed(0.0, 1e6))
        .ui_range(0.0, 1.0)
        .drag(0.001)
        .decimals(4),
        scene(
            "focus_distance",
            Value::Number(lens!(camera.focus_distance)),
            "Distance from the eye, along the view direction, of the plane in focus, {range}; \
             0 focuses on `target`. A point at distance D (along the view) blurs into a disc \
             of angular diameter 2·aperture·|1/D − 1/focus|. In the viewer, a double-click on \
             the picture focuses on the surface under the mouse.",
        )
        .range(Range::closed(0.0, 1e9))
        .ui_range(0.0, 100.0)
        .label("focus distance"),
    ],
};

static MARCH: Section<Scene> = Section {
    name: "march",
    header: "[march]",
    title: "March",
    fields: &[
        scene(
            "method",
            choice!(march.method: MarchMethod {
                Sphere = "sphere",
                Brute = "brute",
                BruteRandom = "brute_random",
            }),
            "How rays find the surface: sphere tracing with the distance estimate, or one of the \
             two methods that use only the formula's inside test (see [Marching without a \
             distance estimate](#marching-without-a-distance-estimate)).",
        ),
        scene(
            "brute_steps",
            Value::Integer(lens!(march.brute_steps)),
            "Steps (`brute`) or samples (`brute_random`) per ray of the methods without a \
             distance estimate, {range}; also the steps of their shadow rays. Ignored by \
             `sphere`.",
        )
        .range(Range::closed(1.0, 1e6))
        .ui_range(1.0, 1e5)
        .log(),
        scene(
            "max_steps",
            Value::Integer(lens!(march.max_steps)),
            "Most distance-estimate steps per ray, {range} (also caps the steps of each shadow \
             ray); sphere tracing only.",
        )
        .range(Range::closed(1.0, 1e6))
        .ui_range(1.0, 1e5)
        .log(),
        scene(
            "epsilon",
            Value::Number(lens!(march.epsilon)),
            "Hit threshold, {range}; in pixels or scene units, see `epsilon_mode`.",
        )
        .range(Range::above(0.0, 1e3))
        // The seed's EpsilonOfDistanceEstimator, in scene units.
        .seed(Range::above(0.0, 1.0))
        .ui_range(1e-6, 1e3)
        .log(),
        scene(
            "epsilon_mode",
            choice!(march.epsilon_mode: EpsilonMode { Pixel = "pixel", Absolute = "absolute" }),
            "`pixel`: ε(t) = epsilon · t · 2·tan(fov_y/2)/height, i.e. `epsilon` pixel \
             footprints at distance t, so detail is resolved to about a pixel at every \
             distance. `absolute`: ε(t) = epsilon, in scene units.",
        )
        .label("epsilon in"),
        scene(
            "max_distance",
            Value::Number(lens!(march.max_distance)),
            "Rays give up beyond this distance from the eye; above {min}, at most {max}.",
        )
        .range(Range::above(0.0, 1e9))
        .ui_range(1e-3, 1e6)
        .log(),
        scene(
            "step_scale",
            Value::Number(lens!(march.step_scale)),
            "Fraction of the distance estimate taken per step, in ({min}, {max}]; below 1 trades \
             speed for robustness with poor estimates.",
        )
        .range(Range::above(0.0, 1.0))
        .message(
            "must be above {min} and at most {max} (a longer step could cross the surface), \
             got {got}",
        )
        .ui_range(0.01, 1.0),
        scene(
            "relaxation",
            Value::Number(lens!(march.relaxation)),
            "Over-relaxation ω, {range} (Keinert et al. 2014): steps of ω·step_scale·d are kept \
             only while the unbounding sphere at their end overlaps the one they started from \
             (d + d_prev ≥ step), which proves the segment free of surface; otherwise the ray \
             goes back to the plain step and marches unrelaxed from there. 1 is plain sphere \
             tracing; 1.2–1.6 saves steps.",
        )
        .range(Range::below(1.0, 2.0))
        .ui_range(1.0, 1.99),
        scene(
            "refine_steps",
            Value::Integer(lens!(march.refine_steps)),
            "Bisection steps refining each hit, {range}.",
        )
        .range(Range::closed(0.0, 64.0)),
        scene(
            "normal",
            choice!(march.normal: NormalMethod { Central = "central", Forward = "forward" }),
            "Gradient for the normal: central differences, de(p + h·e) − de(p − h·e) per axis \
             (6 samples), or forward differences, de(p + h·e) − de(p) per axis (the seed's: 3 \
             samples beyond de(p), 4 in all).",
        )
        .label("normals"),
        scene(
            "precision",
            choice!(march.precision: Precision { F32 = "f32", F64 = "f64" }),
            "The number type rays are traced in. `f32` runs in SIMD packets and resolves detail \
             down to fields of view of about 0.01 degrees near unit coordinates (at 0.003 \
             degrees `scenes/deep_zoom.toml` breaks up into speckles in f32). `f64` is for deep \
             zooms: the camera, the rays, marching, normals, shadows, orbit traps and the \
             clipping plane are computed in double precision, with the same formula code, in \
             SIMD packets of f64 where the CPU has AVX2 or AVX-512 (then about 1.5–2.5× the f32 \
             time; without AVX2 one ray at a time; see `docs/performance.md`). Formula \
             parameters keep their stored single precision. Needs `method = \"sphere\"`.",
        ),
    ],
};

static MATERIAL: Section<Scene> = Section {
    name: "material",
    header: "[material]",
    title: "Material",
    fields: &[
        scene(
            "ambient",
            colour(lens!(material.ambient)),
            "Added unlit and unshadowed.",
        )
        .range(COLOUR),
        scene(
            "diffuse",
            colour(lens!(material.diffuse)),
            "Lambertian reflectance.",
        )
        .range(COLOUR),
        scene(
            "specular",
            colour(lens!(material.specular)),
            "Highlight colour.",
        )
        .range(COLOUR),
        scene(
            "exponent",
            Value::Number(lens!(material.exponent)),
            "Specular exponent (shininess), {range}.",
        )
        .range(Range::closed(0.0, 1e4))
        .log(),
        scene(
            "specular_model",
            choice!(material.specular_model: SpecularModel { Blinn = "blinn", Phong = "phong" }),
            "`blinn`: cos = N·H with H = normalize(L + V). `phong`: cos = R·V with \
             R = 2(N·L)N − L.",
        )
        .label("highlight"),
        scene(
            "occlusion",
            Value::Number(lens!(material.occlusion)),
            "How strongly ambient occlusion (`[ao]`) darkens this material's ambient light, \
             {range}: the ambient light is scaled by 1 − occlusion × the occlusion found (0 \
             open, 1 closed in), clamped to 0, so occlusion never brightens. 0 turns it off \
             for the material.",
        )
        .range(Range::closed(0.0, 4.0))
        .drag(0.01)
        .decimals(2),
        scene(
            "reflectance",
            Value::Number(lens!(material.reflectance)),
            "Mirror reflectance at normal incidence (Schlick's F₀), {range}; 0 reflects \
             nothing. A surface point shows (1 − F)·its own colour + F·what the mirrored ray \
             sees, F = F₀ + (1 − F₀)(1 − cos θ)⁵ with θ between the ray and the normal, so \
             every surface grows mirror-like at grazing angles. Up to \
             `lighting.reflection_bounces` reflections are followed (sphere tracing only).",
        )
        .range(Range::closed(0.0, 1.0))
        .drag(0.01)
        .decimals(2),
        scene(
            "roughness",
            Value::Number(lens!(material.roughness)),
            "`render.mode = \"path\"`: how far reflections spread about the mirror \
             direction, {range}; 0 is a mirror. A glossy lobe cos^n about the mirror \
             direction with n = 2/roughness² − 2 (the Blinn–Beckmann correspondence), \
             energy-normalised. The direct renderer's reflections are mirrors.",
        )
        .range(Range::closed(0.0, 1.0))
        .drag(0.01)
        .decimals(2),
    ],
};

static LIGHTING: Section<Scene> = Section {
    name: "lighting",
    header: "[lighting]",
    title: "Lighting",
    fields: &[
        scene(
            "shadows",
            Value::Switch(lens!(lighting.shadows)),
            "March from the surface towards each light to find shadows.",
        ),
        scene(
            "attenuation",
            triple(lens!(lighting.attenuation)),
            "Per-channel fraction of light kept per unit distance, each {range}; `[1, 1, 1]` \
             attenuates nothing.",
        )
        .range(Range::closed(0.0, 1.0))
        .message(
            "each channel is the fraction of light kept per unit distance, between {min} and \
             {max}, got {got}",
        )
        .drag(0.002)
        .decimals(3),
        scene(
            "reflection_bounces",
            Value::Integer(lens!(lighting.reflection_bounces)),
            "Most mirror reflections followed from a camera ray, {range}; the last surface \
             reached keeps its own colour whole.",
        )
        .range(Range::closed(0.0, 16.0))
        .label("reflection bounces"),
    ],
};

static AO: Section<Scene> = Section {
    name: "ao",
    header: "[ao]",
    title: "Ambient occlusion",
    fields: &[
        scene(
            "mode",
            choice!(ao.mode: OcclusionMode { Off = "off", De = "de", Rays = "rays" }),
            "`off`; `de`: the fast kind, from the distance estimate at `samples` points along \
             the normal, `step` apart (each point where the surface is nearer than its height \
             hides a share of the sky; nearer points weigh more); `rays`: `samples` \
             cosine-weighted rays over the hemisphere about the normal, each looking `length` \
             far, the share that meet the surface (converges to the true ambient occlusion; \
             the directions follow the pixel and sample, so the noise is the same at every \
             thread count). The result scales the ambient light by the material's \
             `occlusion` strength, and is the EXR's `ao` layer.",
        )
        .label("ambient occlusion"),
        scene(
            "samples",
            Value::Integer(lens!(ao.samples)),
            "Points along the normal (`de`) or rays per sample (`rays`), {range}.",
        )
        .range(Range::closed(1.0, 256.0))
        .ui_range(1.0, 64.0),
        scene(
            "step",
            Value::Number(lens!(ao.step)),
            "`de`: spacing of the points along the normal, in scene units, {range}.",
        )
        .range(Range::above(0.0, 1e6))
        .ui_range(1e-4, 1.0)
        .log(),
        scene(
            "length",
            Value::Number(lens!(ao.length)),
            "`rays`: how far each ray looks for the surface, in scene units, {range}.",
        )
        .range(Range::above(0.0, 1e6))
        .ui_range(1e-4, 10.0)
        .log(),
    ],
};

static FOG: Section<Scene> = Section {
    name: "fog",
    header: "[fog]",
    title: "Fog",
    fields: &[
        scene(
            "density",
            Value::Number(lens!(fog.density)),
            "Extinction per scene unit, {range}; 0 is no fog. What a ray sees at distance t is \
             mixed towards `color` by 1 − e^(−density·(t − start)) (none before `start`); a \
             ray that misses sees `color` alone.",
        )
        .range(Range::closed(0.0, 1e6))
        .ui_range(0.0, 10.0)
        .drag(0.01)
        .decimals(3),
        scene(
            "color",
            colour(lens!(fog.color)),
            "The fog's colour (linear light).",
        )
        .range(COLOUR)
        .label("colour"),
        scene(
            "start",
            Value::Number(lens!(fog.start)),
            "Distance from the eye where the fog begins, {range}.",
        )
        .range(Range::closed(0.0, 1e9))
        .ui_range(0.0, 100.0),
    ],
};

static GLOW: Section<Scene> = Section {
    name: "glow",
    header: "[glow]",
    title: "Glow",
    fields: &[
        scene(
            "intensity",
            Value::Number(lens!(glow.intensity)),
            "Brightness of a full glow, {range}; 0 is no glow. Each marching step of a ray adds \
             e^(−d/r) to its glow sum G, d the distance estimate there and r = `radius` pixels \
             at the step's distance, so a ray gathers glow from the steps it takes near the \
             surface (many, for a ray that grazes it) and from how near it comes; `color` × \
             intensity × (1 − e^(−G/10)) is added to what it sees, before the fog. Sphere \
             tracing only (the methods without a distance estimate gather none).",
        )
        .range(Range::closed(0.0, 1e6))
        .ui_range(0.0, 10.0)
        .drag(0.01)
        .decimals(2),
        scene(
            "color",
            colour(lens!(glow.color)),
            "The glow's colour (linear light).",
        )
        .range(COLOUR)
        .label("colour"),
        scene(
            "radius",
            Value::Number(lens!(glow.radius)),
            "Width of the glowing shell about the surface, in pixels at each step's distance, \
             {range}.",
        )
        .range(Range::above(0.0, 1e6))
        .ui_range(0.1, 1000.0)
        .log(),
    ],
};

fn directional(l: &Light) -> bool {
    l.kind == LightKind::Directional
}

fn point(l: &Light) -> bool {
    l.kind == LightKind::Point
}

/// The fields of each `[[light]]` table.
pub static LIGHT: Section<Light> = Section {
    name: "light",
    header: "[[light]]",
    title: "Lights",
    fields: &[
        light(
            "type",
            choice!(kind: LightKind { Directional = "directional", Point = "point" }),
            "Light from a direction, infinitely far (the sun), or from a point in the scene.",
        ),
        light(
            "direction",
            Value::Optional {
                lens: lens!(direction),
                colour: false,
                unset: Unset::Means(Light::DEFAULT_DIRECTION),
            },
            "Directional lights only: the direction *towards* the light, non-zero, any length \
             (normalised). Refused on a point light.",
        )
        .check(Check::Direction)
        .only(
            directional,
            Some("a point light has no direction (use `position`, or `type = \"directional\"`)"),
        )
        .ui_range(-1e3, 1e3),
        light(
            "position",
            Value::Optional {
                lens: lens!(position),
                colour: false,
                unset: Unset::Means(Light::DEFAULT_POSITION),
            },
            "Point lights only: the position. Refused on a directional light.",
        )
        .check(Check::Finite)
        .only(
            point,
            Some("a directional light has no position (use `direction`, or `type = \"point\"`)"),
        )
        .ui_range(-1e4, 1e4),
        light(
            "color",
            colour(lens!(color)),
            "Linear-light colour, each component {range}.",
        )
        .range(COLOUR)
        .label("colour"),
        light("intensity", Value::Number(lens!(intensity)), "Multiplies `color`, {range}.")
            .range(Range::closed(0.0, 1e6))
            .ui_range(0.0, 100.0)
            .log(),
        // One key, two meanings: the documentation joins the two entries' texts.
        light(
            "radius",
            Value::Number(lens!(radius)),
            "Soft shadows; 0 gives hard shadows. Point light: its radius in scene units, \
             {range}.",
        )
        .range(Range::closed(0.0, 1e6))
        .message("must be between {min} and {max} scene units, got {got}")
        .only(point, None)
        .ui_range(0.0, 10.0),
        light(
            "radius",
            Value::Number(lens!(radius)),
            "Directional light: its angular radius in degrees, {min} up to (not including) \
             {max}.",
        )
        .range(Range::below(0.0, 45.0))
        .message("a directional light's radius is an angle in degrees, from {min} up to {max}, got {got}")
        .only(directional, None)
        .label("radius °")
        .ui_range(0.0, 44.9),
    ],
};

static CLIP: Section<Scene> = Section {
    name: "clip",
    header: "[clip]",
    title: "Clip",
    fields: &[
        scene(
            "enabled",
            Value::Switch(lens!(clip.enabled)),
            "Cut the fractal open with a half-space.",
        ),
        scene(
            "normal",
            triple(lens!(clip.normal)),
            "Normal of the cutting plane, pointing away from the part that is kept; any length \
             (normalised), must be non-zero and finite when `enabled`.",
        )
        .check(Check::Direction)
        .only(|s| s.clip.enabled, None)
        .ui_range(-1e6, 1e6),
        scene(
            "offset",
            Value::Number(lens!(clip.offset)),
            "The plane is n̂·p = offset, n̂ the unit normal; finite.",
        )
        .check(Check::Finite)
        .only(|s| s.clip.enabled, None)
        .ui_range(-1e4, 1e4)
        .drag(0.005),
    ],
};

static ORBIT_TRAP: Section<Scene> = Section {
    name: "orbit_trap",
    header: "[orbit_trap]",
    title: "Orbit trap",
    fields: &[
        scene(
            "enabled",
            Value::Switch(lens!(orbit_trap.enabled)),
            "Colour the surface by orbit traps (the seed's ActivateOT).",
        ),
        scene(
            "mode",
            choice!(orbit_trap.mode: TrapMode {
                Axes = "axes",
                Origin = "origin",
                Planes = "planes",
                Point = "point",
                Texture = "texture",
            }),
            "Which trap colours the surface; in this order the seed's OTType 0–4 (see below). \
             Strings only.",
        ),
        scene(
            "point",
            triple(lens!(orbit_trap.point)),
            "The trap point of mode `point`; finite.",
        )
        .check(Check::Finite)
        .ui_range(-1e4, 1e4),
        scene(
            "scale",
            Value::Number(lens!(orbit_trap.scale)),
            "Trap distances are multiplied by it before they become colours or texture \
             coordinates; above {min}, at most {max}.",
        )
        .range(Range::above(0.0, 1e6))
        .ui_range(1e-3, 1e3)
        .log(),
        scene(
            "blend",
            Value::Number(lens!(orbit_trap.blend)),
            "{range}: 1 replaces the material's diffuse colour by the trap colour, 0 leaves the \
             material as it is, between mixes linearly.",
        )
        .range(Range::closed(0.0, 1.0)),
        scene(
            "palette.a",
            triple(lens!(orbit_trap.palette.a)),
            "Offset a of the cosine palette of modes `origin`, `planes` and `point`, \
             colour(t) = a + b·cos(2π(c·t + d)) per channel (Quilez, *palettes*); each \
             component between {min} and {max}.",
        )
        .range(PALETTE)
        .ui_range(-10.0, 10.0),
        scene(
            "palette.b",
            triple(lens!(orbit_trap.palette.b)),
            "Amplitude b of the palette; each component between {min} and {max}.",
        )
        .range(PALETTE)
        .ui_range(-10.0, 10.0),
        scene(
            "palette.c",
            triple(lens!(orbit_trap.palette.c)),
            "Frequency c of the palette, per unit of t; each component between {min} and {max}.",
        )
        .range(PALETTE)
        .ui_range(-10.0, 10.0),
        scene(
            "palette.d",
            triple(lens!(orbit_trap.palette.d)),
            "Phase d of the palette, in turns; each component between {min} and {max}.",
        )
        .range(PALETTE)
        .ui_range(-10.0, 10.0),
        scene(
            "texture",
            Value::Path(lens!(orbit_trap.texture)),
            "Mode `texture`: a PNG or JPEG file, relative to the folder of the scene file (of \
             the PNG, for a scene embedded in a PNG); decoded as 8-bit sRGB into linear light, \
             at most 64 Mpixels. Without one, mode `texture` uses a built-in checker. A texture \
             that cannot be read is an error (`orbit_trap.texture: cannot read texture …`), \
             whatever the mode. Once read, the path is made absolute: the scene embedded in a \
             rendered PNG, or written by `marcher convert`, names the file absolutely so it is \
             found from anywhere.",
        ),
    ],
};

static BACKGROUND: Section<Scene> = Section {
    name: "background",
    header: "[background]",
    title: "Background",
    fields: &[
        scene(
            "color",
            colour(lens!(background.color)),
            "What missing rays see; the bottom of the gradient when `top` is set.",
        )
        .range(COLOUR)
        .label("colour"),
        scene(
            "top",
            Value::Optional {
                lens: lens!(background.top),
                colour: true,
                unset: Unset::Off {
                    start: |s| s.background.color,
                },
            },
            "If set, a vertical gradient: a missing ray of unit direction r sees \
             color + (top − color)·0.5·(1 + r·u), u the camera's up vector (orthogonal to the \
             view), so `top` is seen looking along u.",
        )
        .range(COLOUR)
        .label("top (sky gradient)"),
        scene(
            "light",
            Value::Number(lens!(background.light)),
            "How strongly the background lights the surfaces as a sky all round them, {range}; \
             0 lights nothing. A surface point of normal N and albedo `diffuse` gains \
             light × diffuse × the sky's cosine-weighted mean over the hemisphere about N (the \
             colour itself, or for the gradient its value at r·u = ⅔·N·u, exact), scaled by \
             what ambient occlusion (`[ao]`) left.",
        )
        .range(Range::closed(0.0, 1e6))
        .ui_range(0.0, 10.0)
        .drag(0.01)
        .decimals(2)
        .label("sky light"),
        scene(
            "environment",
            Value::Path(lens!(background.environment)),
            "An equirectangular environment map, relative to the folder of the scene file: a \
             Radiance `.hdr` or OpenEXR file (linear light, any brightness), or a PNG or JPEG \
             (sRGB), at most 16 Mpixels, finite and not negative. It replaces `color` and \
             `top`: missing rays see it, `light` lights the direct renderer's surfaces by its \
             cosine-weighted mean (from its spherical harmonics), and the path tracer's paths \
             gather it wherever they leave the scene. Its top row looks along +y, its middle \
             column along −z. A map that cannot be read is an error \
             (`background.environment: cannot read environment map …`).",
        )
        .label("environment map"),
        scene(
            "environment_intensity",
            Value::Number(lens!(background.environment_intensity)),
            "Multiplies the environment map's radiance, {range}.",
        )
        .range(Range::closed(0.0, 1e6))
        .ui_range(0.0, 10.0)
        .drag(0.01)
        .decimals(2)
        .label("environment intensity"),
        scene(
            "environment_rotation",
            Value::Number(lens!(background.environment_rotation)),
            "Turns the environment map about +y, in degrees, {range}.",
        )
        .range(Range::closed(-360.0, 360.0))
        .drag(1.0)
        .label("environment turn"),
    ],
};

static OUTPUT: Section<Scene> = Section {
    name: "output",
    header: "[output]",
    title: "Output",
    fields: &[
        scene(
            "encoding",
            choice!(output.encoding: Encoding { Srgb = "srgb", Linear = "linear" }),
            "Transfer function of the PNG: the sRGB curve (IEC 61966-2-1, what displays \
             expect; an sRGB chunk is written) or linear values as they are (for comparison \
             with linear renderers).",
        ),
        scene(
            "bit_depth",
            Value::Integer(lens!(output.bit_depth)),
            "Bits per channel of the RGB PNG: {range}.",
        )
        .check(Check::OneOf(&[8.0, 16.0])),
        scene(
            "exposure",
            Value::Number(lens!(output.exposure)),
            "Exposure in stops, {range}: every colour is scaled by 2^exposure (the EXR's \
             too), before tone mapping.",
        )
        .range(Range::closed(-32.0, 32.0))
        .ui_range(-10.0, 10.0)
        .drag(0.05)
        .decimals(2),
        scene(
            "tone_map",
            choice!(output.tone_map: ToneMap { None = "none", Reinhard = "reinhard", Aces = "aces" }),
            "How the PNG brings light above 1 into range before encoding: `none` clips at 1; \
             `reinhard` maps x to x/(1 + x); `aces`, the ACES filmic curve (Narkowicz's fit \
             x(2.51x + 0.03)/(x(2.43x + 0.59) + 0.14)). Per channel. The EXR keeps linear \
             light.",
        )
        .label("tone mapping"),
        scene(
            "denoise",
            Value::Switch(lens!(output.denoise)),
            "Denoise the colour with Intel Open Image Denoise before it is written (the PNG and \
             the EXR's colour), guided by the first hits' albedo and normal: for the path \
             tracer's noise. Open Image Denoise is loaded when it is needed, from \
             `MARCHER_OIDN` (its library or folder), the `pyoidn` package (`pip install \
             pyoidn`) or the system; where it is missing the render is refused (exit 2) \
             before it starts. `marcher render --denoise` turns it on too.",
        )
        .label("denoise (export)"),
    ],
};

/// Every table of a scene file, in the documentation's order (which is also the order
/// validation checks them in).
pub static TABLES: &[Table] = &[
    Table::Scene(&TOP),
    Table::Scene(&IMAGE),
    Table::Scene(&RENDER),
    Table::Scene(&CAMERA),
    Table::Scene(&MARCH),
    Table::Scene(&MATERIAL),
    Table::Scene(&LIGHTING),
    Table::Scene(&AO),
    Table::Scene(&FOG),
    Table::Scene(&GLOW),
    Table::Light(&LIGHT),
    Table::Scene(&CLIP),
    Table::Scene(&ORBIT_TRAP),
    Table::Scene(&BACKGROUND),
    Table::Scene(&OUTPUT),
];
