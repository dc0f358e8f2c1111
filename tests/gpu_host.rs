//! The engine inside a host's wgpu app: `examples/host_app.rs` run as a test (so CI runs it on
//! lavapipe and llvmpipe), the host's device callbacks left in place, and per-aircraft failures
//! that do not sink the batch.

#[path = "../examples/host_app.rs"]
mod host_app;

use ascent::gpu::{AircraftId, Engine, EngineOptions};
use ascent::{Config, History, Weights};
use host_app::{host_device, tracks, HostError};

fn require_gpu() -> bool {
    std::env::var("ASCENT_REQUIRE_GPU").is_ok_and(|v| v == "1")
}

/// The host's device, or `None` (the test is skipped, loudly) when there is none and
/// `ASCENT_REQUIRE_GPU=1` is not set.
fn device() -> Option<(wgpu::Device, wgpu::Queue)> {
    match host_device() {
        Ok(d) => Some(d),
        Err(e) if !require_gpu() => {
            eprintln!("SKIPPED: {e}; set ASCENT_REQUIRE_GPU=1 to fail instead");
            None
        }
        Err(e) => panic!("ASCENT_REQUIRE_GPU=1 but {e}"),
    }
}

#[test]
fn the_host_app_example_passes_its_checks() {
    match host_app::run(&host_app::example_weights()) {
        Ok(r) => {
            eprintln!("{r:?}");
            assert_eq!(r.aircraft, host_app::AIRCRAFT);
            assert!(r.worst_sum_error <= host_app::SUM_TOLERANCE);
            assert!(r.worst_vs_cpu_km <= host_app::POSITION_TOLERANCE_KM);
        }
        Err(HostError::NoGpu(e)) if !require_gpu() => {
            eprintln!("SKIPPED: {e}; set ASCENT_REQUIRE_GPU=1 to fail instead");
        }
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn the_engine_leaves_the_hosts_error_and_device_lost_handlers_in_place() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let Some((device, queue)) = device() else {
        return;
    };
    let uncaptured = Arc::new(AtomicBool::new(false));
    let flag = uncaptured.clone();
    device.on_uncaptured_error(Arc::new(move |_e: wgpu::Error| {
        flag.store(true, Ordering::SeqCst);
    }));
    let lost = Arc::new(AtomicBool::new(false));
    let flag = lost.clone();
    device.set_device_lost_callback(move |_, _| flag.store(true, Ordering::SeqCst));

    let w = Weights::random(&Config::small(), 3).unwrap();
    let mut engine =
        Engine::from_device(device.clone(), queue.clone(), &w, &EngineOptions::default()).unwrap();
    let p = engine.predict(&tracks(&w.config, 3, 1)).unwrap();
    assert_eq!(p.len(), 3);
    assert!(
        !uncaptured.load(Ordering::SeqCst),
        "the engine's work raised an error"
    );

    // An error outside any scope reaches the host's handler, not one the engine set.
    let _bad = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("invalid on purpose: MAP_READ with MAP_WRITE"),
        size: 16,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::MAP_WRITE,
        mapped_at_creation: false,
    });
    assert!(
        uncaptured.load(Ordering::SeqCst),
        "the host's error handler was replaced"
    );

    device.destroy();
    let _ = device.poll(wgpu::PollType::Poll);
    assert!(
        lost.load(Ordering::SeqCst),
        "the host's device-lost callback was replaced"
    );
    assert!(
        engine.device_lost().is_none(),
        "the loss is the host's to report"
    );
}

