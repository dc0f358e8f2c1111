//! Without a GPU: every shader module parses and validates through naga, the Rust mirrors of the
//! WGSL structs have the same layout, and the plan fits the budgets it was built for.

use ascent::gpu::kernels::{Kernels, GPU_MAX_TILE};
use ascent::gpu::packed::{PackedWeights, WeightFormat};
use ascent::gpu::params::Params;
use ascent::gpu::plan::Plan;
use ascent::gpu::shaders::{Module, Shader};
use ascent::gpu::stage::{
    AttentionArgs, FieldType, IntegrateArgs, LayerNormArgs, LinearArgs, MaxPoolArgs, ModesArgs,
    NormalizeArgs, OpArgs, SoftmaxArgs, Stage, ARG_WORDS,
};
use ascent::gpu::variant::{Compiler, Reductions, Variant};
use ascent::{Config, Weights};

const FAMILIES: [Kernels; 2] = [Kernels::Cpu, Kernels::Gpu];

fn parse(module: Module, kernels: Kernels) -> naga::Module {
    parse_with(module, Variant::family(kernels))
}

fn parse_with(module: Module, variant: Variant) -> naga::Module {
    let src = module.source(variant, Compiler::Naga);
    let m = naga::front::wgsl::parse_str(&src).unwrap_or_else(|e| {
        panic!(
            "{module:?} ({}) does not parse:\n{}",
            variant.label(),
            e.emit_to_string(&src)
        )
    });
    // The default modules need no capability; the f16 one needs unpack2x16float's (the engine
    // checks the adapter's SHADER_F16_IN_F32 flag before it builds it), the subgroup ones the
    // subgroup capability (the engine checks the device's `subgroups` feature).
    let mut caps = naga::valid::Capabilities::empty();
    if variant.weights == WeightFormat::F16 {
        caps |= naga::valid::Capabilities::SHADER_FLOAT16_IN_FLOAT32;
    }
    if variant.reductions == Reductions::Subgroup {
        caps |= naga::valid::Capabilities::SUBGROUP;
    }
    let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), caps);
    // What wgpu allows with Features::SUBGROUP on Vulkan: compute stages, all operations.
    v.subgroup_stages(naga::valid::ShaderStages::COMPUTE);
    v.subgroup_operations(naga::valid::SubgroupOperationSet::all());
    v.validate(&m).unwrap_or_else(|e| {
        panic!(
            "{module:?} ({}) does not validate:\n{}",
            variant.label(),
            e.emit_to_string(&src)
        )
    });
    m
}

#[test]
fn both_modules_validate_and_have_their_entry_points_in_both_families() {
    for v in Variant::ALL {
        let fused = parse_with(Module::Fused, v);
        let names: Vec<&str> = fused.entry_points.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["forward", "run_plan"]);
        let staged = parse_with(Module::Staged, v);
        assert_eq!(staged.entry_points[0].name, "forward_stage");
    }
    // The default modules need no capability at all: the f16 built-in is only in the f16
    // modules, the subgroup built-ins only in the subgroup ones.
    for k in FAMILIES {
        for m in [Module::Fused, Module::Staged] {
            let src = m.source(Variant::family(k), Compiler::Naga);
            assert!(
                !src.contains("unpack2x16float(")
                    && !src.contains("subgroupAdd(")
                    && !src.contains("@builtin(subgroup")
            );
        }
    }
    // The families differ in their linear core only, the reductions in the lanes and
    // LayerNorm's sums only.
    let files = |k, f, r| Module::Fused.files(Variant::new(k, f, r));
    let (cpu, gpu) = (
        files(Kernels::Cpu, WeightFormat::F32, Reductions::Workgroup),
        files(Kernels::Gpu, WeightFormat::F32, Reductions::Workgroup),
    );
    assert!(cpu.contains(&Shader::LinearCpu) && !cpu.contains(&Shader::LinearGpu));
    assert!(gpu.contains(&Shader::LinearGpu) && !gpu.contains(&Shader::LinearCpu));
    let f16 = files(Kernels::Gpu, WeightFormat::F16, Reductions::Workgroup);
    assert!(f16.contains(&Shader::LinearGpuF16) && !f16.contains(&Shader::LinearGpuF32));
    let sub = files(Kernels::Gpu, WeightFormat::F32, Reductions::Subgroup);
    let differ: Vec<Shader> = sub.iter().filter(|s| !gpu.contains(s)).copied().collect();
    assert_eq!(differ, [Shader::LanesSubgroup, Shader::LayerNormSubgroup]);
}

