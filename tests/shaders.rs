//! Without a GPU: every shader module parses and validates through naga, the Rust mirrors of the
//! WGSL structs have the same layout, and the plan fits the budgets it was built for.

use ascent::gpu::packed::PackedWeights;
use ascent::gpu::params::{Params, Stage};
use ascent::gpu::plan::Plan;
use ascent::gpu::shaders::{Module, Shader};
use ascent::{Config, Weights};

fn parse(module: Module) -> naga::Module {
    let src = module.source();
    let m = naga::front::wgsl::parse_str(&src)
        .unwrap_or_else(|e| panic!("{module:?} does not parse:\n{}", e.emit_to_string(&src)));
    let mut v = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    );
    v.validate(&m)
        .unwrap_or_else(|e| panic!("{module:?} does not validate:\n{}", e.emit_to_string(&src)));
    m
}

#[test]
fn both_modules_validate_and_have_their_entry_points() {
    let fused = parse(Module::Fused);
    let names: Vec<&str> = fused.entry_points.iter().map(|e| e.name.as_str()).collect();
    assert_eq!(names, ["forward", "run_plan"]);
    let staged = parse(Module::Staged);
    assert_eq!(staged.entry_points[0].name, "forward_stage");
}

#[test]
fn every_shader_file_is_in_a_module() {
    let all = [Module::Fused.files(), Module::Staged.files()].concat();
    for entry in std::fs::read_dir("shaders").unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        assert!(
            all.iter().any(|s: &Shader| s.file() == name),
            "shaders/{name} is not used by any module"
        );
    }
}

fn struct_layout(m: &naga::Module, name: &str) -> (u32, Vec<(String, u32)>) {
    let ty = m
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"))
        .1;
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => (
            *span,
            members
                .iter()
                .map(|mb| (mb.name.clone().unwrap_or_default(), mb.offset))
                .collect(),
        ),
        _ => panic!("{name} is not a struct"),
    }
}

#[test]
fn params_and_stage_layouts_match_the_rust_mirrors() {
    let m = parse(Module::Fused);
    let (size, members) = struct_layout(&m, "Params");
    assert_eq!(size as usize, std::mem::size_of::<Params>());
    let rust: Vec<(&str, usize)> = vec![
        ("batch", std::mem::offset_of!(Params, batch)),
        ("tile", std::mem::offset_of!(Params, tile)),
        ("n_wg", std::mem::offset_of!(Params, n_wg)),
        ("wg_per_row", std::mem::offset_of!(Params, wg_per_row)),
        ("hist_len", std::mem::offset_of!(Params, hist_len)),
        ("modes", std::mem::offset_of!(Params, modes)),
        ("fut_len", std::mem::offset_of!(Params, fut_len)),
        ("act_words", std::mem::offset_of!(Params, act_words)),
        ("prob_off", std::mem::offset_of!(Params, prob_off)),
        ("taps", std::mem::offset_of!(Params, taps)),
        ("tap_words", std::mem::offset_of!(Params, tap_words)),
        ("n_stages", std::mem::offset_of!(Params, n_stages)),
        ("speed_scale", std::mem::offset_of!(Params, speed_scale)),
        ("fut_dt", std::mem::offset_of!(Params, fut_dt)),
        ("stage", std::mem::offset_of!(Params, stage)),
        ("_pad", std::mem::offset_of!(Params, _pad)),
    ];
    let wgsl: Vec<(&str, usize)> = members
        .iter()
        .map(|(n, o)| (n.as_str(), *o as usize))
        .collect();
    assert_eq!(wgsl, rust);
    let (size, members) = struct_layout(&m, "Stage");
    assert_eq!(size as usize, std::mem::size_of::<Stage>());
    assert_eq!(
        members.last().unwrap(),
        &("a".to_string(), std::mem::offset_of!(Stage, a) as u32)
    );
}

#[test]
fn plans_fit_their_budget_and_fall_back_when_they_cannot() {
    let cfg = Config::default();
    let packed = PackedWeights::new(&Weights::random(&cfg, 1).unwrap());
    let p16 = Plan::build(&cfg, &packed, 1, 4096).expect("default config fits 16 KiB");
    assert!(p16.act_words <= 4096);
    assert_eq!(p16.heads_per_group, 1);
    let p32 = Plan::build(&cfg, &packed, 1, 8192).unwrap();
    assert!(p32.heads_per_group > 1 && p32.ffn_chunk == cfg.ffn_dim);
    // T = 40 or K = 20 do not fit 16 KiB.
    for c in [
        Config {
            hist_len: 40,
            ..cfg.clone()
        },
        Config {
            modes: 20,
            ..cfg.clone()
        },
    ] {
        let pk = PackedWeights::new(&Weights::random(&c, 1).unwrap());
        assert!(Plan::build(&c, &pk, 1, 4096).is_none());
        assert!(Plan::build(&c, &pk, 1, usize::MAX / 4).is_some());
    }
    // Every tap of the plan stays inside activation memory.
    for s in &p16.stages {
        assert!((s.tap_src + s.tap_len) as usize <= p16.act_words);
    }
}

#[test]
fn the_fused_path_binds_fewer_storage_buffers_than_the_staged_path() {
    use ascent::gpu::pipeline::storage_buffers;
    assert_eq!(storage_buffers(Module::Fused), 4);
    assert_eq!(storage_buffers(Module::Staged), 5);
}

#[test]
fn the_planner_refuses_row_widths_the_vec4_kernels_would_misread() {
    use ascent::gpu::path::{select, PathChoice};
    // The FFN hidden rows are activation rows read 4 words at a time: with ffn_dim 30 every row
    // after the first would start off a multiple of 4.
    let cfg = Config {
        ffn_dim: 30,
        ..Config::small()
    };
    let packed = PackedWeights::new(&Weights::random(&cfg, 1).unwrap());
    for choice in [PathChoice::Auto, PathChoice::Staged] {
        let err = select(&cfg, &packed, choice, None, 8192)
            .err()
            .unwrap_or_else(|| panic!("{choice:?}: ffn_dim 30 was planned"))
            .to_string();
        assert!(
            err.contains("ffn_dim") && err.contains("multiple of 4") && err.contains("30"),
            "{err}"
        );
    }
    let ok = Config {
        ffn_dim: 36,
        ..Config::small()
    };
    let packed = PackedWeights::new(&Weights::random(&ok, 1).unwrap());
    let (_, plan) = select(&ok, &packed, PathChoice::Auto, None, 8192).unwrap();
    assert_eq!(plan.ffn_chunk % 4, 0);
}
