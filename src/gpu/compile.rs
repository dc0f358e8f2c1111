//! Compute pipelines on a device, built from the device-free [`PipelineSpec`]s of
//! [`pipeline`](super::pipeline): the bind group layout of the binding convention, the shader
//! module, the override constants.

use std::borrow::Cow;

use super::pipeline::{bindings, Binding, BindingKind, PipelineSpec};
use super::variant::Compiler;

fn layout_entry(b: &Binding) -> wgpu::BindGroupLayoutEntry {
    let ty = match b.kind {
        BindingKind::ReadOnlyStorage | BindingKind::Storage => wgpu::BufferBindingType::Storage {
            read_only: b.kind == BindingKind::ReadOnlyStorage,
        },
        BindingKind::Uniform { .. } => wgpu::BufferBindingType::Uniform,
    };
    let (has_dynamic_offset, min_binding_size) = match b.kind {
        BindingKind::Uniform {
            min_size,
            dynamic_offset,
        } => (dynamic_offset, wgpu::BufferSize::new(min_size)),
        _ => (false, None),
    };
    wgpu::BindGroupLayoutEntry {
        binding: b.binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset,
            min_binding_size,
        },
        count: None,
    }
}

/// The pipeline of `spec` and the layout its bind groups must have.
pub(crate) fn build_pipeline(
    dev: &wgpu::Device,
    spec: &PipelineSpec,
) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
    let module = spec.module();
    let entries: Vec<_> = bindings(module).iter().map(layout_entry).collect();
    let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("forward"),
        entries: &entries,
    });
    let pl = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("forward"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let label = spec.module_label();
    let desc = wgpu::ShaderModuleDescriptor {
        label: Some(&label),
        source: wgpu::ShaderSource::Wgsl(Cow::Owned(spec.source(Compiler::HOST))),
    };
    let shader = dev.create_shader_module(desc);
    let constants = spec.constants();
    let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(spec.entry.name()),
        layout: Some(&pl),
        module: &shader,
        entry_point: Some(spec.entry.name()),
        compilation_options: wgpu::PipelineCompilationOptions {
            constants: &constants,
            zero_initialize_workgroup_memory: false,
        },
        cache: None,
    });
    (pipeline, layout)
}
