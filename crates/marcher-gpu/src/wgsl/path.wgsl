// The path tracer (`marcher-core`'s `pixel/path.rs`), one pixel per invocation: each path
// follows the same march, normals and shadow rays as the direct kernel; at each surface
// it samples every light (a point of the sun's disc or of a point light's ball) and goes
// on in a direction drawn from the material (the glossy lobe with probability F, else
// the cosine-weighted diffuse one), Russian roulette from the third bounce. Every
// decision draws from the same Owen-scrambled Sobol sets as the CPU's, so the pictures
// differ only by rounding. Its own entry point, `render_path`, compiled only for the
// scenes that path trace.

// `sample.rs`'s Sobol generator matrices (`SOBOL`, 4 × 32 direction numbers) are
// generated into the module as `SOBOL`, dimension by dimension.

// `sample.rs`'s `owen_scramble`.
fn owen_scramble(x_in: u32, seed: u32) -> u32 {
    var x = reverseBits(x_in);
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return reverseBits(x);
}

fn sobol_bits(index: u32, dim: u32) -> u32 {
    var x = 0u;
    var i = index;
    var bit = 0u;
    while i != 0u {
        if (i & 1u) == 1u {
            x ^= SOBOL[dim * 32u + bit];
        }
        i = i >> 1u;
        bit += 1u;
    }
    return x;
}

// `sample.rs`'s `sobol4`: point `index` of the scrambled sequence of `seed`, in [0, 1)⁴.
fn sobol4(index: u32, seed: u32) -> vec4f {
    let shuffled = owen_scramble(index, hash_mix(seed ^ 0x5bd1e995u));
    var out: vec4f;
    for (var dim = 0u; dim < 4u; dim++) {
        let bits = owen_scramble(sobol_bits(shuffled, dim), hash_mix(seed + dim * 0x9e3779b9u));
        out[dim] = f32(bits >> 8u) * (1.0 / 16777216.0);
    }
    return out;
}

// `path.rs`'s seeds: the pixel's set for a decision (`Draw::set`).
fn path_seed(pixel: u32, draw: u32) -> u32 {
    return hash_new(pixel, 0x7a7e0000u ^ draw);
}

// `shade/ao.rs`'s `frame`: tangent and bitangent of a right-handed frame about unit n
// (the sign is copysign(1, n.z), −0 included); the AO rays' too.
struct Basis {
    t: vec3f,
    b: vec3f,
}

fn basis(n: vec3f) -> Basis {
    let sign = bitcast<f32>((bitcast<u32>(n.z) & 0x80000000u) | 0x3f800000u);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    return Basis(vec3f(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), vec3f(b, sign + n.y * n.y * a, -n.y));
}

// A light's sample from p: the unit direction and the distance (F32_MAX for the sun).
struct LightSample {
    dir: vec3f,
    dist: f32,
}

// `path.rs`'s `light_sample`: a point of the sun's cone or of a point light's ball.
fn light_sample(light: Light, p: vec3f, s: u32, draw: u32, pixel: u32) -> LightSample {
    let radius = light.radiance.w;
    var u = vec4f(0.0);
    if radius > 0.0 {
        u = sobol4(s, path_seed(pixel, draw));
    }
    let tau = 6.2831855;
    if light.emitter.w == 0.0 {
        let l = light.emitter.xyz;
        if radius <= 0.0 {
            return LightSample(l, F32_MAX);
        }
        let f = basis(l);
        let cos_max = cos(radius);
        let c = 1.0 - u.x * (1.0 - cos_max);
        let r = sqrt(max(1.0 - c * c, 0.0));
        let phi = tau * u.y;
        return LightSample(normalize(f.t * (r * cos(phi)) + f.b * (r * sin(phi)) + l * c), F32_MAX);
    }
    var aim = light.emitter.xyz;
    if radius > 0.0 {
        // `ball_point`: uniform in the unit ball.
        let r = pow(u.x, 1.0 / 3.0);
        let z = 1.0 - 2.0 * u.y;
        let sz = sqrt(max(1.0 - z * z, 0.0));
        let phi = tau * u.z;
        aim = aim + vec3f(sz * cos(phi), sz * sin(phi), z) * r * radius;
    }
    let to = aim - p;
    let d = sqrt(dot3(to, to));
    return LightSample(to * (1.0 / max(d, 1e-12)), d);
}

// Whether x is finite (WGSL has no isinf): the glossy lobe's exponent is +∞ for a mirror.
fn finite(x: f32) -> bool {
    return abs(x) <= F32_MAX;
}

// `path.rs`'s `Lobes::scatter` (without the density, which only environment maps need):
// the direction out and the weight it carries.
struct Scatter {
    d: vec3f,
    w: vec3f,
}

fn scatter(n: vec3f, mirror: vec3f, f: f32, albedo: vec3f, exponent: f32, u: vec4f) -> Scatter {
    let phi = 6.2831855 * u.y;
    let sn = sin(phi);
    let cs = cos(phi);
    if u.z < f {
        if !finite(exponent) {
            return Scatter(mirror, vec3f(1.0));
        }
        let c = pow(u.x, 1.0 / (exponent + 1.0));
        let r = sqrt(max(1.0 - c * c, 0.0));
        let m = basis(mirror);
        let d = normalize(m.t * (r * cs) + m.b * (r * sn) + mirror * c);
        let cos_n = dot(d, n);
        if cos_n <= 0.0 {
            return Scatter(d, vec3f(0.0));
        }
        return Scatter(d, vec3f((exponent + 2.0) / (exponent + 1.0) * cos_n));
    }
    let r = sqrt(u.x);
    let b = basis(n);
    return Scatter(b.t * (r * cs) + b.b * (r * sn) + n * sqrt(max(1.0 - u.x, 0.0)), albedo);
}

