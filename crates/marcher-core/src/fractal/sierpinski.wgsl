// The WGSL twin of `sierpinski.rs`: the KIFS map with its tetrahedral fold (`kifs.wgsl`).

struct Sierpinski {
    map: Kifs,
}

fn sierpinski_load(b: u32) -> Sierpinski {
    return Sierpinski(kifs_new(
        0u,
        pu(b + SIERPINSKI_ITERATIONS),
        pf(b + SIERPINSKI_SCALE),
        pv3(b + SIERPINSKI_SCALE_POINT),
        pf(b + SIERPINSKI_ESCAPE_RADIUS),
        pv3(b + SIERPINSKI_ROTATION_BEFORE_DEG),
        pv3(b + SIERPINSKI_ROTATION_AFTER_DEG),
    ));
}

fn sierpinski_de(p: vec3f, f: Sierpinski) -> f32 {
    return kifs_de(p, f.map);
}
