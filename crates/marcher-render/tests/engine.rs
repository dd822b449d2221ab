//! The engine's guarantees: determinism, the budget, cancellation, AOVs.

mod common;

use marcher_render::{Region, RenderError, RenderOptions};
use std::sync::atomic::AtomicBool;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

fn small_julia() -> marcher_core::Scene {
    let mut s = common::load("scenes/julia.toml");
    s.image.width = 64;
    s.image.height = 48;
    s
}

#[test]
fn one_and_two_threads_give_identical_films() {
    let s = small_julia();
    let a = common::render(&s, Some(1), true);
    let b = common::render(&s, Some(2), true);
    assert!(a == b, "films differ between thread counts");
    let pa = marcher_render::png_bytes(&a, s.output.transfer(), 8, Some("x")).unwrap();
    let pb = marcher_render::png_bytes(&b, s.output.transfer(), 8, Some("x")).unwrap();
    assert_eq!(pa, pb);
}

/// The effects too: occlusion by rays (directions hashed from the pixel), the glow
/// gathered per step, fog and tone mapping give the same film and bytes on any thread
/// count, and a region renders the whole image's pixels.
#[test]
fn the_effects_give_identical_films_on_any_thread_count_and_region() {
    for rel in [
        "scenes/kifs_menger_ao_rays.toml",
        "scenes/mandelbox_fog_glow.toml",
        "scenes/julia_glow.toml",
        "scenes/julia_dof.toml",
        "scenes/spheres_mirror.toml",
        "scenes/julia_path.toml",
        "scenes/julia_env_path.toml",
    ] {
        let mut s = common::load(rel);
        s.image.width = 48;
        s.image.height = 36;
        s.render.samples = s.render.samples.min(3);
        let a = common::render(&s, Some(1), true);
        let b = common::render(&s, Some(2), true);
        assert!(a == b, "{rel}: films differ between thread counts");
        let pa = marcher_render::png_bytes(&a, s.output.transfer(), 8, None).unwrap();
        let pb = marcher_render::png_bytes(&b, s.output.transfer(), 8, None).unwrap();
        assert_eq!(pa, pb, "{rel}");
        let region = marcher_render::render(
            &s,
            &RenderOptions {
                region: Some(marcher_render::Region {
                    x: 7,
                    y: 5,
                    width: 20,
                    height: 13,
                }),
                ..Default::default()
            },
        )
        .unwrap();
        for y in 0..13 {
            for x in 0..20 {
                let whole = a.color[((y + 5) * 48 + x + 7) as usize];
                assert_eq!(
                    region.color[(y * 20 + x) as usize],
                    whole,
                    "{rel} at ({x}, {y})"
                );
            }
        }
    }
}

#[test]
fn images_beyond_the_pixel_budget_are_refused_before_allocating() {
    let mut s = small_julia();
    s.image.width = 65_535;
    s.image.height = 65_535;
    let e = marcher_render::render(&s, &RenderOptions::default()).unwrap_err();
    assert!(matches!(e, RenderError::TooLarge { .. }));
    assert!(e.to_string().contains("GiB"), "{e}");
}

#[test]
fn a_cancelled_render_returns_cancelled() {
    let s = small_julia();
    let cancel = AtomicBool::new(true);
    let e = marcher_render::render(
        &s,
        &RenderOptions {
            cancel: Some(&cancel),
            ..Default::default()
        },
    );
    assert!(matches!(e, Err(RenderError::Cancelled)));
}

#[test]
fn progress_counts_every_row() {
    let s = small_julia();
    let (calls, most) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let progress = |done: usize, total: usize| {
        assert_eq!(total, 48);
        assert!(done <= total);
        calls.fetch_add(1, Ordering::Relaxed);
        most.fetch_max(done, Ordering::Relaxed);
    };
    marcher_render::render(
        &s,
        &RenderOptions {
            progress: Some(&progress),
            ..Default::default()
        },
    )
    .unwrap();
    // Rows complete a band at a time (at most 8 rows: 4 today), and every row is counted
    // once.
    assert_eq!(most.into_inner(), 48);
    assert!(calls.into_inner() >= 48 / 8);
}

