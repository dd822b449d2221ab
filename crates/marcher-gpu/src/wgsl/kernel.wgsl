// The pixel kernel: `marcher-core`'s `pixel.rs` for one pixel per invocation — camera
// rays (through a thin lens with depth of field), sphere tracing with over-relaxation and
// refinement, normals, orbit-trap colouring, Phong under every light with hard or soft
// shadows, the sky's light, ambient occlusion from the DE or by rays, attenuation, mirror
// reflections, glow and fog — and the formulas of the complex plane; plus `de_points`, the
// distance estimate at given points (the parity tests').
//
// It follows the CPU's operations in their order (`fma` where the CPU has `mul_add`), so
// the pictures differ only by the GPU's rounding of transcendental functions.

struct Frame {
    // xyz the eye; w the pixel origin's offset (0 or −½).
    eye: vec4f,
    // Camera basis; w: the image plane's height at distance 1, the width and the height.
    forward: vec4f,
    right: vec4f,
    up: vec4f,
    // ε's base and growth per unit distance, the bounding radius, the far limit.
    eps: vec4f,
    // Step scale, over-relaxation ω, glow shell width per unit distance, 2^exposure.
    march: vec4f,
    // Steps, refinement steps, samples per side, lights.
    counts: vec4u,
    // Normal method (0 central, 1 forward), specular model (0 Blinn, 1 Phong), shadows,
    // the clipping plane (0 off, 1 on).
    flags: vec4u,
    // The tile: its first column and row, its width and height.
    tile: vec4u,
    // The image's width and height; AO (0 off, 1 from the DE, 2 by rays) and its samples.
    image: vec4u,
    ambient: vec4f,
    diffuse: vec4f,
    // w: the exponent.
    specular: vec4f,
    // w: 1 where there is a gradient's top.
    background: vec4f,
    // w: the sky's light.
    background_top: vec4f,
    // ln of the attenuation per channel; w: 1 where something is attenuated.
    ln_attenuation: vec4f,
    // AO's step and strength; the plane view's centre x, y.
    ao: vec4f,
    // The glow's colour × intensity... xyz colour, w intensity (0 off).
    glow: vec4f,
    // xyz colour, w density (0 off).
    fog: vec4f,
    // The fog's start; the plane view's width; the points of `de_points`; 1 where the
    // film keeps the AOVs (12 floats a pixel), 0 for colour alone (3).
    misc: vec4f,
    // The clipping half-space n·p ≤ d: xyz n, w d.
    clip: vec4f,
    // The orbit trap (`shade/trap.rs`): its mode (0 off; 1 axes, 2 origin, 3 planes,
    // 4 point, 5 texture), scale, blend, and the texture's width (0: the built-in checker).
    trap: vec4f,
    // xyz the trap point; w the texture's height.
    trap_point: vec4f,
    // The cosine palette's a, b, c and d.
    palette: array<vec4f, 4>,
    // The lens's radius (0 a pinhole) and the distance in focus; the mirrors' reflectance
    // F₀ and bounces (0 none).
    optics: vec4f,
    // The AO rays' length; the path tracer's glossy exponent (+∞ a mirror).
    rays: vec4f,
    // The path tracer: the first path, the paths, the bounces, the path of this dispatch.
    path: vec4u,
}

struct Light {
    // xyz the direction towards a directional light or a point light's position;
    // w 0 directional, 1 point.
    emitter: vec4f,
    // xyz the radiance; w the radius (radians for directional lights).
    radiance: vec4f,
}

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(2) var<storage, read_write> film: array<f32>;
@group(0) @binding(3) var<storage, read> lights: array<Light>;
// The orbit trap's texture, row by row from the top, in linear light.
@group(0) @binding(5) var<storage, read> texels: array<vec4f>;

// Floats per pixel of the film: colour (3), depth, normal (3), steps, ao, albedo (3); or
// the colour alone.
const STRIDE: u32 = 12u;
const COLOR_STRIDE: u32 = 3u;
// The depth of a ray that missed (+∞ on the CPU): WGSL has no infinity to write.
const MISSED: f32 = -1.0;
const GLOW_STEPS: f32 = 10.0;

fn dot3(a: vec3f, b: vec3f) -> f32 {
    return fma(a.x, b.x, fma(a.y, b.y, a.z * b.z));
}

