// The WGSL twin of `lane/math.rs`'s f32 functions (Cephes), operation for operation, for
// the formulas whose Rust calls them (the Mandelbulb's powers that are not whole, and its
// hybrid step), and the lane types' min, max and clamp, NaN and signed zeros included.

// The lane types' min and max (`self < other ? self : other`), NaN and signed zeros
// included, where the Rust takes them.
fn math_max(a: f32, b: f32) -> f32 {
    return select(b, a, a > b);
}

fn math_min(a: f32, b: f32) -> f32 {
    return select(b, a, a < b);
}

fn math_clamp(x: f32, lo: f32, hi: f32) -> f32 {
    return math_min(math_max(x, lo), hi);
}

fn math_negate_where(mask: bool, v: f32) -> f32 {
    return select(v, -v, mask);
}

fn math_clamp_keep_nan(x: f32, lo: f32, hi: f32) -> f32 {
    return math_min(hi, math_max(lo, x));
}

fn math_quarter_turns(m: f32, c: f32, u: f32, w: f32) -> f32 {
    let hi = m * bitcast<f32>(0x3f490fdcu);
    let cu = c * u;
    let s = hi + cu;
    let err = cu - (s - hi);
    return s + (err + fma(m, bitcast<f32>(0xb3aeef4cu), c * w));
}

// (sin x, cos x).
fn math_sin_cos(x: f32) -> vec2f {
    let kq = floor(fma(x, bitcast<f32>(0x3f22f983u), 0.5));
    var r = fma(kq, -bitcast<f32>(0x3fc90fdbu), x);
    r = fma(kq, -bitcast<f32>(0xb33bbd2eu), r);
    r = fma(kq, -bitcast<f32>(0xa6f72cedu), r);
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
    let sin = math_negate_where(q > 1.5, select(s, c, swap));
    let cos = math_negate_where(q > 0.5 && q < 2.5, select(c, s, swap));
    return vec2f(sin, cos);
}

// (m, u, w) with atan(num/den) = m·π/4 + u + w.
fn math_atan_octant(num: f32, den: f32) -> vec3f {
    let mid = num > den * 0.41421357;
    let h = select(1.0, 0.5, den > 1.0);
    let nh = num * h;
    let dh = den * h;
    let t = select(num, nh - dh, mid) / select(den, nh + dh, mid);
    let m = select(0.0, 1.0, mid);
    let z = t * t;
    var p = fma(z, 8.0537446e-2, -1.3877685e-1);
    p = fma(z, p, 1.9977711e-1);
    p = fma(z, p, -3.333295e-1);
    return vec3f(m, t, (t * z) * p);
}

fn math_atan2(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    let swap = ax < ay;
    let num = select(ay, ax, swap);
    let den = select(ax, ay, swap);
    let o = math_atan_octant(num, select(den, 1.0, den <= 0.0));
    var m = select(o.x, 2.0 - o.x, swap);
    var c = select(1.0, -1.0, swap);
    let left = x < 0.0;
    m = select(m, 4.0 - m, left);
    c = math_negate_where(left, c);
    let below = y < 0.0;
    return math_quarter_turns(math_negate_where(below, m), math_negate_where(below, c), o.y, o.z);
}

// (m, c, u, w) with asin|x| = m·π/4 + c·(u + w).
fn math_asin_parts(x: f32) -> vec4f {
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

fn math_asin(x_in: f32) -> f32 {
    let x = math_clamp_keep_nan(x_in, -1.0, 1.0);
    let a = math_asin_parts(x);
    let neg = x < 0.0;
    return math_quarter_turns(math_negate_where(neg, a.x), math_negate_where(neg, a.y), a.z, a.w);
}

fn math_acos(x_in: f32) -> f32 {
    let x = math_clamp_keep_nan(x_in, -1.0, 1.0);
    let a = math_asin_parts(x);
    let neg = x < 0.0;
    let m = 2.0 - math_negate_where(neg, a.x);
    return math_quarter_turns(m, math_negate_where(!neg, a.y), a.z, a.w);
}

// 2ⁿ for a whole n from its bits (`exp2_int_f32`).
fn math_exp2_int(n: f32) -> f32 {
    let biased = u32(clamp(floor(n) + 127.0, 0.0, 255.0));
    return bitcast<f32>(biased << 23u);
}

fn math_exp_with_tail(x_in: f32, tail: f32) -> f32 {
    let x = math_clamp_keep_nan(x_in, -104.0, 89.0);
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
    let scale = select(select(1.0, bitcast<f32>(0x1f800000u), down), bitcast<f32>(0x5f800000u), up);
    return (y * math_exp2_int(n - s)) * scale;
}

// ln x for positive normal x (`ln_f32`).
fn math_ln(x: f32) -> f32 {
    let bits = bitcast<u32>(x);
    let e0 = i32((bits >> 23u) & 0xffu) - 127;
    let m0 = bitcast<f32>((bits & 0x007fffffu) | 0x3f800000u);
    let big = m0 > 1.4142135;
    let m = select(m0, 0.5 * m0, big);
    let e = f32(e0 + select(0, 1, big));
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

// x^y for x ≥ 0 and y > 0, the exponents the Mandelbulb step takes (`pow` without its
// branches for y ≤ 0, which need +∞).
fn math_pow(x: f32, y: f32) -> f32 {
    let ax = abs(x);
    let tiny = ax < 1.1754944e-38;
    let xs = select(ax, ax * 16777216.0, tiny);
    let e = select(0.0, -24.0, tiny);
    let l = fma(e, 0.6933594, fma(e, -2.1219444e-4, math_ln(xs)));
    let p = y * l;
    let splittable = abs(p) <= 2048.0 && abs(y) <= 1e30;
    let tail = select(0.0, fma(y, l, -p), splittable);
    let r = math_exp_with_tail(p, tail);
    let regular = 0.0 < ax && ax <= F32_MAX;
    return select(ax, r, regular);
}

// (a + i·b)·(c + i·d).
fn math_cmul(z: vec2f, w: vec2f) -> vec2f {
    return vec2f(fma(z.x, w.x, -(z.y * w.y)), fma(z.x, w.y, z.y * w.x));
}

// zᵏ by repeated squaring, for a whole k from 1 to 16. The Rust's loops as loops of four
// trips, which the compilers unroll: lavapipe ends an invocation's loops after 65535 trips
// in all, which a chain of ops inside a ray march comes near.
fn math_cpowi(z: vec2f, k_in: u32) -> vec2f {
    var base = z;
    var k = k_in;
    for (var n = 0u; n < 4u; n++) {
        if (k & 1u) == 0u {
            base = math_cmul(base, base);
            k >>= 1u;
        }
    }
    var out = base;
    k >>= 1u;
    for (var n = 0u; n < 4u; n++) {
        if k > 0u {
            base = math_cmul(base, base);
            if (k & 1u) == 1u {
                out = math_cmul(out, base);
            }
            k >>= 1u;
        }
    }
    return out;
}

// rᵏ by repeated squaring, for a whole k from 0 to 15.
fn math_powi(r: f32, k_in: u32) -> f32 {
    var out = 1.0;
    var base = r;
    var k = k_in;
    for (var n = 0u; n < 4u; n++) {
        if (k & 1u) == 1u {
            out *= base;
        }
        k >>= 1u;
        if k > 0u {
            base *= base;
        }
    }
    return out;
}
