// The WGSL twin of `mandelbulb.rs`: the triplex power z ← zⁿ + c, whole powers without trigonometry.

struct Mandelbulb {
    power: f32,
    iterations: u32,
    bail2: f32,
    polar: bool,
    julia: bool,
    c: vec3f,
    // `whole_power`: where n is whole in [2, 16], k = n − 1 for the multiplication chain.
    whole: bool,
    k: u32,
    // The real power's exponent n − 1, and the angle offsets in radians.
    n1: f32,
    theta_offset: f32,
    phi_offset: f32,
    // `turn`'s constant unit complex numbers (cos, sin) of n·offset, where an offset is set.
    theta_turned: bool,
    theta_turn: vec2f,
    phi_turned: bool,
    phi_turn: vec2f,
}

// `f32::to_radians`'s factor, π/180 rounded to f32.
const MANDELBULB_RADS_PER_DEG: f32 = 0.017453292;

fn mandelbulb_load(b: u32) -> Mandelbulb {
    let n = pf(b + MANDELBULB_POWER);
    let r = pf(b + MANDELBULB_ESCAPE_RADIUS);
    let theta_deg = pf(b + MANDELBULB_THETA_OFFSET_DEG);
    let phi_deg = pf(b + MANDELBULB_PHI_OFFSET_DEG);
    let theta = theta_deg * MANDELBULB_RADS_PER_DEG;
    let phi = phi_deg * MANDELBULB_RADS_PER_DEG;
    let whole = fract(n) == 0.0 && n >= 2.0 && n <= 16.0;
    return Mandelbulb(
        n,
        pu(b + MANDELBULB_ITERATIONS),
        r * r,
        pb(b + MANDELBULB_POLAR),
        pb(b + MANDELBULB_JULIA),
        pv3(b + MANDELBULB_C),
        whole,
        select(0u, u32(n) - 1u, whole),
        n - 1.0,
        theta,
        phi,
        theta_deg != 0.0,
        vec2f(cos(n * theta), sin(n * theta)),
        phi_deg != 0.0,
        vec2f(cos(n * phi), sin(n * phi)),
    );
}

// (a + i·b)·(c + i·d).
fn mandelbulb_cmul(z: vec2f, w: vec2f) -> vec2f {
    return vec2f(fma(z.x, w.x, -(z.y * w.y)), fma(z.x, w.y, z.y * w.x));
}

// (a + i·b)ᵏ by repeated squaring, the lowest set bit of k starting the product.
fn mandelbulb_cpowi(z: vec2f, k_in: u32) -> vec2f {
    var base = z;
    var k = k_in;
    while k != 0u && (k & 1u) == 0u {
        base = mandelbulb_cmul(base, base);
        k = k >> 1u;
    }
    var out = base;
    k = k >> 1u;
    while k > 0u {
        base = mandelbulb_cmul(base, base);
        if (k & 1u) == 1u {
            out = mandelbulb_cmul(out, base);
        }
        k = k >> 1u;
    }
    return out;
}

// rᵏ by repeated squaring.
fn mandelbulb_powi(r: f32, k_in: u32) -> f32 {
    var out = 1.0;
    var base = r;
    var k = k_in;
    while k > 0u {
        if (k & 1u) == 1u {
            out *= base;
        }
        k = k >> 1u;
        if k > 0u {
            base *= base;
        }
    }
    return out;
}

// `lane::math`'s functions of f32 lanes (the Cephes approximations with their range
// reductions), which the real powers' iteration uses: WGSL leaves the precision of its
// builtins open, and lavapipe's asin and acos are off by a few 1e-4.

// π/4 in two parts, hi with 22 significant bits.
const MANDELBULB_PIO4_HI: f32 = 7.853982449e-01;
const MANDELBULB_PIO4_LO: f32 = -8.146034247e-08;