#[test]
fn a_bad_history_fails_alone_under_its_id_and_the_others_are_forecast() {
    let Some((device, queue)) = device() else {
        return;
    };
    let w = Weights::random(&Config::small(), 11).unwrap();
    let opts = EngineOptions {
        poison_outputs: true,
        ..EngineOptions::default()
    };
    let mut engine = Engine::from_device(device, queue, &w, &opts).unwrap();
    let good = tracks(&w.config, 6, 5);
    let mut nan = good[1].clone();
    nan.points[4][1] = f32::NAN;
    let short = History::new(good[2].points[1..].to_vec());
    let batch = vec![
        (AircraftId(0xA1), good[0].clone()),
        (AircraftId(0xB2), nan),
        (AircraftId(0xC3), good[3].clone()),
        (AircraftId(0xD4), short),
        (AircraftId(0xA1), good[4].clone()),
        (AircraftId(0xE5), good[5].clone()),
    ];
    let r = engine.predict_tracked(&batch).unwrap();
    assert_eq!(
        r.ids,
        [AircraftId(0xA1), AircraftId(0xC3), AircraftId(0xE5)]
    );
    let failed: Vec<(AircraftId, &str)> = r
        .failures
        .iter()
        .map(|f| (f.id, f.reason.as_str()))
        .collect();
    assert_eq!(failed.len(), 3, "{failed:?}");
    assert_eq!(failed[0].0, AircraftId(0xB2));
    assert!(
        failed[0].1.contains("point 4") && failed[0].1.contains("not finite"),
        "{failed:?}"
    );
    assert_eq!(failed[1].0, AircraftId(0xD4));
    assert!(failed[1].1.contains("points"), "{failed:?}");
    assert_eq!(failed[2].0, AircraftId(0xA1));
    assert!(failed[2].1.contains("more than once"), "{failed:?}");

    // The forecast aircraft get what a strict batch of just them gets, row by row.
    let strict = engine
        .predict(&[good[0].clone(), good[3].clone(), good[5].clone()])
        .unwrap();
    assert_eq!(r.predictions, strict);
    assert_eq!(r.row(AircraftId(0xC3)), Some(1));
    assert!(r
        .predictions
        .positions
        .iter()
        .flatten()
        .all(|v| v.is_finite()));

    // `predict` stays strict: the same bad history fails the whole batch, naming its index.
    let mut bad = good.clone();
    bad[2].points[0][0] = f32::INFINITY;
    let err = engine.predict(&bad).unwrap_err().to_string();
    assert!(err.contains('2'), "{err}");
}

#[test]
fn encode_leaves_results_at_the_documented_offsets() {
    let Some((device, queue)) = device() else {
        return;
    };
    let w = Weights::random(&Config::small(), 21).unwrap();
    let opts = EngineOptions {
        poison_outputs: true,
        ..EngineOptions::default()
    };
    let mut engine = Engine::from_device(device.clone(), queue.clone(), &w, &opts).unwrap();
    let h = tracks(&w.config, 9, 8);
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let out = engine.encode(&mut enc, &h).unwrap();
    let l = out.layout;
    assert_eq!(engine.stats().submissions, 0, "encode never submits");
    let align = device.limits().min_storage_buffer_offset_alignment as u64;
    assert_eq!(l.probabilities_offset % align, 0);
    assert!(l.probabilities_offset >= l.positions_bytes());
    assert!(out.buffer.usage().contains(
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_SRC
    ));
    engine.encode_readback(&mut enc, &out);
    queue.submit([enc.finish()]);
    let read = engine.read_output(&out);
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let got = pollster::block_on(read).unwrap();
    assert_eq!(got.len(), 9);
    close_to_the_reference(&w, &h, &got);
    // Point 3 of mode 1 of aircraft 4, at the byte offset the layout names.
    let (a, m, j) = (4, 1, 3);
    let at = (l.position_offset(a, m, j) / 4) as usize;
    assert_eq!(at / 3, (a * l.modes + m) * l.fut_len + j);
    assert_eq!(got.trajectory(a, m)[j], got.positions[at / 3]);
}

/// A device opened with storage bindings of at most `binding` bytes and buffers of at most
/// `buffer`, far below the adapter's, so that modest batches run in several parts and read back
/// through several buffers; `None` (skipped, loudly) without an adapter.
fn small_device(binding: u64, buffer: u64) -> Option<(wgpu::Device, wgpu::Queue)> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = match pollster::block_on(instance.request_adapter(&Default::default())) {
        Ok(a) => a,
        Err(e) if !require_gpu() => {
            eprintln!("SKIPPED: {e}; set ASCENT_REQUIRE_GPU=1 to fail instead");
            return None;
        }
        Err(e) => panic!("ASCENT_REQUIRE_GPU=1 but {e}"),
    };
    let limits = wgpu::Limits {
        max_storage_buffer_binding_size: binding,
        max_buffer_size: buffer,
        ..adapter.limits()
    };
    let d = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("small buffers"),
        required_limits: limits,
        required_features: adapter.features() & ascent::gpu::OPTIONAL_FEATURES,
        ..Default::default()
    }));
    Some(d.expect("a device with lower limits than the adapter's"))
}

/// The small config's weights and a device whose bindings just hold them and whose buffers hold
/// two such bindings.
fn small_engine(seed: u64) -> Option<(Weights, Engine, wgpu::Device, wgpu::Queue)> {
    let w = Weights::random(&Config::small(), seed).unwrap();
    let weights_bytes = ascent::gpu::packed::PackedWeights::new(&w).data.len() as u64 * 4;
    let binding = weights_bytes.next_power_of_two();
    let (device, queue) = small_device(binding, 2 * binding)?;
    let opts = EngineOptions {
        poison_outputs: true,
        ..EngineOptions::default()
    };
    let engine = Engine::from_device(device.clone(), queue.clone(), &w, &opts).unwrap();
    Some((w, engine, device, queue))
}