fn along(o: vec3f, d: vec3f, t: f32) -> vec3f {
    return vec3f(fma(d.x, t, o.x), fma(d.y, t, o.y), fma(d.z, t, o.z));
}

fn eps_at(t: f32) -> f32 {
    return fma(t, frame.eps.y, frame.eps.x);
}

// The fractal cut by the clipping half-space.
fn scene_de(p: vec3f) -> f32 {
    let d = fractal_de(p);
    if frame.flags.w == 0u {
        return d;
    }
    return max(d, dot3(frame.clip.xyz, p) - frame.clip.w);
}

// `camera.rs`'s `directions`.
fn camera_direction(x_in: f32, y_in: f32) -> vec3f {
    let x = x_in + frame.eye.w;
    let y = y_in + frame.eye.w;
    let width = frame.right.w;
    let height = frame.up.w;
    let plane = frame.forward.w;
    let sx = (x / width - 0.5) * (width / height) * plane;
    let sy = (0.5 - y / height) * plane;
    let f = frame.forward.xyz;
    let r = frame.right.xyz;
    let u = frame.up.xyz;
    let v = vec3f(f.x + r.x * sx + u.x * sy, f.y + r.y * sx + u.y * sy, f.z + r.z * sx + u.z * sy);
    let inv = 1.0 / sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
    return v * inv;
}

// `sample.rs`'s `Hash` (lowbias32): `hash_new(seed, index)`, then `hash_unit(h, k)`.
fn hash_mix(x_in: u32) -> u32 {
    var x = x_in;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    return x ^ (x >> 16u);
}

fn hash_new(seed: u32, index: u32) -> u32 {
    return hash_mix((seed * 0x9e3779b9u) ^ hash_mix(index));
}

fn hash_unit(h: u32, k: u32) -> f32 {
    return f32(hash_mix(h ^ (k * 0x68e31da4u)) >> 8u) * (1.0 / 16777216.0);
}

// Rust's `fract` (x − trunc x); WGSL's is x − floor x.
fn fract_trunc(x: f32) -> f32 {
    return x - trunc(x);
}

// `sample.rs`'s `concentric`: the unit square onto the unit disc.
fn concentric(u1: f32, u2: f32) -> vec2f {
    let a = 2.0 * u1 - 1.0;
    let b = 2.0 * u2 - 1.0;
    if a == 0.0 && b == 0.0 {
        return vec2f(0.0);
    }
    let quarter = 0.7853981633974483;
    var r: f32;
    var phi: f32;
    if abs(a) > abs(b) {
        r = a;
        phi = quarter * (b / a);
    } else {
        r = b;
        phi = 2.0 * quarter - quarter * (a / b);
    }
    return vec2f(r * cos(phi), r * sin(phi));
}

// `sample.rs`'s `disc_point`: point i of `count` on the unit disc for the hashed pixel.
fn disc_point(pixel: u32, i: u32, count_in: u32) -> vec2f {
    let h = hash_new(pixel, 0x1e45u);
    let count = max(count_in, 1u);
    // i < count ≤ 32², so i·7919 + count fits in 32 bits.
    let j = f32((i * 7919u + u32(hash_unit(h, 2u) * f32(count))) % count);
    let u1 = fract_trunc((j + 0.5) / f32(count) + hash_unit(h, 0u));
    let u2 = fract_trunc(j * 0.618034 + hash_unit(h, 1u));
    return concentric(u1, u2);
}

// `camera.rs`'s `lens_rays`: from the lens point (lu, lv) through the pinhole ray `rd`'s
// point on the plane in focus; the origin and the unit direction.
struct Ray {
    o: vec3f,
    d: vec3f,
}

fn lens_ray(rd: vec3f, lu: f32, lv: f32) -> Ray {
    let f = frame.forward.xyz;
    let r = frame.right.xyz;
    let u = frame.up.xyz;
    let e = frame.eye.xyz;
    let along_f = rd.x * f.x + rd.y * f.y + rd.z * f.z;
    let s = frame.optics.y / along_f;
    let o = vec3f(e.x + r.x * lu + u.x * lv, e.y + r.y * lu + u.y * lv, e.z + r.z * lu + u.z * lv);
    let focal = vec3f(e.x + rd.x * s, e.y + rd.y * s, e.z + rd.z * s);
    let d = focal - o;
    let inv = 1.0 / sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    return Ray(o, d * inv);
}

