// The WGSL twin of `julia2d.rs`: z ← z² + c from z₀ with ∂z/∂z₀, coloured as `plane.rs` does, in f32.

struct Julia2d {
    c: vec2f,
    plane: Plane,
}

fn julia2d_load(b: u32) -> Julia2d {
    let palette = array<vec3f, 4>(
        pv3(b + JULIA2D_PALETTE_A),
        pv3(b + JULIA2D_PALETTE_B),
        pv3(b + JULIA2D_PALETTE_C),
        pv3(b + JULIA2D_PALETTE_D),
    );
    return Julia2d(
        pv2(b + JULIA2D_C),
        plane_new(pu(b + JULIA2D_ITERATIONS), pf(b + JULIA2D_ESCAPE_RADIUS), pu(b + JULIA2D_COLORING), palette),
    );
}

fn julia2d_plane(x: f32, y: f32, pixel_size: f32, f: Julia2d) -> vec4f {
    return plane_orbit(vec2f(x, y), f.c, vec2f(1.0, 0.0), false, f.plane, pixel_size);
}
