// The WGSL twin of `quat_julia.rs`: z ← z² + c from the slice's 4D point.

struct QuatJulia {
    c: vec4f,
    iterations: u32,
    bail2: f32,
    slice: Slice,
}

fn quat_julia_load(b: u32) -> QuatJulia {
    let r = pf(b + QUAT_JULIA_ESCAPE_RADIUS);
    return QuatJulia(
        pv4(b + QUAT_JULIA_C),
        pu(b + QUAT_JULIA_ITERATIONS),
        r * r,
        slice_new(pf(b + QUAT_JULIA_SLICE_W), pv3(b + QUAT_JULIA_SLICE_ROTATION_DEG)),
    );
}

// `escape_de::<2>` (D = 2; the cubic twin has its own): ½·|z|·ln|z|/|z′| with |z′|² kept.
fn quat_julia_escape_de(z0: vec4f, c: vec4f, iterations: u32, bail2: f32) -> f32 {
    var z = z0;
    var r2 = q_norm2(z);
    var dz2 = 1.0;
    for (var n = 0u; n < iterations; n++) {
        dz2 = (4.0 * r2) * dz2;
        z = q_square_add(z, c);
        let next = q_norm2(z);
        r2 = next;
        let alive = next <= bail2;
        orbit_visit(z, true);
        if !alive {
            break;
        }
    }
    return log_de_squared(r2, dz2);
}

fn quat_julia_de(p: vec3f, f: QuatJulia) -> f32 {
    return quat_julia_escape_de(slice_point(f.slice, p), f.c, f.iterations, f.bail2);
}