// `march.rs`'s `sphere_intervals`: (near, far), (0, 0) where the ray misses.
fn sphere_interval(ro: vec3f, rd: vec3f, r: f32, far_limit: f32) -> vec2f {
    let b = ro.x * rd.x + ro.y * rd.y + ro.z * rd.z;
    let c = (ro.x * ro.x + ro.y * ro.y + ro.z * ro.z) - r * r;
    let disc = b * b - c;
    let s = sqrt(disc);
    let t0 = -b - s;
    let t1 = -b + s;
    if disc < 0.0 || !(t1 > 0.0) {
        return vec2f(0.0);
    }
    return vec2f(max(t0, 0.0), min(t1, far_limit));
}

fn sphere_exit(ro: vec3f, rd: vec3f, r: f32) -> f32 {
    let b = ro.x * rd.x + ro.y * rd.y + ro.z * rd.z;
    let c = (ro.x * ro.x + ro.y * ro.y + ro.z * ro.z) - r * r;
    let disc = b * b - c;
    let t1 = -b + sqrt(disc);
    if disc < 0.0 || !(t1 > 0.0) {
        return 0.0;
    }
    return t1;
}

struct March {
    hit: bool,
    t: f32,
    steps: f32,
    glow: f32,
}

// `march.rs`'s `sphere_trace` for one ray.
fn sphere_trace(ro: vec3f, rd: vec3f, t_near: f32, t_far: f32) -> March {
    let scale = frame.march.x;
    var omega = max(frame.march.y, 1.0);
    let relaxing = frame.march.y > 1.0;
    let glow_per_t = frame.march.z;
    let glowing = glow_per_t > 0.0;
    var glow = 0.0;
    var t = t_near;
    var t_prev = t_near;
    var d_prev = 0.0;
    var steps = 0.0;
    var hit = false;
    var going = t_near < t_far;
    for (var i = 0u; i < frame.counts.x; i++) {
        if !going {
            break;
        }
        let d = scene_de(along(ro, rd, t));
        steps += 1.0;
        if glowing {
            let width = max(t * glow_per_t, 1e-30);
            glow += exp(-(max(d, 0.0) / width));
        }
        var ok = true;
        if relaxing {
            let failed = omega > 1.0 && (d + d_prev) < (t - t_prev) && t_prev < t;
            if failed {
                t = fma(d_prev, scale, t_prev);
                omega = 1.0;
                ok = false;
            }
        }
        let reached = ok && d < eps_at(t);
        if reached {
            hit = true;
            going = false;
        }
        let stepping = ok && !reached;
        if stepping {
            t_prev = t;
            d_prev = d;
            let plain = fma(d, scale, t);
            var next = plain;
            if relaxing {
                let relaxed = fma(d * omega, scale, t);
                next = select(plain, relaxed, relaxed < t_far);
            }
            t = next;
        }
        going = going && t < t_far;
    }
    if hit && frame.counts.y > 0u {
        // The bracket [a, b] around the surface: from the last step before the hit, or from
        // 2ε before the hit where that point is still outside (step 0 tests it), then
        // halved. One distance estimate in the loop, not two: the drivers inline every
        // call, and a shader's size is its estimate's times its calls.
        let near = t - 2.0 * eps_at(t);
        var a = t_prev;
        var b = t;
        for (var i = 0u; i <= frame.counts.y; i++) {
            var m = (a + b) * 0.5;
            if i == 0u {
                if !(near > t_prev) {
                    continue;
                }
                m = near;
            }
            let inside = scene_de(along(ro, rd, m)) < eps_at(m);
            if i == 0u {
                if !inside {
                    a = near;
                }
            } else if inside {
                b = m;
            } else {
                a = m;
            }
        }
        t = b;
    }
    return March(hit, t, steps, glow);
}