#[test]
fn only_the_browser_text_of_a_subgroup_module_enables_subgroups() {
    // Tint requires the directive, naga 30 rejects it: the text differs in that line only.
    for v in Variant::ALL {
        for m in [Module::Fused, Module::Staged] {
            let (naga, browser) = (m.source(v, Compiler::Naga), m.source(v, Compiler::Browser));
            match v.reductions {
                Reductions::Workgroup => assert_eq!(naga, browser),
                Reductions::Subgroup => {
                    assert_eq!(browser, format!("enable subgroups;\n{naga}"));
                    assert!(naga::front::wgsl::parse_str(&browser).is_err());
                }
            }
        }
    }
}

#[test]
fn every_shader_file_is_in_a_module() {
    let all: Vec<Shader> = Variant::ALL
        .iter()
        .flat_map(|&v| [Module::Fused.files(v), Module::Staged.files(v)].concat())
        .collect();
    for entry in std::fs::read_dir("shaders").unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        assert!(
            all.iter().any(|s: &Shader| s.file() == name),
            "shaders/{name} is not used by any module"
        );
    }
}

/// A WGSL struct as naga lays it out: size, alignment, and each member's name, offset and type.
struct Layout {
    size: u32,
    align: u32,
    members: Vec<(String, u32, naga::TypeInner)>,
}

fn struct_layout(m: &naga::Module, name: &str) -> Layout {
    let (handle, ty) = m
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name} in the WGSL"));
    let mut layouter = naga::proc::Layouter::default();
    layouter
        .update(m.to_ctx())
        .expect("naga lays out the types");
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => Layout {
            size: *span,
            align: layouter[handle].alignment * 1,
            members: members
                .iter()
                .map(|mb| {
                    let inner = m.types[mb.ty].inner.clone();
                    (mb.name.clone().unwrap_or_default(), mb.offset, inner)
                })
                .collect(),
        },
        _ => panic!("{name} is not a struct"),
    }
}

/// The WGSL struct `A::NAME` has `A`'s size, alignment, field names, offsets and types, and its
/// unpacking function `A::UNPACK` reads argument word `i` into field `i`.
fn check_args<A: OpArgs>(m: &naga::Module, src: &str) {
    let name = A::NAME;
    let l = struct_layout(m, name);
    assert_eq!(l.size as usize, std::mem::size_of::<A>(), "{name}: size");
    assert_eq!(
        l.align as usize,
        std::mem::align_of::<A>(),
        "{name}: alignment"
    );
    assert!(
        l.size as usize <= ARG_WORDS * 4,
        "{name} does not fit a plan entry"
    );
    let wgsl: Vec<(&str, usize, FieldType)> = l
        .members
        .iter()
        .map(|(n, o, ty)| {
            let t = match ty {
                naga::TypeInner::Scalar(naga::Scalar::U32) => FieldType::U32,
                naga::TypeInner::Scalar(naga::Scalar::F32) => FieldType::F32,
                other => panic!("{name}.{n}: a plan argument must be u32 or f32, not {other:?}"),
            };
            (n.as_str(), *o as usize, t)
        })
        .collect();
    let rust: Vec<(&str, usize, FieldType)> =
        A::FIELDS.iter().map(|f| (f.name, f.offset, f.ty)).collect();
    assert_eq!(
        wgsl, rust,
        "{name}: fields (name, offset, type), WGSL vs Rust"
    );
    // The unpacking is the one positional step left; it must read the words in field order
    // (word = offset / 4), with f32 fields bitcast from their bits.
    let words: Vec<String> = A::FIELDS
        .iter()
        .map(|f| {
            let w = format!("arg(s, {}u)", f.offset / 4);
            match f.ty {
                FieldType::U32 => w,
                FieldType::F32 => format!("bitcast<f32>({w})"),
            }
        })
        .collect();
    let want = format!(
        "fn {}(s: Stage) -> {name} {{ return {name}({}); }}",
        A::UNPACK,
        words.join(", ")
    );
    let squash = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let flat = squash(src).replace("( ", "(").replace(" )", ")");
    assert!(
        flat.contains(&want),
        "{name}: the WGSL has no unpacking function reading the fields in order; expected\n{want}"
    );
}

