//! Marcher's GPU back end: the CPU engine's pictures from WGSL compute shaders through
//! wgpu (Vulkan, Metal or DX12).
//!
//! [`Gpu::new`] finds an adapter; [`Gpu::render`] renders a scene into the same
//! [`Film`] the CPU engine fills, tile by tile within the device's limits;
//! [`Gpu::de_values`] evaluates a fractal's distance estimate at given points (what the
//! parity tests compare with the CPU's). [`supports`] says whether the GPU kernel has
//! every feature a scene uses; the front ends fall back to the CPU where it has not.
//!
//! The shader is assembled per scene shape (`shader.rs`) and its pipeline compiled once
//! and cached; the scene's numbers travel in buffers, so a changed parameter reuses it.

mod hybrid;
mod shader;

use glam::Vec3;
use marcher_core::camera::PixelOrigin;
use marcher_core::fractal::Fractal;
use marcher_core::normal::NormalMethod;
use marcher_core::scene::{
    EpsilonMode, LightKind, MarchMethod, OcclusionMode, Precision, RenderMode, Scene,
    SpecularModel, TrapMode,
};
use marcher_render::{Aovs, Film};
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The pixel kernel: direct lighting and the path tracer.
pub(crate) const KERNEL: &str = concat!(
    include_str!("wgsl/kernel.wgsl"),
    "\n",
    include_str!("wgsl/path.wgsl")
);

/// Floats per pixel in the kernel's film buffer with the AOVs, and without them.
const STRIDE: usize = 12;
const COLOR_STRIDE: usize = 3;

/// Which engine renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DeviceChoice {
    /// A hardware GPU where one is found and the scene's features are all on it, else the
    /// CPU.
    #[default]
    Auto,
    /// The CPU engine.
    Cpu,
    /// Any GPU adapter (software ones such as lavapipe included), or an error.
    Gpu,
}

impl std::str::FromStr for DeviceChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(DeviceChoice::Auto),
            "cpu" => Ok(DeviceChoice::Cpu),
            "gpu" => Ok(DeviceChoice::Gpu),
            _ => Err(format!("unknown device `{s}`: expected auto, cpu or gpu")),
        }
    }
}

/// What went wrong on the GPU.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter was found (or, for `auto`, no hardware one).
    #[error("no GPU adapter was found{0}")]
    NoAdapter(String),
    /// The adapter would not give a device.
    #[error("the GPU adapter `{adapter}` gave no device: {message}")]
    NoDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's message.
        message: String,
    },
    /// The scene uses a feature the GPU kernel does not have.
    #[error("the GPU back end does not render {0} yet")]
    Unsupported(String),
    /// The device reported an error (out of memory, a shader it could not compile).
    #[error("the GPU failed: {0}")]
    Device(String),
    /// The device was lost mid-render (a driver reset, a removed GPU).
    #[error("the GPU device was lost: {0}")]
    Lost(String),
    /// The render was cancelled.
    #[error("the render was cancelled")]
    Cancelled,
}

/// Whether the GPU kernel renders every feature `scene` uses; `Err` names the first it
/// lacks.
pub fn supports(scene: &Scene) -> Result<(), GpuError> {
    let no = |what: &str| Err(GpuError::Unsupported(what.to_string()));
    if scene.march.method != MarchMethod::Sphere {
        return no("marching without a distance estimate (`march.method`)");
    }
    if scene.march.precision == Precision::F64 {
        return no("double precision (`march.precision = \"f64\"`)");
    }
    if scene.background.environment_image.is_some() {
        return no("environment maps (`background.environment`)");
    }
    if let Fractal::Julia2d(_) = scene.fractal {
        // Measured: at the shipped views' 500–1000 iterations, 0.8 % of the pixels escape
        // or not by the f32 rounding of their starting point (the CPU draws the plane in
        // f64), above the 0.1 % the parity tests allow.
        return no("the 2D Julia sets (iterated in f64 on the CPU)");
    }
    if let Some(view) = scene.fractal.plane() {
        // f32 plane coordinates resolve about 2⁻²⁰ of the view's distance from 0.
        let pixel = view.width / scene.image.width.max(1) as f32;
        let at = view.center[0].abs().max(view.center[1].abs()).max(1.0);
        if pixel < at * 2f32.powi(-17) {
            return no("a zoom into the plane deeper than f32 resolves");
        }
    }
    Ok(())
}

