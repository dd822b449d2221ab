// The WGSL twin of `julia2d.rs`: z ← z² + c from z₀ with ∂z/∂z₀, coloured as `plane.rs` does, in f32.

struct Julia2d {
    c: vec2f,
    iterations: u32,
    escape_radius: f32,
    bail2: f32,
    coloring: u32,
    palette_a: vec3f,
    palette_b: vec3f,
    palette_c: vec3f,
    palette_d: vec3f,
}

fn julia2d_load(b: u32) -> Julia2d {
    let r = pf(b + JULIA2D_ESCAPE_RADIUS);
    return Julia2d(
        pv2(b + JULIA2D_C),
        pu(b + JULIA2D_ITERATIONS),
        r,
        r * r,
        pu(b + JULIA2D_COLORING),
        pv3(b + JULIA2D_PALETTE_A),
        pv3(b + JULIA2D_PALETTE_B),
        pv3(b + JULIA2D_PALETTE_C),
        pv3(b + JULIA2D_PALETTE_D),
    );
}

// `plane::colour` and its `bound`, from the end of the orbit: n iterations, |zₙ| and |z′ₙ|.
fn julia2d_colour(f: Julia2d, escaped: bool, n: f32, r_in: f32, dr: f32, pixel_size: f32) -> vec3f {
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

fn julia2d_plane(x: f32, y: f32, pixel_size: f32, f: Julia2d) -> vec4f {
    let c = f.c;
    var z = vec2f(x, y);
    var dz = vec2f(1.0, 0.0);
    var n = 0.0;
    var alive = true;
    for (var i = 0u; i < f.iterations; i++) {
        // z′ ← (2 + 0i)·z·z′ + 0 from the z before the step, (2 + 0i)·z being 2z for a
        // finite z.
        let tz = 2.0 * z;
        dz = vec2f(tz.x * dz.x - tz.y * dz.y, tz.x * dz.y + tz.y * dz.x);
        z = vec2f(z.x * z.x - z.y * z.y + c.x, z.x * z.y + z.y * z.x + c.y);
        n = n + 1.0;
        alive = fma(z.x, z.x, z.y * z.y) <= f.bail2;
        if !alive {
            break;
        }
    }
    let r = sqrt(fma(z.x, z.x, z.y * z.y));
    let dr = sqrt(fma(dz.x, dz.x, dz.y * dz.y));
    let colour = julia2d_colour(f, !alive, n, r, dr, pixel_size);
    return vec4f(colour, select(0.0, 1.0, alive));
}