// `normal.rs`'s `estimate_normal`: central differences (p ± h along each axis) or
// forward ones (p + h along each, then p), the estimates taken in one loop.
fn estimate_normal(p: vec3f, h: f32) -> vec3f {
    let forward = frame.flags.x != 0u;
    var d: array<f32, 6>;
    for (var k = 0u; k < select(6u, 4u, forward); k++) {
        var q = p;
        if forward {
            if k < 3u {
                q[k] = p[k] + h;
            }
        } else if (k & 1u) == 0u {
            q[k / 2u] = p[k / 2u] + h;
        } else {
            q[k / 2u] = p[k / 2u] - h;
        }
        d[k] = scene_de(q);
    }
    var g: vec3f;
    if forward {
        g = vec3f(d[0] - d[3], d[1] - d[3], d[2] - d[3]);
    } else {
        g = vec3f(d[0] - d[1], d[2] - d[3], d[4] - d[5]);
    }
    let len = sqrt(dot3(g, g));
    if len > 0.0 && len <= F32_MAX {
        return g * (1.0 / len);
    }
    return vec3f(0.0, 0.0, 1.0);
}

// `shade/shadow.rs`: what reaches `ro` from the light along `rd`; k ≤ 0 hard.
fn shadow(ro: vec3f, rd: vec3f, t_max: f32, eps: f32, k: f32) -> f32 {
    var lit = 1.0;
    var t = eps;
    var going = t < t_max;
    var blocked = false;
    for (var i = 0u; i < frame.counts.x; i++) {
        if !going {
            break;
        }
        let h = scene_de(along(ro, rd, t));
        if h < eps {
            blocked = true;
            break;
        }
        if k > 0.0 {
            lit = min(lit, k * h / t);
        }
        t = t + h;
        going = t < t_max;
    }
    if blocked {
        return 0.0;
    }
    if k <= 0.0 {
        return 1.0;
    }
    let s = clamp(lit, 0.0, 1.0);
    return s * s * (3.0 - 2.0 * s);
}

// `shade/ao.rs`'s `occlusion_de`.
fn occlusion_de(p: vec3f, n: vec3f, step: f32, samples: u32) -> f32 {
    var sum = 0.0;
    var weight = 1.0;
    var total = 0.0;
    for (var i = 1u; i <= samples; i++) {
        let h = step * f32(i);
        let d = scene_de(along(p, n, h));
        let share = clamp((h - d) * (1.0 / h), 0.0, 1.0);
        sum = fma(share, weight, sum);
        total += weight;
        weight *= 0.5;
    }
    if total > 0.0 {
        return sum * (1.0 / total);
    }
    return 0.0;
}

// `shade/ao.rs`'s `hemisphere_direction`: direction j of `count`, cosine-weighted about
// the unit normal n, for the sample seeded by `seed`, in Duff et al.'s frame about n.
fn hemisphere_direction(n: vec3f, seed: u32, j: u32, count: u32) -> vec3f {
    let h = hash_new(seed, 0x000a0cc1u);
    let u1 = fract_trunc((f32(j) + 0.5) / f32(max(count, 1u)) + hash_unit(h, 0u));
    let u2 = fract_trunc(f32(j) * 0.618034 + hash_unit(h, 1u));
    let r = sqrt(u1);
    let phi = 6.2831855 * u2;
    let x = r * cos(phi);
    let y = r * sin(phi);
    let z = sqrt(max(1.0 - u1, 0.0));
    let f = basis(n);
    return f.t * x + f.b * y + n * z;
}

// `shade/ao.rs`'s `occlusion_rays`: the share of hard shadow rays over the hemisphere
// about n, of the AO rays' length, that meet the surface.
fn occlusion_rays(p: vec3f, n: vec3f, eps: f32, seed: u32) -> f32 {
    let samples = frame.image.w;
    if samples == 0u {
        return 0.0;
    }
    var blocked = 0.0;
    for (var j = 0u; j < samples; j++) {
        let d = hemisphere_direction(n, seed, j, samples);
        blocked += 1.0 - shadow(along(p, d, eps), d, frame.rays.x, eps, 0.0);
    }
    return blocked * (1.0 / f32(samples));
}

// `palette.rs`'s `cosine_palette` with the trap's palette.
fn cosine_palette(t: f32) -> vec3f {
    let phase = (frame.palette[2].xyz * t + frame.palette[3].xyz) * 6.2831855;
    return frame.palette[0].xyz + frame.palette[1].xyz * cos(phase);
}

// `texture.rs`'s texel (x, y), the texture repeating.
fn texel(x: i32, y: i32) -> vec3f {
    let w = i32(frame.trap.w);
    let h = i32(frame.trap_point.w);
    let tx = ((x % w) + w) % w;
    let ty = ((y % h) + h) % h;
    return texels[ty * w + tx].xyz;
}