// `path.rs`'s `trace_path`: one path's radiance, and its first hit's AOVs.
fn trace_path(ro_in: vec3f, rd_in: vec3f, s: u32, pixel: u32) -> Sample {
    var ro = ro_in;
    var rd = rd_in;
    let bounces = frame.path.z;
    let reflectance = frame.optics.z;
    let exponent = frame.rays.y;
    var color = vec3f(0.0);
    var throughput = vec3f(1.0);
    var first = Sample(vec3f(0.0), MISSED, vec3f(0.0), 0.0, 1.0, vec3f(0.0));
    for (var bounce = 0u; bounce <= bounces; bounce++) {
        let span = sphere_interval(ro, rd, frame.eps.z, frame.eps.w);
        let m = sphere_trace(ro, rd, span.x, span.y);
        let medium = medium_affine(m);
        let environment = background(rd);
        var seen = medium.add;
        if !m.hit {
            seen = environment * medium.keep + medium.add;
        }
        color = color + throughput * seen;
        if bounce == 0u {
            first.steps = m.steps;
            if m.hit {
                first.depth = m.t;
            } else {
                first.albedo = environment;
            }
        }
        if bounce == bounces || !m.hit {
            break;
        }
        throughput = throughput * medium.keep;
        let p = along(ro, rd, m.t);
        let eps = eps_at(m.t);
        let n = estimate_normal(p, eps);
        let albedo = albedo_at(p);
        if bounce == 0u {
            first.normal = n;
            first.albedo = albedo;
        }
        var f = 0.0;
        if reflectance > 0.0 {
            f = schlick(n, rd, reflectance);
        }
        let mirror = rd - n * (2.0 * dot3(rd, n));
        for (var l = 0u; l < frame.counts.w; l++) {
            let light = lights[l];
            let ls = light_sample(light, p, s, 0x1000u + bounce * 64u + l, pixel);
            let cos = dot3(n, ls.dir);
            if !(cos > 0.0) {
                continue;
            }
            var visible = 1.0;
            if frame.flags.z == 1u {
                let t_max = min(min(sphere_exit(p, ls.dir, frame.eps.z), ls.dist), frame.eps.w);
                visible = shadow(p, ls.dir, t_max, eps, 0.0);
            }
            if !(visible > 0.0) {
                continue;
            }
            let diffuse = albedo * ((1.0 - f) * cos);
            var glossy = 0.0;
            if reflectance > 0.0 && finite(exponent) {
                glossy = f * (0.5 * (exponent + 2.0)) * pow(max(dot3(mirror, ls.dir), 0.0), exponent) * cos;
            }
            let r = light.radiance.xyz * visible;
            color = color + throughput * (r * (diffuse + vec3f(glossy)));
        }
        let u = sobol4(s, path_seed(pixel, 1u + bounce));
        let out = scatter(n, mirror, f, albedo, exponent, u);
        var w = out.w;
        if bounce >= 2u {
            let tw = throughput * w;
            let q = clamp(max(max(tw.x, tw.y), tw.z), 0.05, 1.0);
            if u.w < q {
                w = w / q;
            } else {
                w = vec3f(0.0);
            }
        }
        throughput = throughput * w;
        if !(w.x + w.y + w.z > 0.0) {
            break;
        }
        ro = along(p, n, 2.0 * eps);
        rd = out.d;
    }
    first.color = color;
    return first;
}

// Path `frame.path.w` of pixel (px, py) (`path.rs`'s `path_pixels`, one path).
fn path_sample(px: u32, py: u32) -> Sample {
    let pixel = py * frame.image.x + px;
    let s = frame.path.w;
    let u = sobol4(s, path_seed(pixel, 0u));
    var ro = frame.eye.xyz;
    var rd = camera_direction(f32(px) + u.x, f32(py) + u.y);
    if frame.optics.x > 0.0 {
        let lens = concentric(u.z, u.w);
        let r = lens_ray(rd, lens.x * frame.optics.x, lens.y * frame.optics.x);
        ro = r.o;
        rd = r.d;
    }
    return trace_path(ro, rd, s, pixel);
}

// One path of every pixel of the tile, path `frame.path.w` of the pixels' paths
// `first..first + count` (`frame.path.x`, `.y`): a dispatch a path, so that no invocation
// runs long (drivers stop long ones; lavapipe ends a loop nest after 65,535 trips). The
// film sums the paths' colours, normals and albedos in the CPU's order and keeps the first
// path's depth and steps; the last path's dispatch turns the sums into means.
@compute @workgroup_size(8, 8, 1)
fn render_path(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= frame.tile.z || id.y >= frame.tile.w {
        return;
    }
    scene_load();
    let slot = id.y * frame.tile.z + id.x;
    var got = path_sample(frame.tile.x + id.x, frame.tile.y + id.y);
    let aovs = frame.misc.w != 0.0;
    let o = slot * select(COLOR_STRIDE, STRIDE, aovs);
    if frame.path.w != frame.path.x {
        got.color = got.color + vec3f(film[o], film[o + 1u], film[o + 2u]);
        if aovs {
            got.depth = film[o + 3u];
            got.steps = film[o + 7u];
            got.normal = got.normal + vec3f(film[o + 4u], film[o + 5u], film[o + 6u]);
            got.albedo = got.albedo + vec3f(film[o + 9u], film[o + 10u], film[o + 11u]);
        }
    }
    got.ao = 1.0;
    if frame.path.w + 1u == frame.path.x + frame.path.y {
        let inv = 1.0 / f32(frame.path.y);
        got.color = got.color * inv * frame.march.w;
        got.normal = got.normal * inv;
        got.albedo = got.albedo * inv;
    }
    write_pixel(slot, got);
}
