// The WGSL twin of `mandelbrot2d.rs`: z ← z² + c from 0 with ∂z/∂c, coloured as `plane.rs` does, in f32.

struct Mandelbrot2d {
    plane: Plane,
}

fn mandelbrot2d_load(b: u32) -> Mandelbrot2d {
    let palette = array<vec3f, 4>(
        pv3(b + MANDELBROT2D_PALETTE_A),
        pv3(b + MANDELBROT2D_PALETTE_B),
        pv3(b + MANDELBROT2D_PALETTE_C),
        pv3(b + MANDELBROT2D_PALETTE_D),
    );
    return Mandelbrot2d(
        plane_new(pu(b + MANDELBROT2D_ITERATIONS), pf(b + MANDELBROT2D_ESCAPE_RADIUS), pu(b + MANDELBROT2D_COLORING), palette),
    );
}

fn mandelbrot2d_plane(x: f32, y: f32, pixel_size: f32, f: Mandelbrot2d) -> vec4f {
    return plane_orbit(vec2f(0.0), vec2f(x, y), vec2f(0.0), true, f.plane, pixel_size);
}
