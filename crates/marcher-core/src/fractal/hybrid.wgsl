// The WGSL twin of `hybrid.rs`: the chain of steps, read from the parameter buffer, iterated to the escape radius.

// The chain follows the settings (`marcher-gpu/src/hybrid.rs` packs it): at HYBRID_END the
// number of ops, four_d, log, squared, whether the slice is turned and its rows (4 × 4);
// then HYBRID_OP_STRIDE floats per op, the Rust's `Op`s (a step once per repeat; an
// addition taken over by the step before has none): its kind, first, last, the addition
// it ends with (HYBRID_ADD_*), that addition's constant (4), then from HYBRID_OP_PARAMS
// the step's parameters as the Rust prepares them.
const HYBRID_CHAIN_HEADER: u32 = 21u;
const HYBRID_OP_STRIDE: u32 = 20u;
const HYBRID_OP_PARAMS: u32 = 8u;
// MAX_STEPS × MAX_REPEAT.
const HYBRID_MAX_OPS: u32 = 512u;

const HYBRID_ADD_NOTHING: u32 = 0u;
const HYBRID_ADD_CONSTANT: u32 = 1u;
const HYBRID_ADD_POINT: u32 = 2u;

// The kinds: the index of the step in `STEPS`.
const HYBRID_KIND_BOX_FOLD: u32 = 0u;
const HYBRID_KIND_SPHERE_FOLD: u32 = 1u;
const HYBRID_KIND_SCALE: u32 = 2u;
const HYBRID_KIND_ROTATION: u32 = 3u;
const HYBRID_KIND_TRANSLATION: u32 = 4u;
const HYBRID_KIND_ABS: u32 = 5u;
const HYBRID_KIND_TETRAHEDRAL_FOLD: u32 = 6u;
const HYBRID_KIND_OCTAHEDRAL_FOLD: u32 = 7u;
const HYBRID_KIND_MENGER: u32 = 8u;
const HYBRID_KIND_MANDELBULB: u32 = 9u;
const HYBRID_KIND_QUAT_SQUARE: u32 = 10u;
const HYBRID_KIND_QUAT_CUBE: u32 = 11u;
const HYBRID_KIND_ADD_C: u32 = 12u;
const HYBRID_KIND_ADD_POINT: u32 = 13u;

struct Hybrid {
    iterations: u32,
    bail2: f32,
    de_shift: f32,
    bound: f32,
    slice: Slice,
    four: bool,
    log: bool,
    squared: bool,
    count: u32,
    // The first op.
    chain: u32,
}

fn hybrid_load(b: u32) -> Hybrid {
    let r = pf(b + HYBRID_ESCAPE_RADIUS);
    let h = b + HYBRID_END;
    let slice = Slice(pf(b + HYBRID_SLICE_W), pb(h + 4u), pv4(h + 5u), pv4(h + 9u), pv4(h + 13u), pv4(h + 17u));
    return Hybrid(
        pu(b + HYBRID_ITERATIONS),
        r * r,
        pf(b + HYBRID_DE_SHIFT),
        pf(b + HYBRID_BOUND),
        slice,
        pb(h + 1u),
        pb(h + 2u),
        pb(h + 3u),
        min(pu(h), HYBRID_MAX_OPS),
        h + HYBRID_CHAIN_HEADER,
    );
}

// `lane/math.rs`'s f32 functions (Cephes), operation for operation, for the Mandelbulb
// step of a power that is not whole.

// The steps (`hybrid/steps.rs`) and the formulas' functions they call.

struct HybridState {
    z: vec4f,
    dr: f32,
}

fn hybrid_norm3(z: vec4f) -> f32 {
    return fma(z.x, z.x, fma(z.y, z.y, z.z * z.z));
}

fn hybrid_norm(z: vec4f, four: bool) -> f32 {
    if four {
        return q_norm2(z);
    }
    return hybrid_norm3(z);
}

fn hybrid_reads_norm(kind: u32) -> bool {
    return kind == HYBRID_KIND_MANDELBULB || kind == HYBRID_KIND_QUAT_SQUARE || kind == HYBRID_KIND_QUAT_CUBE;
}

// g·dr, or g²·|z′|² where squared.
fn hybrid_grow(g: f32, dr: f32, squared: bool) -> f32 {
    if squared {
        return g * g * dr;
    }
    return g * dr;
}

