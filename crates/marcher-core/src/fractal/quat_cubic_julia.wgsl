// The WGSL twin of `quat_cubic_julia.rs`: z ← z³ + c from the slice's 4D point.

struct QuatCubicJulia {
    c: vec4f,
    iterations: u32,
    bail2: f32,
    slice: Slice,
}

fn quat_cubic_julia_load(b: u32) -> QuatCubicJulia {
    let r = pf(b + QUAT_CUBIC_JULIA_ESCAPE_RADIUS);
    return QuatCubicJulia(
        pv4(b + QUAT_CUBIC_JULIA_C),
        pu(b + QUAT_CUBIC_JULIA_ITERATIONS),
        r * r,
        slice_new(pf(b + QUAT_CUBIC_JULIA_SLICE_W), pv3(b + QUAT_CUBIC_JULIA_SLICE_ROTATION_DEG)),
    );
}

// `quat_julia::escape_de::<3>`: ½·|z|·ln|z|/|z′| with |z′|² ← 9·|z|⁴·|z′|², z³ = z²·z.
fn quat_cubic_julia_escape_de(z0: vec4f, c: vec4f, iterations: u32, bail2: f32) -> f32 {
    var z = z0;
    var r2 = q_norm2(z);
    var dz2 = 1.0;
    for (var n = 0u; n < iterations; n++) {
        dz2 = (9.0 * (r2 * r2)) * dz2;
        z = q_mul(q_square(z), z) + c;
        let next = q_norm2(z);
        r2 = next;
        orbit_visit(z, true);
        let alive = next <= bail2;
        if !alive {
            break;
        }
    }
    return log_de_squared(r2, dz2);
}

fn quat_cubic_julia_de(p: vec3f, f: QuatCubicJulia) -> f32 {
    return quat_cubic_julia_escape_de(slice_point(f.slice, p), f.c, f.iterations, f.bail2);
}