/// Whether a hardware GPU could be reached: on Linux, a render node under `/dev/dri` or
/// NVIDIA's control device must exist (only their names are looked at). Without either,
/// looking for adapters would find software ones at most, after the drivers' start-up
/// (and, with Mesa's drivers and no `XDG_RUNTIME_DIR`, their complaints on standard
/// error). Elsewhere, true.
fn hardware_may_exist() -> bool {
    if !cfg!(target_os = "linux") {
        return true;
    }
    let render_node = std::fs::read_dir("/dev/dri").is_ok_and(|d| {
        d.flatten()
            .any(|e| e.file_name().to_string_lossy().starts_with("renderD"))
    });
    render_node || std::path::Path::new("/dev/nvidiactl").exists()
}

/// The order adapters are preferred in: discrete GPUs first, software ones last.
fn rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

/// A compiled module and the pipelines of its entry points (`render`, `render_path`,
/// `de_points`), each compiled when first used: a driver compiles only the entry point's
/// own code, and most scenes never path trace.
struct Pipelines {
    shader: wgpu::ShaderModule,
    entries: Mutex<HashMap<&'static str, wgpu::ComputePipeline>>,
}

/// An open GPU: adapter, device, queue and the compiled pipelines by shader source.
pub struct Gpu {
    adapter: wgpu::AdapterInfo,
    device: wgpu::Device,
    queue: wgpu::Queue,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    cache: Mutex<HashMap<String, Arc<Pipelines>>>,
    lost: Arc<Mutex<Option<String>>>,
    /// The largest storage buffer binding, in bytes.
    max_binding: u64,
    /// The most bytes of film a tile takes (64 MiB, so a slow device returns between
    /// tiles, or the binding limit if smaller).
    tile_bytes: u64,
}

/// The uniform block of `kernel.wgsl` (`Frame`), as 4-byte words.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Frame {
    eye: [f32; 4],
    forward: [f32; 4],
    right: [f32; 4],
    up: [f32; 4],
    eps: [f32; 4],
    march: [f32; 4],
    counts: [u32; 4],
    flags: [u32; 4],
    tile: [u32; 4],
    image: [u32; 4],
    ambient: [f32; 4],
    diffuse: [f32; 4],
    specular: [f32; 4],
    background: [f32; 4],
    background_top: [f32; 4],
    ln_attenuation: [f32; 4],
    ao: [f32; 4],
    glow: [f32; 4],
    fog: [f32; 4],
    misc: [f32; 4],
    clip: [f32; 4],
    trap: [f32; 4],
    trap_point: [f32; 4],
    palette: [[f32; 4]; 4],
    optics: [f32; 4],
    rays: [f32; 4],
    path: [u32; 4],
}

/// `kernel.wgsl`'s `Light`.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GpuLight {
    emitter: [f32; 4],
    radiance: [f32; 4],
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    [v.x, v.y, v.z, w]
}

