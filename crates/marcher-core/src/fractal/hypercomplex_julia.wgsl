// The WGSL twin of `hypercomplex_julia.rs`: two complex orbits a ← a² + c_a, b ← b² + c_b.

struct HypercomplexJulia {
    // The planes' constants c_a and c_b.
    ca: vec2f,
    cb: vec2f,
    iterations: u32,
    bail2: f32,
    slice: Slice,
}

fn hypercomplex_julia_load(b: u32) -> HypercomplexJulia {
    let c = pv4(b + HYPERCOMPLEX_JULIA_C);
    let r = pf(b + HYPERCOMPLEX_JULIA_ESCAPE_RADIUS);
    return HypercomplexJulia(
        vec2f(c.x - c.w, c.y + c.z),
        vec2f(c.x + c.w, c.y - c.z),
        pu(b + HYPERCOMPLEX_JULIA_ITERATIONS),
        r * r,
        slice_new(pf(b + HYPERCOMPLEX_JULIA_SLICE_W), pv3(b + HYPERCOMPLEX_JULIA_SLICE_ROTATION_DEG)),
    );
}

// One complex orbit: its value, |·|², and |derivative|² while it has not escaped.
struct HypercomplexJuliaPlane {
    re: f32,
    im: f32,
    r2: f32,
    d2: f32,
    alive: bool,
}

fn hypercomplex_julia_start(re: f32, im: f32) -> HypercomplexJuliaPlane {
    return HypercomplexJuliaPlane(re, im, fma(re, re, im * im), 1.0, true);
}

// a ← a² + c, |a′|² ← 4·|a|²·|a′|², frozen once |a|² exceeds `bail2`.
fn hypercomplex_julia_step(a: HypercomplexJuliaPlane, c: vec2f, bail2: f32) -> HypercomplexJuliaPlane {
    if !a.alive {
        return a;
    }
    let two = a.re + a.re;
    let re = fma(a.re, a.re, c.x) - a.im * a.im;
    let im = fma(two, a.im, c.y);
    let r2 = fma(re, re, im * im);
    return HypercomplexJuliaPlane(re, im, r2, (4.0 * a.r2) * a.d2, r2 <= bail2);
}

// ½·|a|·ln|a|/|a′| where the orbit escaped, else 0.
fn hypercomplex_julia_distance(a: HypercomplexJuliaPlane) -> f32 {
    return select(max(log_de_squared(a.r2, a.d2), 0.0), 0.0, a.alive);
}

fn hypercomplex_julia_de(p: vec3f, f: HypercomplexJulia) -> f32 {
    let q = slice_point(f.slice, p);
    var a = hypercomplex_julia_start(q.x - q.w, q.y + q.z);
    var b = hypercomplex_julia_start(q.x + q.w, q.y - q.z);
    for (var n = 0u; n < f.iterations; n++) {
        a = hypercomplex_julia_step(a, f.ca, f.bail2);
        b = hypercomplex_julia_step(b, f.cb, f.bail2);
        let h = vec4f(
            0.5 * (a.re + b.re),
            0.5 * (a.im + b.im),
            0.5 * (a.im - b.im),
            0.5 * (b.re - a.re),
        );
        orbit_visit(h, a.alive && b.alive);
        // Both orbits run to the end: one may escape after the other.
        if !(a.alive || b.alive) {
            break;
        }
    }
    return max(hypercomplex_julia_distance(a), hypercomplex_julia_distance(b)) * 0.70710677;
}