// `texture.rs`'s `sample`: bilinear, repeating, v = 0 at the top row.
fn texture_sample(u: f32, v: f32) -> vec3f {
    if !(abs(u) <= F32_MAX && abs(v) <= F32_MAX) {
        return texels[0].xyz;
    }
    let x = u * frame.trap.w - 0.5;
    let y = v * frame.trap_point.w - 0.5;
    let x0 = floor(x);
    let y0 = floor(y);
    let fx = x - x0;
    let fy = y - y0;
    let ix = i32(x0);
    let iy = i32(y0);
    let top = mix(texel(ix, iy), texel(ix + 1, iy), fx);
    let bottom = mix(texel(ix, iy + 1), texel(ix + 1, iy + 1), fx);
    return mix(top, bottom, fy);
}

// `shade/trap.rs`'s built-in texture: an 8×8 checker of two warm tones per unit square.
fn checker(u: f32, v: f32) -> vec3f {
    if ((i32(floor(u * 8.0)) + i32(floor(v * 8.0))) & 1) == 1 {
        return vec3f(0.8, 0.45, 0.12);
    }
    return vec3f(0.1, 0.25, 0.6);
}

// The diffuse colour at the hit point p: the material's, or with an orbit trap
// (`shade/trap.rs`'s `diffuse`) the colour of the closest approaches of p's own orbit.
fn albedo_at(p: vec3f) -> vec3f {
    let mode = u32(frame.trap.x);
    let material = frame.diffuse.xyz;
    if mode == 0u {
        return material;
    }
    orbit_on = true;
    orbit_trap = vec4f(F32_MAX);
    orbit_point = F32_MAX;
    orbit_trap_point = frame.trap_point.xyz;
    _ = fractal_de(p);
    orbit_on = false;
    let s = frame.trap.y;
    let t = orbit_trap;
    var color: vec3f;
    switch mode {
        case 1u: {
            color = clamp(vec3f(t.x, t.y, 0.5 * t.w) * s, vec3f(0.0), vec3f(1.0));
        }
        case 2u: {
            color = cosine_palette(t.w * s);
        }
        case 3u: {
            color = cosine_palette(min(min(t.x, t.y), t.z) * s);
        }
        case 4u: {
            color = cosine_palette(orbit_point * s);
        }
        default: {
            let u = t.x * s;
            let v = t.y * s;
            if frame.trap.w > 0.0 {
                color = texture_sample(u, v);
            } else {
                color = checker(u, v);
            }
        }
    }
    return mix(material, max(color, vec3f(0.0)), frame.trap.z);
}

// x to a whole exponent by squaring, as `shade/phong.rs` computes it.
fn whole_power(x: f32, n: u32) -> f32 {
    var base = x;
    var acc = 1.0;
    var e = n;
    while e > 0u {
        if (e & 1u) == 1u {
            acc *= base;
        }
        base *= base;
        e = e >> 1u;
    }
    return acc;
}

// `shade/phong.rs`'s `phong_lanes` (a whole exponent up to 256) or `phong`.
fn phong(n: vec3f, l: vec3f, v: vec3f, diffuse: vec3f) -> vec3f {
    let spec = frame.specular.xyz;
    let exponent = frame.specular.w;
    let whole = fract(exponent) == 0.0 && exponent >= 0.0 && exponent <= 256.0;
    let ndl = n.x * l.x + n.y * l.y + n.z * l.z;
    let lambert = max(ndl, 0.0);
    var cos: f32;
    if frame.flags.y == 0u {
        let h = l + v;
        let rcp = 1.0 / sqrt(h.x * h.x + h.y * h.y + h.z * h.z);
        var u = vec3f(0.0);
        if rcp <= F32_MAX && rcp > 0.0 {
            u = h * rcp;
        }
        cos = n.x * u.x + n.y * u.y + n.z * u.z;
    } else {
        let s = 2.0 * ndl;
        let r = vec3f(s * n.x, s * n.y, s * n.z) - l;
        cos = r.x * v.x + r.y * v.y + r.z * v.z;
    }
    var f: f32;
    if whole {
        f = whole_power(max(cos, 0.0), u32(exponent));
    } else {
        f = pow(max(cos, 0.0), exponent);
    }
    return vec3f(diffuse.x * lambert + spec.x * f, diffuse.y * lambert + spec.y * f, diffuse.z * lambert + spec.z * f);
}