// `quarter_turns`: m·π/4 + c·(u + w), m·hi + c·u summed with its rounding error recovered.
fn mandelbulb_quarter_turns(m: f32, c: f32, u: f32, w: f32) -> f32 {
    let hi = m * MANDELBULB_PIO4_HI;
    let cu = c * u;
    let s = hi + cu;
    let err = cu - (s - hi);
    return s + (err + fma(m, MANDELBULB_PIO4_LO, c * w));
}

// `clamp_keep_nan`: hi.min(lo.max(x)) with the lanes' min and max.
fn mandelbulb_clamp(x: f32, lo: f32, hi: f32) -> f32 {
    let a = select(x, lo, lo > x);
    return select(a, hi, hi < a);
}

// `ln_f32`: x = m·2ᵉ with m in [√½, √2), then `ln_reduced`.
fn mandelbulb_ln(x: f32) -> f32 {
    let bits = bitcast<u32>(x);
    let m0 = bitcast<f32>((bits & 0x007fffffu) | 0x3f800000u);
    let big = m0 > 1.4142135;
    let m = select(m0, 0.5 * m0, big);
    let e = f32(i32((bits >> 23u) & 0xffu) - 127 + select(0, 1, big));
    let t = m - 1.0;
    let t2 = t * t;
    let t4 = t2 * t2;
    let q0 = fma(t, -2.4999994e-1, 3.333333e-1);
    let q1 = fma(t, -1.6668058e-1, 2.0000714e-1);
    let q2 = fma(t, -1.2420141e-1, 1.4249323e-1);
    let q3 = fma(t, -1.151461e-1, 1.16769984e-1);
    let r0 = fma(q1, t2, q0);
    let r1 = fma(q3, t2, q2);
    let p = fma(t4 * t4, 7.0376836e-2, fma(r1, t4, r0));
    let low = fma(e, -2.1219444e-4, t2 * -0.5);
    let y = fma(t * t2, p, low);
    return fma(e, 0.6933594, t + y);
}

// `exp2_int_f32`: 2ⁿ for a whole n from its bits, +∞ above the normal range, 0 below.
fn mandelbulb_exp2_int(n: f32) -> f32 {
    return bitcast<f32>(u32(clamp(floor(n) + 127.0, 0.0, 255.0)) << 23u);
}

// `exp_with_tail`: e^(x + tail), Cody–Waite reduction and `expf`'s polynomial, ·2ⁿ in two
// exact steps.
fn mandelbulb_exp_with_tail(x_in: f32, tail: f32) -> f32 {
    let x = mandelbulb_clamp(x_in, -104.0, 89.0);
    let n = floor(fma(x, 1.442695, 0.5));
    var r = fma(n, -0.6933594, x);
    r = fma(n, 2.1219444e-4, r) + tail;
    var p = fma(r, 1.9875691e-4, 1.3981999e-3);
    p = fma(r, p, 8.333452e-3);
    p = fma(r, p, 4.1665796e-2);
    p = fma(r, p, 1.6666666e-1);
    p = fma(r, p, 0.5);
    let y = fma(p, r * r, r) + 1.0;
    let up = n >= 64.0;
    let down = n <= -64.0;
    let s = select(select(0.0, -64.0, down), 64.0, up);
    let scale = select(select(1.0, 5.421010862e-20, down), 1.844674407e+19, up);
    return (y * mandelbulb_exp2_int(n - s)) * scale;
}

// `pow` for y > 0 (the power less one): e^(y·ln x) with the product's rounding error
// folded into the reduction; 0 at x = 0 and +∞ at +∞, as there.
fn mandelbulb_pow(x: f32, y: f32) -> f32 {
    let ax = abs(x);
    let tiny = ax < 1.1754944e-38;
    let xs = select(ax, ax * 16777216.0, tiny);
    let e = select(0.0, -24.0, tiny);
    let l = fma(e, 0.6933594, fma(e, -2.1219444e-4, mandelbulb_ln(xs)));
    let p = y * l;
    let splittable = abs(p) <= 2048.0 && abs(y) <= 1e30;
    let tail = select(0.0, fma(y, l, -p), splittable);
    let r = mandelbulb_exp_with_tail(p, tail);
    let regular = 0.0 < ax && ax <= F32_MAX;
    return select(ax, r, regular);
}