/// The uniforms and lights of `scene` (which [`supports`] accepted), as the CPU kernel
/// prepares them (`marcher-core`'s `Kernel::new`).
fn frame_of(scene: &Scene) -> (Frame, Vec<GpuLight>) {
    let img = &scene.image;
    let cam = &scene.camera;
    let (eye, target, up_in) = (v3(cam.eye), v3(cam.target), v3(cam.up));
    // `camera.rs`'s basis.
    let forward = (target - eye).normalize_or(Vec3::NEG_Z);
    let right = forward.cross(up_in).normalize_or(Vec3::X);
    let up = right.cross(forward);
    let plane_height = 2.0 * (0.5 * (cam.fov_y_deg as f32).to_radians()).tan();
    let pixel_angle = plane_height / img.height as f32;
    let origin_offset = match cam.pixel_origin {
        PixelOrigin::Center => 0.0,
        PixelOrigin::Corner => -0.5,
    };
    let m = &scene.march;
    let (base, per_t) = match m.epsilon_mode {
        EpsilonMode::Pixel => (0.0, m.epsilon as f32 * pixel_angle),
        EpsilonMode::Absolute => (m.epsilon as f32, 0.0),
    };
    // The glow's widened sphere (`pixel.rs`'s `glow_bound`).
    let mut bound = scene.fractal.bounding_radius();
    if scene.glow.intensity > 0.0 {
        let far = eye.length() + bound;
        bound += 5.0 * scene.glow.radius as f32 * pixel_angle * far;
    }
    let glow_per_t = if scene.glow.intensity > 0.0 {
        (scene.glow.radius as f32 * pixel_angle).max(1e-30)
    } else {
        0.0
    };
    let mat = &scene.material;
    let att = v3(scene.lighting.attenuation);
    let ln_att = if att != Vec3::ONE {
        v4(att.max(Vec3::splat(1e-6)).min(Vec3::ONE).ln(), 1.0)
    } else {
        [0.0; 4]
    };
    let ao_mode = match scene.ao.mode {
        _ if mat.occlusion <= 0.0 => 0,
        OcclusionMode::Off => 0,
        OcclusionMode::De => 1,
        OcclusionMode::Rays => 2,
    };
    let trap = &scene.orbit_trap;
    let texture = trap.texture_image.as_ref().map_or((0, 0), |t| t.size());
    // `pixel.rs`'s lens: its radius and the distance in focus (the target's by default).
    let focus = if cam.focus_distance > 0.0 {
        cam.focus_distance
    } else {
        (glam::DVec3::from_array(cam.target) - glam::DVec3::from_array(cam.eye)).length()
    };
    let bounces = if mat.reflectance > 0.0 {
        scene.lighting.reflection_bounces
    } else {
        0
    };
    let (clip, clip_on) = if scene.clip.enabled {
        let n = v3(scene.clip.normal);
        let len = n.length().max(1e-12);
        (v4(n / len, scene.clip.offset as f32), 1)
    } else {
        ([0.0; 4], 0)
    };
    let plane = scene.fractal.plane();
    let background = v3(scene.background.color);
    let lights = scene
        .lights
        .iter()
        .map(|l| {
            let radiance = v3(l.color) * l.intensity as f32;
            match l.kind {
                LightKind::Directional => GpuLight {
                    emitter: v4(
                        v3(l.direction
                            .unwrap_or(marcher_core::scene::Light::DEFAULT_DIRECTION))
                        .normalize_or(Vec3::Y),
                        0.0,
                    ),
                    radiance: v4(radiance, (l.radius as f32).to_radians()),
                },
                LightKind::Point => GpuLight {
                    emitter: v4(
                        v3(l.position
                            .unwrap_or(marcher_core::scene::Light::DEFAULT_POSITION)),
                        1.0,
                    ),
                    radiance: v4(radiance, l.radius as f32),
                },
            }
        })
        .collect::<Vec<_>>();
    let frame = Frame {
        eye: v4(eye, origin_offset),
        forward: v4(forward, plane_height),
        right: v4(right, img.width as f32),
        up: v4(up, img.height as f32),
        eps: [base, per_t, bound, m.max_distance as f32],
        march: [
            m.step_scale as f32,
            m.relaxation as f32,
            glow_per_t,
            (scene.output.exposure as f32).exp2(),
        ],
        counts: [
            m.max_steps,
            m.refine_steps,
            img.samples.max(1),
            lights.len() as u32,
        ],
        flags: [
            match m.normal {
                NormalMethod::Central => 0,
                NormalMethod::Forward => 1,
            },
            match mat.specular_model {
                SpecularModel::Blinn => 0,
                SpecularModel::Phong => 1,
            },
            scene.lighting.shadows as u32,
            clip_on,
        ],
        tile: [0; 4],
        image: [img.width, img.height, ao_mode, scene.ao.samples],
        ambient: v4(v3(mat.ambient), 0.0),
        diffuse: v4(v3(mat.diffuse), 0.0),
        specular: v4(v3(mat.specular), mat.exponent as f32),
        background: v4(background, scene.background.top.is_some() as u32 as f32),
        background_top: v4(
            scene.background.top.map(v3).unwrap_or(background),
            scene.background.light as f32,
        ),
        ln_attenuation: ln_att,
        ao: [
            scene.ao.step as f32,
            mat.occlusion as f32,
            plane.map_or(0.0, |v| v.center[0]),
            plane.map_or(0.0, |v| v.center[1]),
        ],
        glow: if scene.glow.intensity > 0.0 {
            v4(v3(scene.glow.color), scene.glow.intensity as f32)
        } else {
            [0.0; 4]
        },
        fog: if scene.fog.density > 0.0 {
            v4(v3(scene.fog.color), scene.fog.density as f32)
        } else {
            [0.0; 4]
        },
        misc: [
            scene.fog.start as f32,
            plane.map_or(0.0, |v| v.width),
            0.0,
            0.0,
        ],
        clip,
        trap: [
            match (trap.enabled, trap.mode) {
                (false, _) => 0.0,
                (true, TrapMode::Axes) => 1.0,
                (true, TrapMode::Origin) => 2.0,
                (true, TrapMode::Planes) => 3.0,
                (true, TrapMode::Point) => 4.0,
                (true, TrapMode::Texture) => 5.0,
            },
            trap.scale as f32,
            trap.blend as f32,
            texture.0 as f32,
        ],
        trap_point: v4(v3(trap.point), texture.1 as f32),
        palette: [
            trap.palette.a,
            trap.palette.b,
            trap.palette.c,
            trap.palette.d,
        ]
        .map(|c| v4(v3(c), 0.0)),
        optics: [
            cam.aperture.max(0.0) as f32,
            focus.max(1e-9) as f32,
            mat.reflectance as f32,
            bounces as f32,
        ],
        // `PathSettings::exponent_of`: 2/r² − 2 for roughness r, a mirror at 0.
        rays: [
            scene.ao.length as f32,
            if mat.roughness > 0.0 {
                let r = mat.roughness as f32;
                (2.0 / (r * r) - 2.0).max(0.0)
            } else {
                f32::INFINITY
            },
            0.0,
            0.0,
        ],
        path: [0, scene.render.samples.max(1), scene.render.bounces, 0],
    };
    (frame, lights)
}

