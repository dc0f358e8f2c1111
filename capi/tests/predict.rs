//! `ascent_predict` on the example scene's histories gives what the library's native CPU
//! backend gives, bit for bit, on every backend the machine has without a GPU (the f64
//! reference within its documented distance).

use std::ptr::null_mut;

use ascent::data::{select_histories, SceneFile};
use ascent::{Backend, History, Predictor};
use ascent_capi::error::AscentStatus as S;
use ascent_capi::model::*;
use ascent_capi::predictor::*;

mod common;

/// The example scene's histories at its last frame, as `ascent predict` selects them.
fn histories() -> Vec<History> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/kbtp-sample.txt");
    let scene = SceneFile::read(path).unwrap();
    let w = ascent::weights::embedded().unwrap();
    let sel = select_histories(&scene, &w.config, None).unwrap();
    sel.aircraft.into_iter().map(|(_, h)| h).collect()
}

fn c_predict(backend: AscentBackend, hs: &[History]) -> (Vec<f32>, Vec<f32>) {
    let mut m = null_mut();
    assert_eq!(
        unsafe { ascent_model_embedded(c"h11-k5".as_ptr(), &mut m) },
        S::Ok
    );
    let mut p = null_mut();
    assert_eq!(
        unsafe { ascent_predictor_new(m, backend as u32, 0, &mut p) },
        S::Ok
    );
    // Freed before use: the predictor keeps its own weights.
    unsafe { ascent_model_free(m) };
    let flat: Vec<f32> = hs
        .iter()
        .flat_map(|h| h.points.iter().flatten().copied())
        .collect();
    let b = hs.len();
    let mut points = vec![f32::NAN; b * 5 * 12 * 3];
    let mut probs = vec![f32::NAN; b * 5];
    for _ in 0..2 {
        let s = unsafe {
            ascent_predict(
                p,
                flat.as_ptr(),
                flat.len(),
                b,
                points.as_mut_ptr(),
                points.len(),
                probs.as_mut_ptr(),
                probs.len(),
            )
        };
        assert_eq!(s, S::Ok);
    }
    unsafe { ascent_predictor_free(p) };
    (points, probs)
}

#[test]
fn the_example_scene_is_forecast_as_the_library_forecasts_it() {
    let hs = histories();
    assert_eq!(hs.len(), 3, "aircraft 5, 6 and 7 at frame 59");
    let w = ascent::weights::embedded().unwrap();
    let want = Predictor::new(&w, Backend::Cpu, &Default::default())
        .unwrap()
        .predict(&hs)
        .unwrap();
    let (points, probs) = c_predict(AscentBackend::Cpu, &hs);
    let flat: Vec<f32> = want.positions.iter().flatten().copied().collect();
    assert_eq!(points, flat);
    assert_eq!(probs, want.probabilities);
    for a in 0..3 {
        let sum: f32 = probs[a * 5..(a + 1) * 5].iter().sum();
        assert!((sum - 1.0).abs() < 1e-5, "{sum}");
    }
    // The f64 reference: the same forecasts to well within 1e-4 km (docs/MODEL.md's checks).
    let (rp, rq) = c_predict(AscentBackend::Reference, &hs);
    let worst = rp
        .iter()
        .zip(&points)
        .map(|(a, b)| (a - b).abs())
        .fold(0f32, f32::max);
    assert!(worst < 1e-4, "reference {worst} km from cpu");
    let worst = rq
        .iter()
        .zip(&probs)
        .map(|(a, b)| (a - b).abs())
        .fold(0f32, f32::max);
    assert!(worst < 1e-4, "reference probabilities {worst} from cpu");
}