fn background(rd: vec3f) -> vec3f {
    if frame.background.w == 0.0 {
        return frame.background.xyz;
    }
    return mix(frame.background.xyz, frame.background_top.xyz, 0.5 * (1.0 + dot(rd, frame.up.xyz)));
}

// The sky's irradiance at normal n (`pixel.rs`'s `sky_irradiance`).
fn sky_irradiance(n: vec3f) -> vec3f {
    if frame.background.w == 0.0 {
        return frame.background.xyz;
    }
    let w = fma(dot3(n, frame.up.xyz), 1.0 / 3.0, 0.5);
    let b = frame.background.xyz;
    let d = frame.background_top.xyz - b;
    return vec3f(fma(w, d.x, b.x), fma(w, d.y, b.y), fma(w, d.z, b.z));
}

// The medium along a march as the affine map c ↦ keep·c + add: the glow gathered, then the
// fog up to the hit (all fog where it missed).
struct Affine {
    keep: f32,
    add: vec3f,
}

fn medium_affine(m: March) -> Affine {
    var glow = vec3f(0.0);
    if frame.glow.w > 0.0 {
        let share = 1.0 - exp(-(m.glow * (1.0 / GLOW_STEPS)));
        let a = share * frame.glow.w;
        glow = vec3f(fma(a, frame.glow.x, 0.0), fma(a, frame.glow.y, 0.0), fma(a, frame.glow.z, 0.0));
    }
    var keep = 1.0;
    var add = glow;
    if frame.fog.w > 0.0 {
        var share = 1.0;
        if m.hit {
            let through = max(m.t - frame.misc.x, 0.0);
            share = clamp(1.0 - exp(-(through * frame.fog.w)), 0.0, 1.0);
        }
        keep = 1.0 - share;
        add = vec3f(
            fma(share, frame.fog.x - glow.x, glow.x),
            fma(share, frame.fog.y - glow.y, glow.y),
            fma(share, frame.fog.z - glow.z, glow.z),
        );
    }
    return Affine(keep, add);
}

fn through_medium(color: vec3f, m: March) -> vec3f {
    if frame.glow.w <= 0.0 && frame.fog.w <= 0.0 {
        return color;
    }
    let a = medium_affine(m);
    return color * a.keep + a.add;
}

struct Sample {
    color: vec3f,
    depth: f32,
    normal: vec3f,
    steps: f32,
    ao: f32,
    albedo: vec3f,
}

// A hit: the point, the normal there, the hit threshold and the ray's direction.
struct Hit {
    p: vec3f,
    n: vec3f,
    eps: f32,
    rd: vec3f,
}

// A hit shaded: its colour before the medium, the albedo, what AO left, and the hit.
struct Shaded {
    color: vec3f,
    albedo: vec3f,
    open: f32,
    at: Hit,
}