impl Gpu {
    /// Opens the best adapter wgpu offers (a discrete GPU before an integrated one, a
    /// software one last; on Vulkan, Metal or DX12, or those `WGPU_BACKEND` names): with
    /// `hardware_only`, only a hardware GPU (not a software rasteriser such as lavapipe,
    /// which is slower than the CPU engine).
    pub fn new(hardware_only: bool) -> Result<Gpu, GpuError> {
        if hardware_only && !hardware_may_exist() {
            return Err(GpuError::NoAdapter(
                " (no GPU device under /dev/dri or /dev/nvidia*)".into(),
            ));
        }
        // Vulkan, Metal and DX12 (wgpu's GL back end is not built: it runs compute shaders
        // only on GL 4.3 or GLES 3.1, where a GPU has Vulkan too); `WGPU_BACKEND` narrows
        // them.
        let tries = [wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY)];
        let mut best: Option<wgpu::Adapter> = None;
        for backends in tries {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            desc.backends = backends;
            let instance = wgpu::Instance::new(desc);
            for a in pollster::block_on(instance.enumerate_adapters(backends)) {
                let info = a.get_info();
                if hardware_only && info.device_type == wgpu::DeviceType::Cpu {
                    continue;
                }
                let better = best
                    .as_ref()
                    .is_none_or(|b| rank(info.device_type) < rank(b.get_info().device_type));
                if better {
                    best = Some(a);
                }
            }
            if best.is_some() {
                break;
            }
        }
        let Some(adapter) = best else {
            return Err(GpuError::NoAdapter(if hardware_only {
                " (software adapters are not taken by `auto`)".into()
            } else {
                String::new()
            }));
        };
        let info = adapter.get_info();
        let limits = adapter.limits();
        let desc = wgpu::DeviceDescriptor {
            label: Some("marcher"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits {
                max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
                max_buffer_size: limits.max_buffer_size,
                // Film, parameters, lights, points and the trap's texels (every Vulkan,
                // Metal and DX12 device has 8).
                max_storage_buffers_per_shader_stage: 5,
                ..wgpu::Limits::downlevel_defaults()
            },
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&desc)).map_err(|e| GpuError::NoDevice {
                adapter: info.name.clone(),
                message: e.to_string(),
            })?;
        let lost = Arc::new(Mutex::new(None));
        {
            let lost = lost.clone();
            device.set_device_lost_callback(move |reason, message| {
                if let Ok(mut l) = lost.lock() {
                    *l = Some(format!("{reason:?}: {message}"));
                }
            });
        }
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("marcher"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage(1, true),
                storage(2, false),
                storage(3, true),
                storage(4, true),
                storage(5, true),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("marcher"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let max_binding = limits
            .max_storage_buffer_binding_size
            .min(limits.max_buffer_size);
        Ok(Gpu {
            max_binding,
            tile_bytes: max_binding.min(64 << 20),
            adapter: info,
            device,
            queue,
            layout,
            pipeline_layout,
            cache: Mutex::new(HashMap::new()),
            lost,
        })
    }

    /// Caps a tile's film at `bytes` (at least one pixel's; never above the device's
    /// limit): the tests' way to split small images into many tiles.
    #[doc(hidden)]
    pub fn set_tile_bytes(&mut self, bytes: u64) {
        self.tile_bytes = bytes.clamp(STRIDE as u64 * 4, self.max_binding);
    }

    /// The adapter's name and backend, for a status line ("NVIDIA H100 (Vulkan)").
    pub fn name(&self) -> String {
        format!("{} ({:?})", self.adapter.name, self.adapter.backend)
    }

    /// Whether the adapter is a software one (lavapipe, WARP, llvmpipe).
    pub fn is_software(&self) -> bool {
        self.adapter.device_type == wgpu::DeviceType::Cpu
    }

    /// The error the device reported since the last check, or its loss.
    fn check_lost(&self) -> Result<(), GpuError> {
        match self.lost.lock().ok().and_then(|l| l.clone()) {
            Some(m) => Err(GpuError::Lost(m)),
            None => Ok(()),
        }
    }

    /// The compiled `module`, from the cache or compiled now.
    fn pipelines(&self, module: String) -> Result<Arc<Pipelines>, GpuError> {
        if let Some(p) = self
            .cache
            .lock()
            .expect("no panics under the lock")
            .get(&module)
        {
            return Ok(p.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let shader = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("marcher"),
                source: wgpu::ShaderSource::Wgsl(module.as_str().into()),
            });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(e.to_string()));
        }
        self.check_lost()?;
        let p = Arc::new(Pipelines {
            shader,
            entries: Mutex::new(HashMap::new()),
        });
        self.cache
            .lock()
            .expect("no panics under the lock")
            .insert(module, p.clone());
        Ok(p)
    }

    /// The pipeline of entry point `entry` of `module`, from its cache or compiled now.
    fn pipeline(
        &self,
        module: &Pipelines,
        entry: &'static str,
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        let mut entries = module.entries.lock().expect("no panics under the lock");
        if let Some(p) = entries.get(entry) {
            return Ok(p.clone());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let p = self
            .device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(entry),
                layout: Some(&self.pipeline_layout),
                module: &module.shader,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                cache: None,
            });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(e.to_string()));
        }
        self.check_lost()?;
        entries.insert(entry, p.clone());
        Ok(p)
    }

    fn storage(&self, label: &str, bytes: &[u8]) -> wgpu::Buffer {
        use wgpu::util::DeviceExt;
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE,
            })
    }

    /// Runs `pipeline` over `groups` workgroups once for each of `frames`, in order on the
    /// one film buffer, with the other buffers, and reads back `out_floats` floats of the
    /// film.
    #[allow(clippy::too_many_arguments)] // the kernel's bindings
    fn dispatch(
        &self,
        pipeline: &wgpu::ComputePipeline,
        frames: &[Frame],
        params: &wgpu::Buffer,
        lights: &wgpu::Buffer,
        points: &wgpu::Buffer,
        texels: &wgpu::Buffer,
        groups: (u32, u32),
        out_floats: usize,
    ) -> Result<Vec<f32>, GpuError> {
        use wgpu::util::DeviceExt;
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let size = (out_floats.max(1) * 4) as u64;
        let film = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("film"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        fn entry(binding: u32, buffer: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
            wgpu::BindGroupEntry {
                binding,
                resource: buffer.as_entire_binding(),
            }
        }
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        for frame in frames {
            let uniform = self
                .device
                .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("frame"),
                    contents: bytemuck::bytes_of(frame),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
            let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("marcher"),
                layout: &self.layout,
                entries: &[
                    entry(0, &uniform),
                    entry(1, params),
                    entry(2, &film),
                    entry(3, lights),
                    entry(4, points),
                    entry(5, texels),
                ],
            });
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.dispatch_workgroups(groups.0, groups.1, 1);
        }
        encoder.copy_buffer_to_buffer(&film, 0, &readback, 0, size);
        self.queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(e.to_string()))?;
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Device(e.to_string()));
        }
        self.check_lost()?;
        match rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(GpuError::Lost(e.to_string())),
            Err(_) => return Err(GpuError::Lost("the read-back was dropped".into())),
        }
        let out = {
            let view = slice
                .get_mapped_range()
                .map_err(|e| GpuError::Device(e.to_string()))?;
            bytemuck::cast_slice::<u8, f32>(&view)[..out_floats].to_vec()
        };
        readback.unmap();
        Ok(out)
    }

    /// The distance estimate of `fractal` at each of `points`, in f32 as the shader
    /// computes it.
    pub fn de_values(&self, fractal: &Fractal, points: &[Vec3]) -> Result<Vec<f32>, GpuError> {
        let code = shader::scene_code(fractal);
        let module = self.pipelines(shader::module(&code, KERNEL))?;
        let pipeline = self.pipeline(&module, "de_points")?;
        let params = self.storage("params", bytemuck::cast_slice(&code.params));
        let lights = self.storage("lights", &[0u8; 32]);
        let pts: Vec<[f32; 4]> = points.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
        let pts = self.storage("points", bytemuck::cast_slice(&pts));
        let texels = self.storage("texels", &[0u8; 16]);
        let mut frame: Frame = bytemuck::Zeroable::zeroed();
        frame.misc[2] = points.len() as f32;
        let groups = points.len().div_ceil(64) as u32;
        let groups = (groups.min(65535), groups.div_ceil(65535));
        self.dispatch(
            &pipeline,
            &[frame],
            &params,
            &lights,
            &pts,
            &texels,
            groups,
            points.len(),
        )
    }

    /// Renders `scene` (validated by `marcher-scene`, and accepted by [`supports`]) into a
    /// film like the CPU engine's, with the AOVs where `aovs` asks for them: in tiles as
    /// large as the device's buffers allow, `progress(rows done, rows)` after each, ending
    /// early when `cancel` is set.
    pub fn render(
        &self,
        scene: &Scene,
        aovs: bool,
        progress: Option<&(dyn Fn(usize, usize) + Sync)>,
        cancel: Option<&AtomicBool>,
    ) -> Result<Film, GpuError> {
        supports(scene)?;
        let (width, height) = (scene.image.width, scene.image.height);
        let code = shader::scene_code(&scene.fractal);
        let module = self.pipelines(shader::module(&code, KERNEL))?;
        // The 2D sets are drawn as the direct kernel draws them in either mode (as on the
        // CPU).
        let path = scene.render.mode == RenderMode::Path && scene.fractal.plane().is_none();
        let entry = if path { "render_path" } else { "render" };
        let pipeline = self.pipeline(&module, entry)?;
        let (mut frame, lights) = frame_of(scene);
        frame.misc[3] = aovs as u32 as f32;
        let stride = if aovs { STRIDE } else { COLOR_STRIDE };
        let params = self.storage("params", bytemuck::cast_slice(&code.params));
        let light_bytes: Vec<u8> = if lights.is_empty() {
            vec![0; 32]
        } else {
            bytemuck::cast_slice(&lights).to_vec()
        };
        let lights = self.storage("lights", &light_bytes);
        let points = self.storage("points", &[0u8; 16]);
        // The orbit trap's texture, one vec4f a texel.
        let texels: Vec<[f32; 4]> = match &scene.orbit_trap.texture_image {
            Some(t) if scene.orbit_trap.enabled => {
                t.texels().iter().map(|c| [c.x, c.y, c.z, 0.0]).collect()
            }
            _ => vec![[0.0; 4]],
        };
        if (texels.len() * 16) as u64 > self.max_binding {
            return Err(GpuError::Unsupported(
                "an orbit-trap texture larger than the device's largest buffer".into(),
            ));
        }
        let texels = self.storage("texels", bytemuck::cast_slice(&texels));
        // Tiles of whole rows, as many as a tile's film may hold.
        let row_bytes = (width as u64) * (stride as u64) * 4;
        let budget = self.tile_bytes;
        let rows = (budget / row_bytes.max(1)).clamp(1, height as u64) as u32;
        // A tile much wider than a row is split across columns too.
        let tile_w = if row_bytes > budget {
            (budget / (stride as u64 * 4)) as u32
        } else {
            width
        };
        let pixels = width as usize * height as usize;
        let mut film = Film {
            width,
            height,
            color: vec![[0.0; 3]; pixels],
            aovs: aovs.then(|| Aovs {
                depth: vec![0.0; pixels],
                normal: vec![[0.0; 3]; pixels],
                steps: vec![0; pixels],
                ao: vec![0.0; pixels],
                albedo: vec![[0.0; 3]; pixels],
            }),
        };
        let mut y0 = 0;
        while y0 < height {
            let h = rows.min(height - y0);
            let mut x0 = 0;
            while x0 < width {
                if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                    return Err(GpuError::Cancelled);
                }
                let w = tile_w.min(width - x0);
                frame.tile = [x0, y0, w, h];
                // The path tracer a dispatch a path (see `render_path`).
                let frames: Vec<Frame> = if path {
                    let [first, count, ..] = frame.path;
                    (first..first + count)
                        .map(|s| Frame {
                            path: [first, count, frame.path[2], s],
                            ..frame
                        })
                        .collect()
                } else {
                    vec![frame]
                };
                let out = self.dispatch(
                    &pipeline,
                    &frames,
                    &params,
                    &lights,
                    &points,
                    &texels,
                    (w.div_ceil(8), h.div_ceil(8)),
                    w as usize * h as usize * stride,
                )?;
                for ty in 0..h {
                    for tx in 0..w {
                        let s = &out[(ty * w + tx) as usize * stride..][..stride];
                        let i = (y0 + ty) as usize * width as usize + (x0 + tx) as usize;
                        film.color[i] = [s[0], s[1], s[2]];
                        if let Some(a) = &mut film.aovs {
                            a.depth[i] = if s[3] < 0.0 { f32::INFINITY } else { s[3] };
                            a.normal[i] = [s[4], s[5], s[6]];
                            a.steps[i] = s[7] as u32;
                            a.ao[i] = s[8];
                            a.albedo[i] = [s[9], s[10], s[11]];
                        }
                    }
                }
                x0 += w;
            }
            y0 += h;
            if let Some(p) = progress {
                p(y0 as usize, height as usize);
            }
        }
        Ok(film)
    }
}
