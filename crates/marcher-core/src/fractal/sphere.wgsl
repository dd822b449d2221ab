// The WGSL twin of `sphere.rs`: |p| − radius.

struct Sphere {
    radius: f32,
}

fn sphere_load(b: u32) -> Sphere {
    return Sphere(pf(b + SPHERE_RADIUS));
}

fn sphere_de(p: vec3f, f: Sphere) -> f32 {
    orbit_visit(vec4f(p, 0.0), true);
    return length(p) - f.radius;
}