// The hit of march m on the ray ro + t·rd shaded (`pixel.rs`'s `shade`): the normal, the
// albedo, ambient occlusion and the lights (with their shadow rays), and attenuation over
// the distance; `seed` is the sample's, for the AO rays.
fn shade(ro: vec3f, rd: vec3f, m: March, seed: u32) -> Shaded {
    let p = along(ro, rd, m.t);
    let eps = eps_at(m.t);
    let n = estimate_normal(p, eps);
    let albedo = albedo_at(p);
    var open = 1.0;
    var color = frame.ambient.xyz;
    if frame.image.z != 0u {
        var occluded: f32;
        if frame.image.z == 1u {
            occluded = occlusion_de(p, n, frame.ao.x, frame.image.w);
        } else {
            occluded = occlusion_rays(p, n, eps, seed);
        }
        open = clamp(fma(occluded, -frame.ao.y, 1.0), 0.0, 1.0);
        color = frame.ambient.xyz * open;
    }
    let sky_light = frame.background_top.w;
    if sky_light > 0.0 {
        var sky = sky_irradiance(n) * sky_light;
        if frame.image.z != 0u {
            sky = sky * open;
        }
        color = vec3f(fma(albedo.x, sky.x, color.x), fma(albedo.y, sky.y, color.y), fma(albedo.z, sky.z, color.z));
    }
    for (var i = 0u; i < frame.counts.w; i++) {
        let light = lights[i];
        var l: vec3f;
        var dist = F32_MAX;
        if light.emitter.w == 0.0 {
            l = light.emitter.xyz;
        } else {
            let to = light.emitter.xyz - p;
            dist = sqrt(dot3(to, to));
            l = to * (1.0 / max(dist, 1e-12));
        }
        if !(dot3(n, l) > 0.0) {
            continue;
        }
        var visible = 1.0;
        if frame.flags.z == 1u {
            let t_max = min(min(sphere_exit(p, l, frame.eps.z), dist), frame.eps.w);
            let radius = light.radiance.w;
            var k = 0.0;
            if radius > 0.0 {
                if light.emitter.w == 0.0 {
                    k = 1.0 / max(tan(radius), 1e-6);
                } else {
                    k = dist * (1.0 / radius);
                }
            }
            visible = shadow(p, l, t_max, eps, k);
        }
        if !(visible > 0.0) {
            continue;
        }
        let reflected = phong(n, l, -rd, albedo);
        var radiance = light.radiance.xyz;
        if frame.ln_attenuation.w == 1.0 && light.emitter.w == 1.0 {
            radiance = radiance * exp(frame.ln_attenuation.xyz * dist);
        }
        color = vec3f(
            color.x + radiance.x * visible * reflected.x,
            color.y + radiance.y * visible * reflected.y,
            color.z + radiance.z * visible * reflected.z,
        );
    }
    if frame.ln_attenuation.w == 1.0 {
        color = color * exp(frame.ln_attenuation.xyz * m.t);
    }
    return Shaded(color, albedo, open, Hit(p, n, eps, rd));
}

// `pixel.rs`'s `schlick`: Fresnel's F₀ + (1 − F₀)(1 − cos θ)⁵ for a ray d meeting normal n.
fn schlick(n: vec3f, d: vec3f, f0: f32) -> f32 {
    let c = clamp(-dot3(n, d), 0.0, 1.0);
    let m = 1.0 - c;
    let m5 = m * m * m * m * m;
    return fma(m5, 1.0 - f0, f0);
}

// One camera ray through image point (x, y), from the point `lens` of the unit disc where
// the camera has a lens, shaded (`pixel.rs`'s `trace_lanes`); `seed` is the sample's.
// With mirrors (`pixel.rs`'s `reflected`), bounce k ≥ 1 follows the ray mirrored at the
// last hit from 2ε off the surface along its normal: the colour is (1 − F)·local +
// F·(what the mirrored ray sees, through the medium), F Schlick's factor, up to the
// bounce limit, where the last hit keeps its whole local colour. The bounces are a loop
// around the one march and the one shading, for the shader's size.
fn trace(x: f32, y: f32, lens: vec2f, seed: u32) -> Sample {
    var ro = frame.eye.xyz;
    var rd = camera_direction(x, y);
    if frame.optics.x > 0.0 {
        let r = lens_ray(rd, lens.x * frame.optics.x, lens.y * frame.optics.x);
        ro = r.o;
        rd = r.d;
    }
    let f0 = frame.optics.z;
    let bounces = u32(frame.optics.w);
    var first: March;
    var seen: Shaded;
    var acc = vec3f(0.0);
    var through = 1.0;
    for (var bounce = 0u; bounce <= bounces; bounce++) {
        let span = sphere_interval(ro, rd, frame.eps.z, frame.eps.w);
        let m = sphere_trace(ro, rd, span.x, span.y);
        if bounce == 0u {
            first = m;
            if !m.hit {
                let bg = background(rd);
                return Sample(through_medium(bg, m), MISSED, vec3f(0.0), m.steps, 1.0, bg);
            }
        }
        let medium = medium_affine(m);
        if !m.hit {
            acc = acc + (background(rd) * medium.keep + medium.add) * through;
            break;
        }
        let s = shade(ro, rd, m, seed);
        if bounce == 0u {
            seen = s;
            if bounces == 0u {
                acc = s.color;
                break;
            }
            let f = schlick(s.at.n, rd, f0);
            acc = s.color * (1.0 - f);
            through = f;
        } else {
            var f_next = 0.0;
            if bounce != bounces {
                f_next = schlick(s.at.n, rd, f0);
            }
            acc = acc + (s.color * ((1.0 - f_next) * medium.keep) + medium.add) * through;
            through = through * medium.keep * f_next;
        }
        let n = s.at.n;
        ro = along(s.at.p, n, 2.0 * s.at.eps);
        rd = rd - n * (2.0 * dot3(rd, n));
    }
    var ao = 1.0;
    if frame.image.z != 0u {
        ao = seen.open;
    }
    return Sample(through_medium(acc, first), first.t, seen.at.n, first.steps, ao, seen.albedo);
}