#[test]
fn params_and_stage_layouts_match_the_rust_mirrors() {
    let m = parse(Module::Fused, Kernels::Cpu);
    let Layout {
        size,
        align,
        members,
    } = struct_layout(&m, "Params");
    assert_eq!(size as usize, std::mem::size_of::<Params>());
    assert_eq!(align as usize % std::mem::align_of::<Params>(), 0);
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
        .map(|(n, o, _)| (n.as_str(), *o as usize))
        .collect();
    assert_eq!(wgsl, rust);
    let stage = struct_layout(&m, "Stage");
    assert_eq!(stage.size as usize, std::mem::size_of::<Stage>());
    assert_eq!(stage.align as usize % std::mem::align_of::<Stage>(), 0);
    let wgsl: Vec<(&str, usize)> = stage
        .members
        .iter()
        .map(|(n, o, _)| (n.as_str(), *o as usize))
        .collect();
    let rust = vec![
        ("op", std::mem::offset_of!(Stage, op)),
        ("tap_src", std::mem::offset_of!(Stage, tap_src)),
        ("tap_len", std::mem::offset_of!(Stage, tap_len)),
        ("tap_dst", std::mem::offset_of!(Stage, tap_dst)),
        ("a", Stage::ARGS_OFFSET),
    ];
    assert_eq!(wgsl, rust);
}

#[test]
fn every_op_args_struct_matches_its_wgsl_mirror() {
    for (module, v) in [Module::Fused, Module::Staged]
        .into_iter()
        .flat_map(|m| Variant::ALL.map(|v| (m, v)))
    {
        let m = parse_with(module, v);
        let src = module.source(v, Compiler::Naga);
        check_args::<NormalizeArgs>(&m, &src);
        check_args::<LayerNormArgs>(&m, &src);
        check_args::<AttentionArgs>(&m, &src);
        check_args::<LinearArgs>(&m, &src);
        check_args::<MaxPoolArgs>(&m, &src);
        check_args::<ModesArgs>(&m, &src);
        check_args::<IntegrateArgs>(&m, &src);
        check_args::<SoftmaxArgs>(&m, &src);
    }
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

#[test]
fn the_gpu_family_plans_tiles_of_aircraft_that_fit_and_projects_them_together() {
    use ascent::gpu::path::{select, ExecPath, PathChoice};
    let cfg = Config::default();
    let w = Weights::random(&cfg, 1).unwrap();
    let cpu = PackedWeights::for_kernels(&w, Kernels::Cpu);
    let gpu = PackedWeights::for_kernels(&w, Kernels::Gpu);
    assert_eq!(cpu.data.len(), {
        // The same tensors in either layout: the transposed ones pad both dimensions, so the
        // GPU packing is at least as large.
        let n = cpu.data.len();
        assert!(gpu.data.len() >= n);
        n
    });
    let mut last_tile = 0;
    // WebGPU's minimum, Mesa's CPU adapters, and an NVIDIA GPU through Vulkan (48 KiB).
    for bytes in [16384usize, 32768, 49152] {
        let words = bytes / 4;
        let (path, c) = select(&cfg, &cpu, PathChoice::Auto, None, words).unwrap();
        assert_eq!(
            (path, c.tile, c.attention_aircraft),
            (ExecPath::Fused, 1, 1)
        );
        let (path, g) = select(&cfg, &gpu, PathChoice::Auto, None, words).unwrap();
        assert_eq!(path, ExecPath::Fused);
        assert!(g.act_words <= words, "{bytes}: {} words", g.act_words);
        assert!(
            g.tile >= last_tile && g.tile <= GPU_MAX_TILE,
            "{bytes}: tile {}",
            g.tile
        );
        assert!(g.attention_aircraft >= 1 && g.attention_aircraft <= g.tile);
        // The largest tile that fits: one more aircraft would not.
        if g.tile < GPU_MAX_TILE {
            assert!(
                Plan::build(&cfg, &gpu, g.tile + 1, words).is_none(),
                "{bytes}"
            );
        }
        last_tile = g.tile;
    }
    assert!(
        last_tile >= 3,
        "48 KiB holds at least 3 aircraft of the default model"
    );
    let (_, g48) = select(&cfg, &gpu, PathChoice::Auto, None, 49152 / 4).unwrap();
    assert!(g48.attention_aircraft > 1, "{g48:?}");
    // The same plan for a forced tile in either family has the same stages and offsets into
    // activation memory; only the weight offsets differ.
    let (pc, pg) = (
        Plan::build(&cfg, &cpu, 2, usize::MAX / 4).unwrap(),
        Plan::build(&cfg, &gpu, 2, usize::MAX / 4).unwrap(),
    );
    assert_eq!(pc.stages.len(), pg.stages.len());
    assert_eq!(pc.taps, pg.taps);
}
