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

// The real powers' iteration uses `math.wgsl`, the twin of `lane::math` (the Cephes
// approximations with their range reductions): WGSL leaves the precision of its builtins
// open, and lavapipe's asin and acos are off by a few 1e-4.

// `angles_real`: (ring, height, cos nφ, sin nφ) from the angles, given r = |z| and rn = rⁿ.
fn mandelbulb_angles_real(z: vec3f, r: f32, rn: f32, f: Mandelbulb) -> vec4f {
    let safe = max(r, 1e-30);
    let cz = clamp(z.z / safe, -1.0, 1.0);
    var theta: f32;
    if f.polar {
        theta = math_acos(cz);
    } else {
        theta = math_asin(cz);
    }
    theta = theta + f.theta_offset;
    let phi = math_atan2(z.y, z.x) + f.phi_offset;
    let t = math_sin_cos(theta * f.power);
    let sc = math_sin_cos(phi * f.power);
    let rh = select(t.yx, t, f.polar);
    return vec4f(rh.x * rn, rh.y * rn, sc.y, sc.x);
}

// `angles_whole`: the same from (ρ + i·z)ⁿ and ((x + i·y)/ρ)ⁿ.
fn mandelbulb_angles_whole(z: vec3f, n: u32, f: Mandelbulb) -> vec4f {
    let rho = sqrt(fma(z.x, z.x, z.y * z.y));
    let ab = select(vec2f(rho, z.z), vec2f(z.z, rho), f.polar);
    var elevation = math_cpowi(ab, n);
    let on_axis = rho <= 0.0;
    let inv = 1.0 / select(rho, 1.0, on_axis);
    let unit = vec2f(select(z.x * inv, 1.0, on_axis), select(z.y * inv, 0.0, on_axis));
    var spin = math_cpowi(unit, n);
    if f.theta_turned {
        elevation = math_cmul(elevation, f.theta_turn);
    }
    if f.phi_turned {
        spin = math_cmul(spin, f.phi_turn);
    }
    let rh = select(elevation, elevation.yx, f.polar);
    return vec4f(rh, spin);
}

// `step` with c added (the point, or the Julia constant): (z, dr).
fn mandelbulb_step(z: vec3f, r: f32, dr: f32, c: vec3f, f: Mandelbulb) -> vec4f {
    var rn1: f32;
    var a: vec4f;
    if f.whole {
        rn1 = math_powi(r, f.k);
        a = mandelbulb_angles_whole(z, f.k + 1u, f);
    } else {
        rn1 = math_pow(r, f.n1);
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
