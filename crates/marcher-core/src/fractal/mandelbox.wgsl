// The WGSL twin of `mandelbox.rs`: box fold, sphere fold, rotation, z ← s·z + c.

struct Mandelbox {
    scale: f32,
    iterations: u32,
    bail2: f32,
    fold_limit: f32,
    fold_value: f32,
    // V = 2L: `box_fold`'s reflection 2·clamp(x, −L, L) − x.
    reflect: bool,
    // `sphere_fold`'s constants: m², f², f²/m² (1 where m = 0) and the floor of r².
    min2: f32,
    fixed2: f32,
    inner: f32,
    floor2: f32,
    offset: vec3f,
    // `Rotation::from_euler_deg`, rows first, where an angle is set.
    rotated: bool,
    r0: vec3f,
    r1: vec3f,
    r2: vec3f,
    julia: bool,
    c: vec3f,
    abs_scale: f32,
    // Rrrola's shift |s − 1|.
    shift: f32,
}

const MANDELBOX_RADS_PER_DEG: f32 = 0.017453292;

fn mandelbox_load(b: u32) -> Mandelbox {
    let s = pf(b + MANDELBOX_SCALE);
    let r = pf(b + MANDELBOX_ESCAPE_RADIUS);
    let limit = pf(b + MANDELBOX_FOLD_LIMIT);
    let value = pf(b + MANDELBOX_FOLD_VALUE);
    let m = pf(b + MANDELBOX_MIN_RADIUS);
    let fr = pf(b + MANDELBOX_FIXED_RADIUS);
    let min2 = m * m;
    let fixed2 = fr * fr;
    let deg = pv3(b + MANDELBOX_ROTATION_DEG);
    let a = deg * MANDELBOX_RADS_PER_DEG;
    let sx = sin(a.x);
    let cx = cos(a.x);
    let sy = sin(a.y);
    let cy = cos(a.y);
    let sz = sin(a.z);
    let cz = cos(a.z);
    return Mandelbox(
        s,
        pu(b + MANDELBOX_ITERATIONS),
        r * r,
        limit,
        value,
        value == 2.0 * limit,
        min2,
        fixed2,
        select(1.0, fixed2 / min2, min2 > 0.0),
        max(min2, 1e-30),
        pv3(b + MANDELBOX_OFFSET),
        any(deg != vec3f(0.0)),
        vec3f(cy * cz, sx * sy * cz - cx * sz, cx * sy * cz + sx * sz),
        vec3f(cy * sz, sx * sy * sz + cx * cz, cx * sy * sz - sx * cz),
        vec3f(-sy, sx * cy, cx * cy),
        pb(b + MANDELBOX_JULIA),
        pv3(b + MANDELBOX_C),
        abs(s),
        abs(s - 1.0),
    );
}

// `fold_coordinate`: V − x beyond L, −V − x below −L.
fn mandelbox_fold_coordinate(x: f32, limit: f32, value: f32) -> f32 {
    let high = select(x, value - x, limit < x);
    return select(high, -value - x, x < -limit);
}

fn mandelbox_box_fold(z: vec3f, f: Mandelbox) -> vec3f {
    let l = f.fold_limit;
    if f.reflect {
        return vec3f(
            fma(2.0, clamp(z.x, -l, l), -z.x),
            fma(2.0, clamp(z.y, -l, l), -z.y),
            fma(2.0, clamp(z.z, -l, l), -z.z),
        );
    }
    let v = f.fold_value;
    return vec3f(
        mandelbox_fold_coordinate(z.x, l, v),
        mandelbox_fold_coordinate(z.y, l, v),
        mandelbox_fold_coordinate(z.z, l, v),
    );
}

// `V3::dot(q, q)`.
fn mandelbox_norm2(q: vec3f) -> f32 {
    return fma(q.x, q.x, fma(q.y, q.y, q.z * q.z));
}

// One iteration with c added (the point, or the Julia constant): (z, dr).
fn mandelbox_step(z_in: vec3f, dr_in: f32, c: vec3f, f: Mandelbox) -> vec4f {
    var z = mandelbox_box_fold(z_in, f);
    // The sphere fold.
    let q = z - f.offset;
    let r2 = mandelbox_norm2(q);
    let inverted = f.fixed2 / max(r2, f.floor2);
    let factor = select(select(1.0, inverted, r2 < f.fixed2), f.inner, r2 < f.min2);
    z = q * factor + f.offset;
    let dr = factor * dr_in;
    if f.rotated {
        z = vec3f(
            fma(f.r0.x, z.x, fma(f.r0.y, z.y, f.r0.z * z.z)),
            fma(f.r1.x, z.x, fma(f.r1.y, z.y, f.r1.z * z.z)),
            fma(f.r2.x, z.x, fma(f.r2.y, z.y, f.r2.z * z.z)),
        );
    }
    // `scale_add`, and the derivative gains 1 where the point is added.
    z = vec3f(fma(f.scale, z.x, c.x), fma(f.scale, z.y, c.y), fma(f.scale, z.z, c.z));
    let next_dr = select(fma(f.abs_scale, dr, 1.0), f.abs_scale * dr, f.julia);
    return vec4f(z, next_dr);
}

fn mandelbox_de(p: vec3f, f: Mandelbox) -> f32 {
    let c = select(p, f.c, f.julia);
    var z = p;
    var dr = 1.0;
    var r2 = mandelbox_norm2(z);
    for (var n = 0u; n < f.iterations; n++) {
        let next = mandelbox_step(z, dr, c, f);
        dr = next.w;
        z = next.xyz;
        r2 = mandelbox_norm2(z);
        orbit_visit(vec4f(z, 0.0), true);
        let alive = r2 <= f.bail2;
        if !alive {
            break;
        }
    }
    return linear_de(r2, f.shift, dr);
}
