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

fn kifs_dot(p: vec3f) -> f32 {
    return fma(p.x, p.x, fma(p.y, p.y, p.z * p.z));
}

// `Kifs` as `Map::new` prepares it, from the parameters.
fn kifs_new(fold: u32, iterations: u32, scale: f32, c: vec3f, escape_radius: f32, before_deg: vec3f, after_deg: vec3f) -> Kifs {
    let offset = c * (scale - 1.0);
    var radius = sqrt(kifs_dot(c));
    if fold == 0u {
        radius = max(radius, 2.0);
    }
    let bail = max(escape_radius, radius);
    let rb = rotation_from_euler_deg(before_deg);
    let ra = rotation_from_euler_deg(after_deg);
    return Kifs(
        fold,
        iterations,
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

fn kifs_load(b: u32) -> Kifs {
    return kifs_new(
        pu(b + KIFS_FOLD),
        pu(b + KIFS_ITERATIONS),
        pf(b + KIFS_SCALE),
        pv3(b + KIFS_SCALE_POINT),
        pf(b + KIFS_ESCAPE_RADIUS),
        pv3(b + KIFS_ROTATION_BEFORE_DEG),
        pv3(b + KIFS_ROTATION_AFTER_DEG),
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
        p = rotate_rows(f.b0, f.b1, f.b2, p);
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
        p = rotate_rows(f.a0, f.a1, f.a2, p);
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