// `Add::derivative`: g·dr, plus 1 (in one multiply-add) where the point is added.
fn hybrid_derivative(add: u32, g: f32, dr: f32) -> f32 {
    if add == HYBRID_ADD_POINT {
        return fma(g, dr, 1.0);
    }
    return g * dr;
}

fn hybrid_fold_coordinate(x: f32, limit: f32, value: f32) -> f32 {
    let high = select(x, value - x, limit < x);
    return select(high, -value - x, x < -limit);
}

fn hybrid_reflect(x: f32, limit: f32) -> f32 {
    return fma(2.0, math_clamp(x, -limit, limit), -x);
}

// a: limit, value, whether value = 2·limit.
fn hybrid_box_fold(v: vec3f, a: u32) -> vec3f {
    let limit = pf(a);
    if pb(a + 2u) {
        return vec3f(hybrid_reflect(v.x, limit), hybrid_reflect(v.y, limit), hybrid_reflect(v.z, limit));
    }
    let value = pf(a + 1u);
    return vec3f(
        hybrid_fold_coordinate(v.x, limit, value),
        hybrid_fold_coordinate(v.y, limit, value),
        hybrid_fold_coordinate(v.z, limit, value),
    );
}

// a: m², f², the inner factor, the guard max(m², 1e-30), the offset (3).
fn hybrid_sphere_fold(v: vec3f, dr: f32, a: u32, squared: bool) -> vec4f {
    let min2 = pf(a);
    let fixed2 = pf(a + 1u);
    let o = pv3(a + 4u);
    let q = v - o;
    let r2 = fma(q.x, q.x, fma(q.y, q.y, q.z * q.z));
    let inverted = fixed2 / math_max(r2, pf(a + 3u));
    let factor = select(select(1.0, inverted, r2 < fixed2), pf(a + 2u), r2 < min2);
    return vec4f(q * factor + o, hybrid_grow(factor, dr, squared));
}

// `kifs::scale_about`: p·s − offset.
fn hybrid_scale_about(p: vec3f, s: f32, offset: vec3f) -> vec3f {
    return vec3f(fma(p.x, s, -offset.x), fma(p.y, s, -offset.y), fma(p.z, s, -offset.z));
}

fn hybrid_order(a: f32, b: f32) -> vec2f {
    return vec2f(math_max(a, b), math_min(a, b));
}

fn hybrid_sort_descending(p: vec3f) -> vec3f {
    let xy = hybrid_order(p.x, p.y);
    let xz = hybrid_order(xy.x, p.z);
    let yz = hybrid_order(xy.y, xz.y);
    return vec3f(xz.x, yz.x, yz.y);
}

fn hybrid_fold_sum(a: f32, b: f32) -> vec2f {
    return vec2f(math_max(a, -b), math_max(b, -a));
}

fn hybrid_fold_tetrahedral(p: vec3f) -> vec3f {
    let s = hybrid_sort_descending(p);
    let xy = hybrid_fold_sum(s.x, s.y);
    let xz = hybrid_fold_sum(xy.x, s.z);
    let yz = hybrid_fold_sum(xy.y, xz.y);
    return vec3f(xz.x, yz.x, yz.y);
}

fn hybrid_fold_octahedral(p: vec3f) -> vec3f {
    return hybrid_sort_descending(abs(p));
}

// The Mandelbulb step's parameters at a: the power n, polar, the whole n (0 for another
// power), the θ and φ offsets in radians, then for a whole n the turns by n·offset: θ's
// (whether, cos, sin), φ's (whether, cos, sin); then n − 1.

// (ring, height, spin) of `Mandelbulb::angles_whole`.
fn hybrid_angles_whole(v: vec3f, n: u32, a: u32) -> vec4f {
    let polar = pb(a + 1u);
    let rho = sqrt(fma(v.x, v.x, v.y * v.y));
    let elevation = math_cpowi(select(vec2f(rho, v.z), vec2f(v.z, rho), polar), n);
    let on_axis = rho <= 0.0;
    let inv = 1.0 / select(rho, 1.0, on_axis);
    let unit = vec2f(select(v.x * inv, 1.0, on_axis), select(v.y * inv, 0.0, on_axis));
    var e = elevation;
    if pb(a + 5u) {
        e = math_cmul(e, pv2(a + 6u));
    }
    var spin = math_cpowi(unit, n);
    if pb(a + 8u) {
        spin = math_cmul(spin, pv2(a + 9u));
    }
    if polar {
        return vec4f(e.y, e.x, spin);
    }
    return vec4f(e.x, e.y, spin);
}