fn write_pixel(slot: u32, s: Sample) {
    if frame.misc.w == 0.0 {
        let o = slot * COLOR_STRIDE;
        film[o] = s.color.x;
        film[o + 1u] = s.color.y;
        film[o + 2u] = s.color.z;
        return;
    }
    let o = slot * STRIDE;
    film[o] = s.color.x;
    film[o + 1u] = s.color.y;
    film[o + 2u] = s.color.z;
    film[o + 3u] = s.depth;
    film[o + 4u] = s.normal.x;
    film[o + 5u] = s.normal.y;
    film[o + 6u] = s.normal.z;
    film[o + 7u] = s.steps;
    film[o + 8u] = s.ao;
    film[o + 9u] = s.albedo.x;
    film[o + 10u] = s.albedo.y;
    film[o + 11u] = s.albedo.z;
}

// A pixel of a formula of the complex plane (`pixel.rs`'s `plane_pixel`).
fn plane_pixel(px: u32, py: u32) -> Sample {
    let n = frame.counts.z;
    let middle = (n / 2u) * n + n / 2u;
    let width = f32(frame.image.x);
    let scale = frame.misc.y / width;
    let half_w = 0.5 * width;
    let half_h = 0.5 * f32(frame.image.y);
    var sum = vec3f(0.0);
    var inside = false;
    for (var i = 0u; i < n * n; i++) {
        let inv = 1.0 / f32(n);
        let dx = (f32(i % n) + 0.5) * inv;
        let dy = (f32(i / n) + 0.5) * inv;
        let x = frame.ao.z + (f32(px) + dx - half_w) * scale;
        let y = frame.ao.w - (f32(py) + dy - half_h) * scale;
        let c = fractal_plane(x, y, scale);
        sum += c.xyz;
        if i == middle {
            inside = c.w > 0.5;
        }
    }
    var depth = MISSED;
    if inside {
        depth = 0.0;
    }
    return Sample(sum / f32(n * n) * frame.march.w, depth, vec3f(0.0), 0.0, 1.0, vec3f(0.0));
}

@compute @workgroup_size(8, 8, 1)
fn render(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= frame.tile.z || id.y >= frame.tile.w {
        return;
    }
    scene_load();
    let px = frame.tile.x + id.x;
    let py = frame.tile.y + id.y;
    let slot = id.y * frame.tile.z + id.x;
    if frame.misc.y > 0.0 {
        write_pixel(slot, plane_pixel(px, py));
        return;
    }
    // The mean of the N×N samples' colours, the AOVs from the middle one.
    let n = frame.counts.z;
    let middle = (n / 2u) * n + n / 2u;
    var sum = vec3f(0.0);
    var aov: Sample;
    for (var i = 0u; i < n * n; i++) {
        let inv = 1.0 / f32(n);
        let dx = (f32(i % n) + 0.5) * inv;
        let dy = (f32(i / n) + 0.5) * inv;
        // `pixel.rs`'s seeds: the sample's, and the pixel's for its lens points.
        let pixel = py * frame.image.x + px;
        let seed = pixel * (n * n) + i;
        var lens = vec2f(0.0);
        if frame.optics.x > 0.0 {
            lens = disc_point(pixel, i, n * n);
        }
        let s = trace(f32(px) + dx, f32(py) + dy, lens, seed);
        sum = sum + s.color;
        if i == middle {
            aov = s;
        }
    }
    let count = f32(n * n);
    aov.color = vec3f(sum.x / count, sum.y / count, sum.z / count) * frame.march.w;
    write_pixel(slot, aov);
}

// The distance estimate (of the fractal alone, unclipped) at points[i], into film[i].
@group(0) @binding(4) var<storage, read> points: array<vec4f>;

@compute @workgroup_size(64, 1, 1)
fn de_points(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x + id.y * 65535u * 64u;
    if f32(i) >= frame.misc.z {
        return;
    }
    scene_load();
    film[i] = fractal_de(points[i].xyz);
}