// `asin_parts`: asin|x| = m·π/4 + c·(u + w), `asinf`'s polynomial about 0 or about 1.
fn mandelbulb_asin_parts(x: f32) -> vec4f {
    let a = abs(x);
    let big = a > 0.5;
    let z = select(a * a, (1.0 - a) * 0.5, big);
    let s = select(a, sqrt(z), big);
    var p = fma(z, 4.21632e-2, 2.4181312e-2);
    p = fma(z, p, 4.5470025e-2);
    p = fma(z, p, 7.4953005e-2);
    p = fma(z, p, 1.6666752e-1);
    return vec4f(select(0.0, 2.0, big), select(1.0, -2.0, big), s, (s * z) * p);
}

fn mandelbulb_asin(x_in: f32) -> f32 {
    let x = mandelbulb_clamp(x_in, -1.0, 1.0);
    let q = mandelbulb_asin_parts(x);
    let neg = x < 0.0;
    return mandelbulb_quarter_turns(select(q.x, -q.x, neg), select(q.y, -q.y, neg), q.z, q.w);
}

// π/2 − asin x.
fn mandelbulb_acos(x_in: f32) -> f32 {
    let x = mandelbulb_clamp(x_in, -1.0, 1.0);
    let q = mandelbulb_asin_parts(x);
    let neg = x < 0.0;
    let m = 2.0 - select(q.x, -q.x, neg);
    return mandelbulb_quarter_turns(m, select(-q.y, q.y, neg), q.z, q.w);
}

// `atan_octant`: atan(num/den) = m·π/4 + u + w for 0 ≤ num ≤ den, den > 0.
fn mandelbulb_atan_octant(num: f32, den: f32) -> vec3f {
    let mid = num > den * 0.41421357;
    let h = select(1.0, 0.5, den > 1.0);
    let nh = num * h;
    let dh = den * h;
    let t = select(num, nh - dh, mid) / select(den, nh + dh, mid);
    let z = t * t;
    var p = fma(z, 8.0537446e-2, -1.3877685e-1);
    p = fma(z, p, 1.9977711e-1);
    p = fma(z, p, -3.333295e-1);
    return vec3f(select(0.0, 1.0, mid), t, (t * z) * p);
}

// `atan2`: the first octant reflected by counting quarter turns; atan2(0, 0) = 0, and −0
// counts as +0.
fn mandelbulb_atan2(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    let swap = ax < ay;
    let num = select(ay, ax, swap);
    let den = select(ax, ay, swap);
    let o = mandelbulb_atan_octant(num, select(den, 1.0, den <= 0.0));
    var m = select(o.x, 2.0 - o.x, swap);
    var c = select(1.0, -1.0, swap);
    let left = x < 0.0;
    m = select(m, 4.0 - m, left);
    c = select(c, -c, left);
    let below = y < 0.0;
    return mandelbulb_quarter_turns(select(m, -m, below), select(c, -c, below), o.y, o.z);
}

// `sin_cos`: (sin x, cos x), Cody–Waite reduction by π/2 in three parts, `sinf`/`cosf`'s
// polynomials and the quadrant's swaps and signs.
fn mandelbulb_sin_cos(x: f32) -> vec2f {
    let kq = floor(fma(x, 6.366197467e-01, 0.5));
    var r = fma(kq, -1.570796371e+00, x);
    r = fma(kq, 4.371138829e-08, r);
    r = fma(kq, 1.715124510e-15, r);
    let z = r * r;
    var sp = fma(z, -1.9515296e-4, 8.332161e-3);
    sp = fma(z, sp, -1.6666655e-1);
    var cp = fma(z, 2.4433157e-5, -1.3887316e-3);
    cp = fma(z, cp, 4.1666646e-2);
    cp = fma(z, cp, -0.5);
    let s = fma(r * z, sp, r);
    let c = fma(z, cp, 1.0);
    let half = floor(kq * 0.5);
    let quarter = floor(kq * 0.25);
    let odd = fma(half, -2.0, kq);
    let q = fma(quarter, -4.0, kq);
    let swap = odd > 0.5;
    var sin_x = select(s, c, swap);
    var cos_x = select(c, s, swap);
    sin_x = select(sin_x, -sin_x, q > 1.5);
    cos_x = select(cos_x, -cos_x, q > 0.5 && q < 2.5);
    return vec2f(sin_x, cos_x);
}

