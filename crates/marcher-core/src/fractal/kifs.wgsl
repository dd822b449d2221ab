// The WGSL twin of `kifs.rs`: rotate, fold, rotate, scale about c, repeat; (|p| − K)/sⁿ.

struct Kifs {
    fold: u32,
    iterations: u32,
    scale: f32,
    // c·(s − 1).
    offset: vec3f,
    // ½·offset_z, the Menger step's h.
    menger_h: f32,
    // The attractor's radius K and the (raised) escape radius squared.
    radius: f32,
    bail2: f32,
    rotate_before: bool,
    rotate_after: bool,
    // Rows of R_b and R_a.
    b0: vec3f,
    b1: vec3f,
    b2: vec3f,
    a0: vec3f,
    a1: vec3f,
    a2: vec3f,
}

// (sin a, cos a) of `a` in degrees. The Rust takes them in f64: reducing by whole quarter
// turns first keeps those exact here too, and Cephes' sinf/cosf polynomials on the rest
// (|x| ≤ π/4) round within about an ulp.
fn kifs_sin_cos_deg(a: f32) -> vec2f {
    let q = round(a / 90.0);
    let x = fma(-90.0, q, a) * 0.017453292519943295;
    let z = x * x;
    let s = fma(fma(fma(-1.9515295891e-4, z, 8.3321608736e-3), z, -1.6666654611e-1), z * x, x);
    let c = fma(fma(fma(2.443315711809948e-5, z, -1.388731625493765e-3), z, 4.166664568298827e-2), z * z, fma(-0.5, z, 1.0));
    switch (i32(q) & 3) {
        case 0: { return vec2f(s, c); }
        case 1: { return vec2f(c, -s); }
        case 2: { return vec2f(-s, -c); }
        default: { return vec2f(-c, s); }
    }
}

// `Rotation::from_euler_deg`: the rows of R = R_z·R_y·R_x.
fn kifs_rotation(angles: vec3f) -> array<vec3f, 3> {
    let x = kifs_sin_cos_deg(angles.x);
    let y = kifs_sin_cos_deg(angles.y);
    let z = kifs_sin_cos_deg(angles.z);
    let sx = x.x; let cx = x.y;
    let sy = y.x; let cy = y.y;
    let sz = z.x; let cz = z.y;
    return array<vec3f, 3>(
        vec3f(cy * cz, sx * sy * cz - cx * sz, cx * sy * cz + sx * sz),
        vec3f(cy * sz, sx * sy * sz + cx * cz, cx * sy * sz - sx * cz),
        vec3f(-sy, sx * cy, cx * cy),
    );
}

fn kifs_dot(p: vec3f) -> f32 {
    return fma(p.x, p.x, fma(p.y, p.y, p.z * p.z));
}

fn kifs_load(b: u32) -> Kifs {
    let fold = pu(b + KIFS_FOLD);
    let scale = pf(b + KIFS_SCALE);
    let c = pv3(b + KIFS_SCALE_POINT);
    let offset = c * (scale - 1.0);
    var radius = sqrt(kifs_dot(c));
    if fold == 0u {
        radius = max(radius, 2.0);
    }
    let bail = max(pf(b + KIFS_ESCAPE_RADIUS), radius);
    let before_deg = pv3(b + KIFS_ROTATION_BEFORE_DEG);
    let after_deg = pv3(b + KIFS_ROTATION_AFTER_DEG);
    let rb = kifs_rotation(before_deg);
    let ra = kifs_rotation(after_deg);
    return Kifs(
        fold,
        pu(b + KIFS_ITERATIONS),
        scale,
        offset,
        0.5 * offset.z,
        radius,
        bail * bail,
        any(before_deg != vec3f(0.0)),
        any(after_deg != vec3f(0.0)),
        rb[0], rb[1], rb[2],
        ra[0], ra[1], ra[2],
    );
}

fn kifs_rotate(r0: vec3f, r1: vec3f, r2: vec3f, p: vec3f) -> vec3f {
    return vec3f(
        fma(r0.x, p.x, fma(r0.y, p.y, r0.z * p.z)),
        fma(r1.x, p.x, fma(r1.y, p.y, r1.z * p.z)),
        fma(r2.x, p.x, fma(r2.y, p.y, r2.z * p.z)),
    );
}

// The three conditional swaps as max and min, x ≥ y ≥ z.
fn kifs_sort(p0: vec3f) -> vec3f {
    var p = p0;
    p = vec3f(max(p.x, p.y), min(p.x, p.y), p.z);
    p = vec3f(max(p.x, p.z), p.y, min(p.x, p.z));
    p = vec3f(p.x, max(p.y, p.z), min(p.y, p.z));
    return p;
}

// Map::step: fold 0 tetrahedral, 1 octahedral, anything else the Menger sponge.
fn kifs_step(p0: vec3f, f: Kifs) -> vec3f {
    var p = p0;
    if f.rotate_before {
        p = kifs_rotate(f.b0, f.b1, f.b2, p);
    }
    if f.fold == 0u {
        p = kifs_sort(p);
        p = vec3f(max(p.x, -p.y), max(p.y, -p.x), p.z);
        p = vec3f(max(p.x, -p.z), p.y, max(p.z, -p.x));
        p = vec3f(p.x, max(p.y, -p.z), max(p.z, -p.y));
    } else {
        p = kifs_sort(abs(p));
    }
    if f.rotate_after {
        p = kifs_rotate(f.a0, f.a1, f.a2, p);
    }
    p = vec3f(fma(p.x, f.scale, -f.offset.x), fma(p.y, f.scale, -f.offset.y), fma(p.z, f.scale, -f.offset.z));
    if f.fold >= 2u {
        p.z = abs(p.z + f.menger_h) - f.menger_h;
    }
    return p;
}

fn kifs_de(p0: vec3f, f: Kifs) -> f32 {
    var p = p0;
    var dr = 1.0;
    var r2 = kifs_dot(p);
    for (var n = 0u; n < f.iterations; n++) {
        p = kifs_step(p, f);
        let next = kifs_dot(p);
        r2 = next;
        dr = dr * f.scale;
        orbit_visit(vec4f(p, 0.0), true);
        if !(next <= f.bail2) {
            break;
        }
    }
    return linear_de(r2, f.radius, dr);
}