/// Its chunks are compressed in parallel but written in order: the same film gives the same
/// bytes every time (they once came out in the order they finished).
#[test]
fn the_same_film_gives_the_same_exr_bytes() {
    let mut s = small_julia();
    s.image.width = 320;
    s.image.height = 240;
    let film = common::render(&s, None, true);
    let dir = std::env::temp_dir().join(format!("marcher-exr-same-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("aovs.exr");
    let pool = marcher_render::pool_of(2).unwrap();
    let mut first = None;
    for _ in 0..6 {
        pool.install(|| marcher_render::write_exr(&path, &film))
            .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        match &first {
            None => first = Some(bytes),
            Some(f) => assert!(*f == bytes, "two writes of one film differ"),
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_exr_holds_colour_depth_normal_and_steps() {
    let s = small_julia();
    let film = common::render(&s, None, true);
    let dir = std::env::temp_dir().join(format!("marcher-exr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("aovs.exr");
    marcher_render::write_exr(&path, &film).unwrap();
    let image = exr::prelude::read_all_flat_layers_from_file(&path).unwrap();
    let names: Vec<String> = image.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for want in ["R", "G", "B", "Z", "N.X", "N.Y", "N.Z", "steps"] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} missing from {names:?}"
        );
    }
    let z = image.layer_data[0]
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "Z")
        .unwrap();
    let depths: Vec<f32> = (0..64 * 48)
        .map(|i| z.sample_data.value_by_flat_index(i).to_f32())
        .collect();
    assert!(depths.iter().any(|d| d.is_infinite()) && depths.iter().any(|d| d.is_finite()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sixteen_bit_and_linear_encodings_write_what_they_say() {
    let s = small_julia();
    let film = common::render(&s, None, false);
    let decode = |bytes: Vec<u8>| {
        let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        let info = r.next_frame(&mut buf).unwrap();
        (info.bit_depth, buf)
    };
    use marcher_core::scene::Encoding;
    let (depth16, px16) =
        decode(marcher_render::png_bytes(&film, Encoding::Srgb.into(), 16, None).unwrap());
    let (depth8, px8) =
        decode(marcher_render::png_bytes(&film, Encoding::Srgb.into(), 8, None).unwrap());
    assert_eq!(
        (depth16, depth8),
        (png::BitDepth::Sixteen, png::BitDepth::Eight)
    );
    // The high byte of each 16-bit sample is within one level of the 8-bit sample.
    for (i, &v8) in px8.iter().enumerate() {
        let v16 = u16::from_be_bytes([px16[2 * i], px16[2 * i + 1]]);
        assert!(
            ((v16 as f32 / 257.0) - v8 as f32).abs() <= 1.0,
            "sample {i}"
        );
    }
    // Linear output writes the linear value; sRGB lifts dark values.
    let (_, lin) =
        decode(marcher_render::png_bytes(&film, Encoding::Linear.into(), 8, None).unwrap());
    let v = film.color[0][0];
    assert_eq!(lin[0], (v * 255.0).round() as u8);
    assert_eq!(
        px8[0],
        (marcher_render::linear_to_srgb(v) * 255.0).round() as u8
    );
    assert!(px8[0] > lin[0]);
}

#[test]
fn encode_u8_gives_the_bytes_of_the_8_bit_png() {
    use marcher_core::scene::Encoding;
    let film = common::render(&small_julia(), None, false);
    for enc in [Encoding::Srgb, Encoding::Linear] {
        let bytes = marcher_render::png_bytes(&film, enc.into(), 8, None).unwrap();
        let mut r = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        r.next_frame(&mut buf).unwrap();
        let ours: Vec<u8> = film
            .color
            .iter()
            .flatten()
            .map(|&v| marcher_render::encode_u8(v, enc))
            .collect();
        assert_eq!(ours, buf, "{enc:?}");
    }
    assert_eq!(marcher_render::encode_u8(f32::NAN, Encoding::Srgb), 0);
    assert_eq!(marcher_render::encode_u8(7.0, Encoding::Linear), 255);
}

#[test]
fn every_packet_width_renders_the_scalar_image_to_the_bit() {
    use marcher_core::scene::Precision;
    use marcher_render::LaneWidth;
    let scenes = [
        "scenes/julia.toml",
        "scenes/traps/texture.toml",
        "scenes/mix.toml",
        "scenes/julia_cut.toml",
        "scenes/kifs_menger.toml",
        "scenes/spheres.toml",
        "scenes/sphere.toml",
        "scenes/peers/sierpinski.toml",
        "scenes/plane/julia.toml",
        // Occlusion of both kinds, fog, glow, exposure and tone mapping.
        "scenes/mandelbox_fog_glow.toml",
        "scenes/kifs_menger_ao_rays.toml",
        "scenes/julia_glow.toml",
        "scenes/julia_dof.toml",
        "scenes/spheres_mirror.toml",
        "scenes/mandelbox_ao.toml",
        // The path tracer: lights, glossy bounces, the environment map's samples.
        "scenes/julia_path.toml",
        "scenes/julia_env_path.toml",
    ];
    // The same in double precision (f64 packets), the deep zoom and the clipped, trapped and
    // combined scenes among them.
    let f64_scenes = [
        "scenes/deep_zoom.toml",
        "scenes/julia.toml",
        "scenes/traps/texture.toml",
        "scenes/mix.toml",
        "scenes/julia_cut.toml",
        "scenes/peers/sierpinski.toml",
        "scenes/kifs_tetrahedron.toml",
        "scenes/kifs_menger_ao_rays.toml",
        "scenes/mandelbox_fog_glow.toml",
        "scenes/julia_dof.toml",
        "scenes/spheres_mirror.toml",
        "scenes/mandelbox_ao.toml",
        "scenes/julia_env_path.toml",
    ];
    let all = scenes.iter().map(|&r| (r, Precision::F32));
    for (rel, precision) in all.chain(f64_scenes.iter().map(|&r| (r, Precision::F64))) {
        let mut s = common::load(rel);
        s.image.width = 37; // not a multiple of any packet width
        s.image.height = 21;
        s.image.samples = 2;
        s.render.samples = s.render.samples.min(2);
        s.march.precision = precision;
        let render = |lanes| render_with_aovs(&s, lanes);
        let scalar = render(LaneWidth::Scalar);
        for lanes in [
            LaneWidth::X4,
            LaneWidth::X8,
            LaneWidth::X16,
            LaneWidth::Auto,
        ] {
            assert!(
                render(lanes) == scalar,
                "{rel} in {precision:?}: {lanes:?} differs from the scalar path"
            );
        }
    }
    // Marching without a DE, in packets too.
    let mut s = small_julia();
    s.image.width = 19;
    s.image.height = 9;
    s.march.method = marcher_core::scene::MarchMethod::Brute;
    let render = |lanes| {
        marcher_render::render(
            &s,
            &RenderOptions {
                lanes,
                ..Default::default()
            },
        )
        .unwrap()
    };
    assert!(
        render(LaneWidth::X16) == render(LaneWidth::Scalar),
        "brute marching differs in packets"
    );
    // A specular exponent that is not whole: Phong per lane instead of over the lanes.
    let mut s = small_julia();
    s.image.width = 19;
    s.image.height = 9;
    s.material.exponent = 12.5;
    let scalar = render_with_aovs(&s, LaneWidth::Scalar);
    for lanes in [LaneWidth::X4, LaneWidth::X8, LaneWidth::X16] {
        assert!(
            render_with_aovs(&s, lanes) == scalar,
            "{lanes:?} differs with a fractional exponent"
        );
    }
}

/// `s` rendered at packet width `lanes`, with its AOVs.
fn render_with_aovs(
    s: &marcher_core::Scene,
    lanes: marcher_render::LaneWidth,
) -> marcher_render::Film {
    marcher_render::render(
        s,
        &RenderOptions {
            aovs: true,
            lanes,
            ..Default::default()
        },
    )
    .unwrap()
}

/// Tiles rendered as regions and put together give the whole image bit for bit, AOVs
/// included, for marching with and without a DE.
#[test]
fn regions_assemble_to_the_whole_image() {
    let mut brute = small_julia();
    brute.march.method = marcher_core::scene::MarchMethod::Brute;
    for mut s in [small_julia(), brute] {
        s.image.width = 45;
        s.image.height = 23;
        s.image.samples = 2;
        let opts = |region| RenderOptions {
            aovs: true,
            region,
            ..Default::default()
        };
        let whole = marcher_render::render(&s, &opts(None)).unwrap();
        let whole_aovs = whole.aovs.as_ref().unwrap();
        let tile = 16;
        for ty in (0..s.image.height).step_by(tile) {
            for tx in (0..s.image.width).step_by(tile) {
                let region = Region {
                    x: tx,
                    y: ty,
                    width: (s.image.width - tx).min(tile as u32),
                    height: (s.image.height - ty).min(tile as u32),
                };
                let part = marcher_render::render(&s, &opts(Some(region))).unwrap();
                assert_eq!((part.width, part.height), (region.width, region.height));
                let a = part.aovs.as_ref().unwrap();
                for y in 0..region.height {
                    for x in 0..region.width {
                        let i = (y * region.width + x) as usize;
                        let j = ((ty + y) * s.image.width + tx + x) as usize;
                        assert_eq!(
                            part.color[i], whole.color[j],
                            "colour at ({tx}+{x}, {ty}+{y})"
                        );
                        assert_eq!(a.depth[i].to_bits(), whole_aovs.depth[j].to_bits());
                        assert_eq!(a.normal[i], whole_aovs.normal[j]);
                        assert_eq!(a.steps[i], whole_aovs.steps[j]);
                    }
                }
            }
        }
    }
}

#[test]
fn regions_outside_the_image_are_refused() {
    let s = small_julia();
    let (w, h) = (s.image.width, s.image.height);
    for region in [
        Region {
            x: 0,
            y: 0,
            width: 0,
            height: 1,
        },
        Region {
            x: w - 1,
            y: 0,
            width: 2,
            height: 1,
        },
        Region {
            x: 0,
            y: h,
            width: 1,
            height: 1,
        },
        Region {
            x: u32::MAX,
            y: 0,
            width: 2,
            height: 1,
        },
    ] {
        let err = marcher_render::render(
            &s,
            &RenderOptions {
                region: Some(region),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(
            matches!(err, RenderError::BadRegion { .. }),
            "{region:?}: {err}"
        );
    }
}

/// Writing the PNG while rendering gives the bytes of rendering, then writing, for any
/// thread count, at 8 and 16 bits, and hands back the same film.
#[test]
fn the_png_written_while_rendering_is_the_png_written_after() {
    let s = small_julia();
    let dir = std::env::temp_dir().join(format!("marcher-stream-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (threads, bits) in [(Some(1), 8), (Some(2), 8), (None, 16)] {
        let opts = RenderOptions {
            threads,
            aovs: true,
            ..Default::default()
        };
        let path = dir.join(format!("stream-{bits}.png"));
        let write = |opts: &RenderOptions| {
            marcher_render::write_png_while_rendering(
                &path,
                &s,
                opts,
                s.output.transfer(),
                bits,
                Some("x = 1"),
            )
            .unwrap()
        };
        let streamed = write(&opts);
        // The render is timed inside the file's fill, which ends with the PNG stream.
        let t = &streamed.write;
        assert!(
            streamed.render > Duration::ZERO && streamed.render <= t.fill,
            "{streamed:?}"
        );
        let film = streamed.film;
        let after = common::render(&s, threads, true);
        assert!(film.as_ref() == Some(&after), "the films differ");
        let want = marcher_render::png_bytes(&after, s.output.transfer(), bits, Some("x = 1"));
        let want = want.unwrap();
        assert_eq!(
            std::fs::read(&path).unwrap(),
            want,
            "{threads:?} threads, {bits} bits"
        );
        // Without AOVs no film is kept (bands of their own): the same bytes.
        let opts = RenderOptions {
            aovs: false,
            ..opts
        };
        let film = write(&opts).film;
        assert!(film.is_none(), "a film was kept without AOVs");
        assert_eq!(
            std::fs::read(&path).unwrap(),
            want,
            "{threads:?} threads, {bits} bits, no film"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The row sink runs on the render's own workers (no thread beside them), every row once,
/// in order.
#[test]
fn the_row_sink_runs_on_the_workers_in_order() {
    let s = small_julia();
    for threads in [1, 2] {
        let opts = RenderOptions {
            threads: Some(threads),
            ..Default::default()
        };
        let whole = marcher_render::render(&s, &opts).unwrap();
        let mut rows = Vec::new();
        let mut off_pool = 0;
        marcher_render::render_streaming(&s, &opts, &mut |row| {
            off_pool += rayon::current_thread_index().is_none() as usize;
            rows.extend_from_slice(row);
            Ok(())
        })
        .unwrap();
        assert_eq!(off_pool, 0, "{threads} threads: rows written off the pool");
        assert!(rows == whole.color, "{threads} threads: rows out of order");
    }
}

/// A row sink that fails stops the render and its error comes back; a cancelled or failed
/// streaming write leaves no file (and no temporary one) behind.
#[test]
fn a_failing_row_sink_or_a_cancel_stops_the_render_and_writes_nothing() {
    let mut s = small_julia();
    s.image.height = 480;
    let rows = AtomicUsize::new(0);
    let e = marcher_render::render_streaming(&s, &RenderOptions::default(), &mut |_| {
        if rows.fetch_add(1, Ordering::Relaxed) == 10 {
            Err(std::io::Error::other("disk full"))
        } else {
            Ok(())
        }
    })
    .unwrap_err();
    assert!(
        matches!(&e, marcher_render::StreamError::Rows(io) if io.to_string() == "disk full"),
        "{e}"
    );
    assert_eq!(
        rows.into_inner(),
        11,
        "rows after the failure reached the sink"
    );

    let dir = std::env::temp_dir().join(format!("marcher-stream-cancel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cancel = AtomicBool::new(true);
    let opts = RenderOptions {
        cancel: Some(&cancel),
        ..Default::default()
    };
    let path = dir.join("cancelled.png");
    let e =
        marcher_render::write_png_while_rendering(&path, &s, &opts, s.output.transfer(), 8, None)
            .unwrap_err();
    assert!(
        matches!(
            e,
            marcher_render::StreamError::Render(RenderError::Cancelled)
        ),
        "{e}"
    );
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "something was left in {dir:?}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn motion_blur_is_the_mean_of_its_instants_in_order() {
    let a = small_julia();
    let mut b = a.clone();
    b.camera.eye[0] += 0.4;
    let opts = RenderOptions {
        aovs: true,
        ..Default::default()
    };
    let fa = marcher_render::render(&a, &opts).unwrap();
    let fb = marcher_render::render(&b, &opts).unwrap();
    let blurred = marcher_render::render_blurred(&[a.clone(), b.clone()], &opts).unwrap();
    let mut moved = 0;
    for ((m, x), y) in blurred.color.iter().zip(&fa.color).zip(&fb.color) {
        for k in 0..3 {
            assert_eq!(m[k], (x[k] + y[k]) / 2.0);
        }
        moved += usize::from(x != y);
    }
    assert!(
        moved > 100,
        "the instants differ ({moved} pixels), so the test can fail"
    );
    // The AOVs are the middle instant's (the second of two), and one instant is the plain render.
    assert_eq!(blurred.aovs.unwrap().depth, fb.aovs.unwrap().depth);
    let one = marcher_render::render_blurred(std::slice::from_ref(&a), &opts).unwrap();
    assert_eq!(one.color, fa.color);
}
