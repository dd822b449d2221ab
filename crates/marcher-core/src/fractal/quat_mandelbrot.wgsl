// The WGSL twin of `quat_mandelbrot.rs`: z ← z² + q from z₀ = q, the slice's 4D point.

struct QuatMandelbrot {
    iterations: u32,
    bail2: f32,
    slice: Slice,
}

fn quat_mandelbrot_load(b: u32) -> QuatMandelbrot {
    let r = pf(b + QUAT_MANDELBROT_ESCAPE_RADIUS);
    return QuatMandelbrot(
        pu(b + QUAT_MANDELBROT_ITERATIONS),
        r * r,
        slice_new(pf(b + QUAT_MANDELBROT_SLICE_W), pv3(b + QUAT_MANDELBROT_SLICE_ROTATION_DEG)),
    );
}

// ½·|z|·ln|z|/|z′| with |z′| ← 2·|z|·|z′| + 1.
fn quat_mandelbrot_de(p: vec3f, f: QuatMandelbrot) -> f32 {
    let q = slice_point(f.slice, p);
    var z = q;
    var r2 = q_norm2(z);
    var dz = 1.0;
    for (var n = 0u; n < f.iterations; n++) {
        dz = fma(2.0 * sqrt(r2), dz, 1.0);
        z = q_square_add(z, q);
        let next = q_norm2(z);
        r2 = next;
        orbit_visit(z, true);
        let alive = next <= f.bail2;
        if !alive {
            break;
        }
    }
    return log_de(r2, dz);
}