// `angles_real`: (ring, height, cos nφ, sin nφ) from the angles, given r = |z| and rn = rⁿ.
fn mandelbulb_angles_real(z: vec3f, r: f32, rn: f32, f: Mandelbulb) -> vec4f {
    let safe = max(r, 1e-30);
    let cz = clamp(z.z / safe, -1.0, 1.0);
    var theta: f32;
    if f.polar {
        theta = mandelbulb_acos(cz);
    } else {
        theta = mandelbulb_asin(cz);
    }
    theta = theta + f.theta_offset;
    let phi = mandelbulb_atan2(z.y, z.x) + f.phi_offset;
    let t = mandelbulb_sin_cos(theta * f.power);
    let sc = mandelbulb_sin_cos(phi * f.power);
    let rh = select(t.yx, t, f.polar);
    return vec4f(rh.x * rn, rh.y * rn, sc.y, sc.x);
}

// `angles_whole`: the same from (ρ + i·z)ⁿ and ((x + i·y)/ρ)ⁿ.
fn mandelbulb_angles_whole(z: vec3f, n: u32, f: Mandelbulb) -> vec4f {
    let rho = sqrt(fma(z.x, z.x, z.y * z.y));
    let ab = select(vec2f(rho, z.z), vec2f(z.z, rho), f.polar);
    var elevation = mandelbulb_cpowi(ab, n);
    let on_axis = rho <= 0.0;
    let inv = 1.0 / select(rho, 1.0, on_axis);
    let unit = vec2f(select(z.x * inv, 1.0, on_axis), select(z.y * inv, 0.0, on_axis));
    var spin = mandelbulb_cpowi(unit, n);
    if f.theta_turned {
        elevation = mandelbulb_cmul(elevation, f.theta_turn);
    }
    if f.phi_turned {
        spin = mandelbulb_cmul(spin, f.phi_turn);
    }
    let rh = select(elevation, elevation.yx, f.polar);
    return vec4f(rh, spin);
}

// `step` with c added (the point, or the Julia constant): (z, dr).
fn mandelbulb_step(z: vec3f, r: f32, dr: f32, c: vec3f, f: Mandelbulb) -> vec4f {
    var rn1: f32;
    var a: vec4f;
    if f.whole {
        rn1 = mandelbulb_powi(r, f.k);
        a = mandelbulb_angles_whole(z, f.k + 1u, f);
    } else {
        rn1 = mandelbulb_pow(r, f.n1);
        a = mandelbulb_angles_real(z, r, rn1 * r, f);
    }
    let g = rn1 * dr;
    let next_dr = select(fma(f.power, g, 1.0), f.power * g, f.julia);
    return vec4f(fma(a.x, a.z, c.x), fma(a.x, a.w, c.y), a.y + c.z, next_dr);
}

// `V3::dot(z, z)`.
fn mandelbulb_norm2(z: vec3f) -> f32 {
    return fma(z.x, z.x, fma(z.y, z.y, z.z * z.z));
}

fn mandelbulb_de(p: vec3f, f: Mandelbulb) -> f32 {
    let c = select(p, f.c, f.julia);
    var z = p;
    var dr = 1.0;
    var r2 = mandelbulb_norm2(z);
    for (var n = 0u; n < f.iterations; n++) {
        let next = mandelbulb_step(z, sqrt(r2), dr, c, f);
        z = next.xyz;
        dr = next.w;
        r2 = mandelbulb_norm2(z);
        orbit_visit(vec4f(z, 0.0), true);
        let alive = r2 <= f.bail2;
        if !alive {
            break;
        }
    }
    return log_de(r2, dr);
}
