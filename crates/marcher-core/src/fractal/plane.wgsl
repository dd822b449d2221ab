// The WGSL twin of `plane.rs`: what the formulas of the complex plane share — the orbit
// of z ← z² + c with its derivative, and its colouring — in f32.

struct Plane {
    iterations: u32,
    escape_radius: f32,
    bail2: f32,
    coloring: u32,
    palette_a: vec3f,
    palette_b: vec3f,
    palette_c: vec3f,
    palette_d: vec3f,
}

fn plane_new(iterations: u32, escape_radius: f32, coloring: u32, palette: array<vec3f, 4>) -> Plane {
    return Plane(
        iterations,
        escape_radius,
        escape_radius * escape_radius,
        coloring,
        palette[0],
        palette[1],
        palette[2],
        palette[3],
    );
}

// `plane::colour` and its `bound`, from the end of the orbit: n iterations, |zₙ| and |z′ₙ|.
fn plane_colour(f: Plane, escaped: bool, n: f32, r_in: f32, dr: f32, pixel_size: f32) -> vec3f {
    if f.coloring == 0u {
        return select(vec3f(1.0, 0.0, 0.0), vec3f(0.0), escaped);
    }
    if !escaped {
        return vec3f(0.0);
    }
    if f.coloring == 1u {
        // The Rust's floor of 1e-300 as the least normal f32.
        let ratio = max(log(r_in) / log(f.escape_radius), 1.17549435e-38);
        let nu = n + 1.0 - log(ratio) / 0.6931471805599453;
        let phase = (f.palette_c * (0.05 * nu) + f.palette_d) * 6.283185307179586;
        return f.palette_a + f.palette_b * cos(phase);
    }
    let r = max(r_in, 1e-20);
    let bound = 0.5 * r * log(r) / max(dr, 1e-20);
    // x^¼ as two square roots.
    return vec3f(sqrt(sqrt(clamp(bound / pixel_size, 0.0, 1.0))));
}

// `plane::iterate`: z ← z² + c from z₀ with z′ ← 2·z·z′ (+ 1 where `add_one`: the
// derivative by c) from z′₀; the colour, and 1 in w where the orbit stayed.
fn plane_orbit(z0: vec2f, c: vec2f, dz0: vec2f, add_one: bool, f: Plane, pixel_size: f32) -> vec4f {
    var z = z0;
    var dz = dz0;
    let one = select(0.0, 1.0, add_one);
    var n = 0.0;
    var alive = true;
    for (var i = 0u; i < f.iterations; i++) {
        // z′ ← (2 + 0i)·z·z′ (+ 1) from the z before the step, (2 + 0i)·z being 2z for a
        // finite z.
        let tz = 2.0 * z;
        dz = vec2f(tz.x * dz.x - tz.y * dz.y + one, tz.x * dz.y + tz.y * dz.x);
        z = vec2f(z.x * z.x - z.y * z.y + c.x, z.x * z.y + z.y * z.x + c.y);
        n = n + 1.0;
        alive = fma(z.x, z.x, z.y * z.y) <= f.bail2;
        if !alive {
            break;
        }
    }
    let r = sqrt(fma(z.x, z.x, z.y * z.y));
    let dr = sqrt(fma(dz.x, dz.x, dz.y * dz.y));
    let colour = plane_colour(f, !alive, n, r, dr, pixel_size);
    return vec4f(colour, select(0.0, 1.0, alive));
}
