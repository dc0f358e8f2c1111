//! Tensor names and shapes, derived from the config (the table in `docs/MODEL.md`): what a
//! config describes, so it lives with it (the weights check files against it).

use super::Config;

/// The four decoder heads, in the order the engine evaluates them.
pub const HEADS: [&str; 4] = ["speed", "yaw", "pitch", "score"];

/// Output width of a decoder head.
pub fn head_out(config: &Config, head: &str) -> usize {
    match head {
        "speed" => config.fut_len,
        "yaw" | "pitch" => 2 * config.fut_len,
        "score" => 1,
        _ => unreachable!("unknown head {head}"),
    }
}

/// Every tensor of the network, in a fixed order, with its PyTorch-layout shape.
pub fn layout(c: &Config) -> Vec<(String, Vec<usize>)> {
    let (d, f, g) = (c.d_model, c.ffn_dim, c.head_hidden);
    let mut t: Vec<(String, Vec<usize>)> = Vec::new();
    let linear = |t: &mut Vec<(String, Vec<usize>)>, name: &str, out: usize, inp: usize| {
        t.push((format!("{name}.weight"), vec![out, inp]));
        t.push((format!("{name}.bias"), vec![out]));
    };
    linear(&mut t, "encoder.input", d, 3);
    linear(&mut t, "encoder.time", d, 1);
    for l in 0..c.n_layers {
        let p = format!("encoder.layers.{l}");
        t.push((format!("{p}.norm1.weight"), vec![d]));
        t.push((format!("{p}.norm1.bias"), vec![d]));
        linear(&mut t, &format!("{p}.attn.in_proj"), 3 * d, d);
        linear(&mut t, &format!("{p}.attn.out_proj"), d, d);
        t.push((format!("{p}.norm2.weight"), vec![d]));
        t.push((format!("{p}.norm2.bias"), vec![d]));
        linear(&mut t, &format!("{p}.ffn.linear1"), f, d);
        linear(&mut t, &format!("{p}.ffn.linear2"), d, f);
    }
    t.push(("encoder.norm.weight".into(), vec![d]));
    t.push(("encoder.norm.bias".into(), vec![d]));
    linear(&mut t, "pose.linear1", d, 7);
    linear(&mut t, "pose.linear2", d, d);
    t.push(("decoder.mode_queries".into(), vec![c.modes, d]));
    for head in HEADS {
        let p = format!("decoder.{head}");
        linear(&mut t, &format!("{p}.linear1"), g, d);
        linear(&mut t, &format!("{p}.linear2"), g, g);
        linear(&mut t, &format!("{p}.linear3"), head_out(c, head), g);
    }
    t
}
