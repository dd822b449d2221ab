// What every formula's WGSL twin may use: the parameter buffer, quaternions, the
// escape-time estimates, the 4D slice and the orbit receiver. The twins mirror the Rust
// (`marcher-core/src/fractal`) operation for operation, `fma` where the Rust has `mul_add`.

// The formulas' parameters, as the registry lists them, each flattened to f32s (a whole
// number or a switch as one f32, a vector as its elements). A formula reads its own from
// its base `b` at the offsets the registry's generated constants name:
// `<TAG>_<PARAM>` (upper case), e.g. `QUAT_JULIA_ESCAPE_RADIUS`.
@group(0) @binding(1) var<storage, read> params: array<f32>;

fn pf(i: u32) -> f32 { return params[i]; }
fn pu(i: u32) -> u32 { return u32(params[i]); }
fn pb(i: u32) -> bool { return params[i] != 0.0; }
fn pv2(i: u32) -> vec2f { return vec2f(params[i], params[i + 1u]); }
fn pv3(i: u32) -> vec3f { return vec3f(params[i], params[i + 1u], params[i + 2u]); }
fn pv4(i: u32) -> vec4f { return vec4f(params[i], params[i + 1u], params[i + 2u], params[i + 3u]); }

// The largest finite f32, and +∞ as far as the kernels need one.
const F32_MAX: f32 = 3.40282347e38;

// Quaternions as vec4f (r, i, j, k), `quat.rs`'s operations in its order.
fn q_norm2(z: vec4f) -> f32 {
    return fma(z.x, z.x, fma(z.y, z.y, fma(z.z, z.z, z.w * z.w)));
}

fn q_square(z: vec4f) -> vec4f {
    let two_r = z.x + z.x;
    return vec4f(
        fma(z.x, z.x, -fma(z.y, z.y, fma(z.z, z.z, z.w * z.w))),
        two_r * z.y,
        two_r * z.z,
        two_r * z.w,
    );
}

fn q_square_add(z: vec4f, c: vec4f) -> vec4f {
    let two_r = z.x + z.x;
    let a = fma(-z.w, z.w, fma(z.x, z.x, c.x));
    let b = fma(z.y, z.y, z.z * z.z);
    return vec4f(a - b, fma(two_r, z.y, c.y), fma(two_r, z.z, c.z), fma(two_r, z.w, c.w));
}

fn q_mul(a: vec4f, b: vec4f) -> vec4f {
    return vec4f(
        a.x * b.x - a.y * b.y - a.z * b.z - a.w * b.w,
        a.x * b.y + a.y * b.x + a.z * b.w - a.w * b.z,
        a.x * b.z - a.y * b.w + a.z * b.x + a.w * b.y,
        a.x * b.w + a.y * b.z - a.z * b.y + a.w * b.x,
    );
}

// `escape.rs`: the estimates from an escaped orbit.
fn log_de(r2_in: f32, dr: f32) -> f32 {
    let r2 = max(r2_in, 1e-30);
    return 0.25 * log(r2) * sqrt(r2) / dr;
}

fn log_de_squared(r2_in: f32, dz2_in: f32) -> f32 {
    let r2 = max(r2_in, 1e-30);
    let dz2 = max(dz2_in, 1e-30);
    return 0.25 * log(r2) * sqrt(r2 / dz2);
}

fn linear_de(r2: f32, shift: f32, dr: f32) -> f32 {
    return (sqrt(r2) - shift) / dr;
}

// `slice.rs`: the 3D slice through a 4D set, the hyperplane w = `w` turned by angles (in
// degrees) in the xw, yw and zw planes.
struct Slice {
    w: f32,
    rotated: bool,
    // Rows of R.
    r0: vec4f,
    r1: vec4f,
    r2: vec4f,
    r3: vec4f,
}

fn slice_new(w: f32, angles_deg: vec3f) -> Slice {
    var m = array<vec4f, 4>(
        vec4f(1.0, 0.0, 0.0, 0.0),
        vec4f(0.0, 1.0, 0.0, 0.0),
        vec4f(0.0, 0.0, 1.0, 0.0),
        vec4f(0.0, 0.0, 0.0, 1.0),
    );
    let rotated = any(angles_deg != vec3f(0.0));
    for (var axis = 0u; axis < 3u; axis++) {
        let a = radians(angles_deg[axis]);
        let s = sin(a);
        let c = cos(a);
        let u = m[axis];
        let v = m[3];
        m[axis] = c * u - s * v;
        m[3] = s * u + c * v;
    }
    return Slice(w, rotated, m[0], m[1], m[2], m[3]);
}

fn slice_row(r: vec4f, p: vec3f, w: f32) -> f32 {
    return fma(r.x, p.x, fma(r.y, p.y, fma(r.z, p.z, r.w * w)));
}

fn slice_point(s: Slice, p: vec3f) -> vec4f {
    if !s.rotated {
        return vec4f(p, s.w);
    }
    return vec4f(slice_row(s.r0, p, s.w), slice_row(s.r1, p, s.w), slice_row(s.r2, p, s.w), slice_row(s.r3, p, s.w));
}

// `rotation.rs`, as the folding formulas prepare and apply it.
// (sin a, cos a) of `a` in degrees. The Rust takes them in f64: reducing by whole quarter
// turns first keeps those exact here too, and Cephes' sinf/cosf polynomials on the rest
// (|x| ≤ π/4) round within about an ulp.
fn sin_cos_deg(a: f32) -> vec2f {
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
fn rotation_from_euler_deg(angles: vec3f) -> array<vec3f, 3> {
    let x = sin_cos_deg(angles.x);
    let y = sin_cos_deg(angles.y);
    let z = sin_cos_deg(angles.z);
    let sx = x.x; let cx = x.y;
    let sy = y.x; let cy = y.y;
    let sz = z.x; let cz = z.y;
    return array<vec3f, 3>(
        vec3f(cy * cz, sx * sy * cz - cx * sz, cx * sy * cz + sx * sz),
        vec3f(cy * sz, sx * sy * sz + cx * cz, cx * sy * sz - sx * cz),
        vec3f(-sy, sx * cy, cx * cy),
    );
}

fn rotate_rows(r0: vec3f, r1: vec3f, r2: vec3f, p: vec3f) -> vec3f {
    return vec3f(
        fma(r0.x, p.x, fma(r0.y, p.y, r0.z * p.z)),
        fma(r1.x, p.x, fma(r1.y, p.y, r1.z * p.z)),
        fma(r2.x, p.x, fma(r2.y, p.y, r2.z * p.z)),
    );
}

// The orbit receiver (`shade/trap.rs`): after each iteration a formula calls
// `orbit_visit(z, alive)` with its orbit point as a quaternion (x, y, z, w) and whether
// the orbit is still inside the escape radius. It records the trap distances only while
// `orbit_on` is set (the colouring pass), so the marching pays nothing but the test.
var<private> orbit_on: bool = false;
// min |x|, |y|, |z|, |z| (origin) and the distance to the trap point.
var<private> orbit_trap: vec4f;
var<private> orbit_point: f32;
var<private> orbit_trap_point: vec3f;

fn orbit_visit(q: vec4f, alive: bool) {
    if orbit_on && alive {
        orbit_trap = min(orbit_trap, vec4f(abs(q.x), abs(q.y), abs(q.z), sqrt(q_norm2(q))));
        let d = q.xyz - orbit_trap_point;
        orbit_point = min(orbit_point, sqrt(fma(d.x, d.x, fma(d.y, d.y, d.z * d.z))));
    }
}