// (ring, height, spin) of `Mandelbulb::angles_real`, given r = |z| and rn = rⁿ.
fn hybrid_angles_real(v: vec3f, r: f32, rn: f32, a: u32) -> vec4f {
    let n = pf(a);
    let polar = pb(a + 1u);
    let safe = math_max(r, 1e-30);
    let cz = math_clamp(v.z / safe, -1.0, 1.0);
    var theta: f32;
    if polar {
        theta = math_acos(cz);
    } else {
        theta = math_asin(cz);
    }
    theta = theta + pf(a + 3u);
    let phi = math_atan2(v.y, v.x) + pf(a + 4u);
    let t = math_sin_cos(theta * n);
    let s = math_sin_cos(phi * n);
    if polar {
        return vec4f(t.x * rn, t.y * rn, s.y, s.x);
    }
    return vec4f(t.y * rn, t.x * rn, s.y, s.x);
}

// `Mandelbulb::step`: z ← zⁿ (+ c) and the derivative, given r = |z|.
fn hybrid_bulb(v: vec3f, r: f32, dr: f32, add: u32, c: vec4f, a: u32) -> vec4f {
    let whole = pu(a + 2u);
    var rn1: f32;
    var angles: vec4f;
    if whole != 0u {
        rn1 = math_powi(r, whole - 1u);
        angles = hybrid_angles_whole(v, whole, a);
    } else {
        rn1 = math_pow(r, pf(a + 11u));
        angles = hybrid_angles_real(v, r, rn1 * r, a);
    }
    let next_dr = hybrid_derivative(add, pf(a), rn1 * dr);
    let ring = angles.x;
    if add == HYBRID_ADD_NOTHING {
        return vec4f(ring * angles.z, ring * angles.w, angles.y, next_dr);
    }
    return vec4f(fma(ring, angles.z, c.x), fma(ring, angles.w, c.y), angles.y + c.z, next_dr);
}

