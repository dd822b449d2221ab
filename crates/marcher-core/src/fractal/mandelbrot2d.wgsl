// The WGSL twin of `mandelbrot2d.rs`: z ← z² + c from 0 with ∂z/∂c, coloured as `plane.rs` does, in f32.

struct Mandelbrot2d {
    iterations: u32,
    escape_radius: f32,
    bail2: f32,
    coloring: u32,
    palette_a: vec3f,
    palette_b: vec3f,
    palette_c: vec3f,
    palette_d: vec3f,
}

fn mandelbrot2d_load(b: u32) -> Mandelbrot2d {
    let r = pf(b + MANDELBROT2D_ESCAPE_RADIUS);
    return Mandelbrot2d(
        pu(b + MANDELBROT2D_ITERATIONS),
        r,
        r * r,
        pu(b + MANDELBROT2D_COLORING),
        pv3(b + MANDELBROT2D_PALETTE_A),
        pv3(b + MANDELBROT2D_PALETTE_B),
        pv3(b + MANDELBROT2D_PALETTE_C),
        pv3(b + MANDELBROT2D_PALETTE_D),
    );
}

// `plane::colour` and its `bound`, from the end of the orbit: n iterations, |zₙ| and
// |z′ₙ|·2^-dz_exp.
fn mandelbrot2d_colour(f: Mandelbrot2d, escaped: bool, n: f32, r_in: f32, dr: f32, dz_exp: i32, pixel_size: f32) -> vec3f {
    if f.coloring == 0u {
        return select(vec3f(1.0, 0.0, 0.0), vec3f(0.0), escaped);
    }
    if !escaped {
        return vec3f(0.0);
    }
    if f.coloring == 1u {
        let ratio = max(log(r_in) / log(f.escape_radius), 1.17549435e-38);
        let nu = n + 1.0 - log(ratio) / 0.6931471805599453;
        let phase = (f.palette_c * (0.05 * nu) + f.palette_d) * 6.283185307179586;
        return f.palette_a + f.palette_b * cos(phase);
    }
    let r = max(r_in, 1e-20);
    var bound = 0.5 * r * log(r) / max(dr, 1e-20);
    if dz_exp > 0 {
        bound = ldexp(ldexp(bound, -100), -min(dz_exp - 100, 100));
    }
    // x^¼ as two square roots.
    return vec3f(sqrt(sqrt(clamp(bound / pixel_size, 0.0, 1.0))));
}

fn mandelbrot2d_plane(x: f32, y: f32, pixel_size: f32, f: Mandelbrot2d) -> vec4f {
    let c = vec2f(x, y);
    var z = vec2f(0.0);
    var dz = vec2f(0.0);
    // z′ is kept as dz·2^dz_exp: near the set it outgrows the range of f32 (not of the
    // Rust's f64), and scaling by powers of two changes no bit of its significand.
    var dz_exp = 0;
    var dc = 1.0;
    var n = 0.0;
    var alive = true;
    for (var i = 0u; i < f.iterations; i++) {
        // z′ ← (2 + 0i)·z·z′ + 1, the (2 + 0i)·z being 2z for a finite z.
        let tz = 2.0 * z;
        let dz_next = vec2f(tz.x * dz.x - tz.y * dz.y + dc, tz.x * dz.y + tz.y * dz.x);
        let z_next = vec2f(z.x * z.x - z.y * z.y + c.x, z.x * z.y + z.y * z.x + c.y);
        dz = dz_next;
        z = z_next;
        n = n + 1.0;
        if max(abs(dz.x), abs(dz.y)) > 1e30 {
            dz = ldexp(dz, vec2i(-100));
            dz_exp += 100;
            dc = ldexp(dc, -100);
        }
        alive = fma(z.x, z.x, z.y * z.y) <= f.bail2;
        if !alive {
            break;
        }
    }
    let r = sqrt(fma(z.x, z.x, z.y * z.y));
    let dr = sqrt(fma(dz.x, dz.x, dz.y * dz.y));
    let colour = mandelbrot2d_colour(f, !alive, n, r, dr, dz_exp, pixel_size);
    return vec4f(colour, select(0.0, 1.0, alive));
}