/// What the adapter's full limits give for `h` in one dispatch.
fn unsplit(w: &Weights, h: &[History]) -> ascent::Predictions {
    let (device, queue) = host_device().expect("the adapter opened once already");
    let mut e = Engine::from_device(device, queue, w, &EngineOptions::default()).unwrap();
    let p = e.predict(h).unwrap();
    assert_eq!(e.stats().parts, 1);
    p
}

fn close_to_the_reference(w: &Weights, h: &[History], got: &ascent::Predictions) {
    let want = ascent::cpu::forward(w, h).unwrap();
    assert_eq!(got.len(), h.len());
    for (a, b) in got
        .positions
        .iter()
        .flatten()
        .zip(want.positions.iter().flatten())
    {
        assert!((a - b).abs() <= 1e-4, "{a} vs {b}");
    }
    for (a, b) in got.probabilities.iter().zip(&want.probabilities) {
        assert!((a - b).abs() <= 1e-5, "{a} vs {b}");
    }
}

#[test]
fn small_device_limits_split_predict_into_parts_read_back_after_one_submission() {
    let Some((w, mut engine, device, _)) = small_engine(41) else {
        return;
    };
    let part = engine.max_batch_per_dispatch();
    let cap = engine.capacity().clone();
    eprintln!("{:?}: {part} aircraft per dispatch", cap.bounds);
    assert!(part < 2000, "the small limits bound the part: {part}");
    let b = 5 * part + 3;
    let h = tracks(&w.config, b, 4);
    let got = engine.predict(&h).unwrap();
    // Whole parts to a readback buffer of at most `max_buffer_size`.
    let per_buffer = cap.bounds.buffer_bytes / engine.output_layout(part).total_bytes();
    let buffers = 6u64.div_ceil(per_buffer) as u32;
    assert!(buffers > 1, "the results need several readback buffers");
    let st = engine.stats().clone();
    assert_eq!(
        (st.aircraft, st.parts, st.submissions, st.readbacks),
        (b, 6, 1, buffers),
        "{st:?}"
    );
    close_to_the_reference(&w, &h, &got);
    let want = unsplit(&w, &h);
    assert!(got == want, "split and unsplit results differ");

    // The same through `predict_async`, with a thread polling the device as a host's loop would.
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let poller = {
        let (done, device) = (done.clone(), device.clone());
        std::thread::spawn(move || {
            while !done.load(std::sync::atomic::Ordering::SeqCst) {
                let _ = device.poll(wgpu::PollType::Poll);
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        })
    };
    let from_async = pollster::block_on(engine.predict_async(&h));
    done.store(true, std::sync::atomic::Ordering::SeqCst);
    poller.join().unwrap();
    assert!(from_async.unwrap() == want, "predict_async differs");
    assert_eq!(
        (engine.stats().submissions, engine.stats().readbacks),
        (1, buffers)
    );
}

#[test]
fn encode_of_a_split_batch_leaves_the_whole_batch_in_the_documented_layout() {
    let Some((w, mut engine, device, queue)) = small_engine(43) else {
        return;
    };
    let part = engine.max_batch_per_dispatch();
    let b = part + 7;
    let h = tracks(&w.config, b, 6);
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let out = engine.encode(&mut enc, &h).unwrap();
    assert_eq!((engine.stats().parts, engine.stats().submissions), (2, 0));
    assert_eq!(out.layout, engine.output_layout(b));
    assert!(out.buffer.size() >= out.layout.total_bytes());
    engine.encode_readback(&mut enc, &out);
    queue.submit([enc.finish()]);
    let read = engine.read_output(&out);
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let got = pollster::block_on(read).unwrap();
    close_to_the_reference(&w, &h, &got);
    assert!(got == unsplit(&w, &h), "split and unsplit results differ");

    // Results beyond one buffer cannot be one view: an error with the numbers, not a panic.
    let many = tracks(&w.config, 6 * part, 7);
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
    let err = engine.encode(&mut enc, &many).unwrap_err().to_string();
    let max = engine.capacity().bounds.buffer_bytes;
    assert!(
        err.contains("max_buffer_size") && err.contains(&max.to_string()),
        "{err}"
    );
}