// One step of kind `kind` with its parameters at `a`: `Step::map`. `n2` is |z|² where the
// step reads it; `c` what `add` adds (the constant, or the point).
fn hybrid_map(kind: u32, a: u32, z: vec4f, n2: f32, dr: f32, add: u32, c: vec4f, four: bool, squared: bool) -> HybridState {
    let v = z.xyz;
    var out = HybridState(z, dr);
    switch kind {
        case HYBRID_KIND_BOX_FOLD: {
            out.z = vec4f(hybrid_box_fold(v, a), z.w);
        }
        case HYBRID_KIND_SPHERE_FOLD: {
            let f = hybrid_sphere_fold(v, dr, a, squared);
            out = HybridState(vec4f(f.xyz, z.w), f.w);
        }
        // a: s, |s|, whether about the origin, the offset point·(s − 1) (3).
        case HYBRID_KIND_SCALE: {
            let s = pf(a);
            var w: vec3f;
            if pb(a + 2u) {
                if add == HYBRID_ADD_NOTHING {
                    w = v * s;
                } else {
                    w = vec3f(fma(s, v.x, c.x), fma(s, v.y, c.y), fma(s, v.z, c.z));
                }
            } else {
                w = hybrid_scale_about(v, s, pv3(a + 3u));
            }
            let g = pf(a + 1u);
            var next_dr: f32;
            if squared {
                next_dr = g * g * dr;
            } else {
                next_dr = hybrid_derivative(add, g, dr);
            }
            out = HybridState(vec4f(w, z.w), next_dr);
        }
        // a: whether it turns, the rows of `Rotation::from_euler_deg` (3 × 3).
        case HYBRID_KIND_ROTATION: {
            if pb(a) {
                out.z = vec4f(rotate_rows(pv3(a + 1u), pv3(a + 4u), pv3(a + 7u), v), z.w);
            }
        }
        case HYBRID_KIND_TRANSLATION: {
            out.z = vec4f(v + pv3(a), z.w);
        }
        case HYBRID_KIND_ABS: {
            out.z = vec4f(abs(v), z.w);
        }
        case HYBRID_KIND_TETRAHEDRAL_FOLD: {
            out.z = vec4f(hybrid_fold_tetrahedral(v), z.w);
        }
        case HYBRID_KIND_OCTAHEDRAL_FOLD: {
            out.z = vec4f(hybrid_fold_octahedral(v), z.w);
        }
        // a: s, the offset c·(s − 1) (3), h = ½·offset_z.
        case HYBRID_KIND_MENGER: {
            var w = hybrid_scale_about(hybrid_fold_octahedral(v), pf(a), pv3(a + 1u));
            let h = pf(a + 4u);
            w.z = abs(w.z + h) - h;
            out = HybridState(vec4f(w, z.w), hybrid_grow(pf(a), dr, squared));
        }
        case HYBRID_KIND_MANDELBULB: {
            var r2 = n2;
            if four {
                r2 = hybrid_norm3(z);
            }
            let b = hybrid_bulb(v, sqrt(r2), dr, add, c, a);
            out = HybridState(vec4f(b.xyz, z.w), b.w);
        }
        case HYBRID_KIND_QUAT_SQUARE: {
            if squared {
                out.dr = 4.0 * n2 * dr;
            } else {
                out.dr = hybrid_derivative(add, 2.0 * sqrt(n2), dr);
            }
            if add == HYBRID_ADD_NOTHING {
                out.z = q_square(z);
            } else {
                out.z = q_square_add(z, c);
            }
        }
        case HYBRID_KIND_QUAT_CUBE: {
            if squared {
                out.dr = 9.0 * (n2 * n2) * dr;
            } else {
                out.dr = hybrid_derivative(add, 3.0 * n2, dr);
            }
            if add == HYBRID_ADD_NOTHING {
                out.z = q_mul(q_square(z), z);
            } else {
                out.z = q_mul(q_square(z), z) + c;
            }
        }
        // a: c (4; w = 0 in a 3D chain).
        case HYBRID_KIND_ADD_C: {
            out.z = z + pv4(a);
        }
        case HYBRID_KIND_ADD_POINT: {
            if add == HYBRID_ADD_POINT {
                out = HybridState(z + c, dr + 1.0);
            }
        }
        default: {}
    }
    return out;
}

fn hybrid_de(p: vec3f, f: Hybrid) -> f32 {
    var q = vec4f(p, 0.0);
    if f.four {
        q = slice_point(f.slice, p);
    }
    var z = q;
    var dr = 1.0;
    var n2 = hybrid_norm(z, f.four);
    var r2 = n2;
    for (var i = 1u; i <= f.iterations; i++) {
        // One pass of the chain: `n2` is |z|² until a step changes z.
        var fresh = true;
        for (var k = 0u; k < f.count; k++) {
            let s = f.chain + k * HYBRID_OP_STRIDE;
            let first = pu(s + 1u);
            let last = pu(s + 2u);
            if i < first || (last != 0u && i > last) {
                continue;
            }
            let kind = pu(s);
            let add = pu(s + 3u);
            let c = select(pv4(s + 4u), q, add == HYBRID_ADD_POINT);
            var n = n2;
            if !fresh && hybrid_reads_norm(kind) {
                n = hybrid_norm(z, f.four);
            }
            fresh = false;
            let next = hybrid_map(kind, s + HYBRID_OP_PARAMS, z, n, dr, add, c, f.four, f.squared);
            z = next.z;
            dr = next.dr;
        }
        n2 = hybrid_norm(z, f.four);
        r2 = n2;
        orbit_visit(z, true);
        if !(n2 <= f.bail2) {
            break;
        }
    }
    var de: f32;
    if !f.log {
        de = linear_de(r2, f.de_shift, dr);
    } else if f.squared {
        de = log_de_squared(r2, dr);
    } else {
        de = log_de(r2, dr);
    }
    // `outside_floor`: |p| − bound outside the bound where the estimate is not positive.
    let pp = fma(p.x, p.x, fma(p.y, p.y, p.z * p.z));
    let outside = f.bound * f.bound < pp;
    return select(de, sqrt(pp) - f.bound, outside && de <= 0.0);
}
