// The WGSL twin of `spheres.rs`: p wrapped into its lattice cell, |q| − radius.

struct Spheres {
    cell: f32,
    half: f32,
    // min(radius, cell/2).
    radius: f32,
}

fn spheres_load(b: u32) -> Spheres {
    let cell = pf(b + SPHERES_CELL);
    return Spheres(cell, 0.5 * cell, min(pf(b + SPHERES_RADIUS), 0.5 * cell));
}

fn spheres_wrap(x: f32, f: Spheres) -> f32 {
    let y = x + f.half;
    return y - f.cell * floor(y / f.cell) - f.half;
}

fn spheres_de(p: vec3f, f: Spheres) -> f32 {
    let q = vec3f(spheres_wrap(p.x, f), spheres_wrap(p.y, f), spheres_wrap(p.z, f));
    orbit_visit(vec4f(q, 0.0), true);
    return sqrt(fma(q.x, q.x, fma(q.y, q.y, q.z * q.z))) - f.radius;
}
