//! The plan entry `Stage` and the typed arguments of each op, mirrored in the WGSL: `Stage` in
//! `shaders/common.wgsl`, each `<Op>Args` struct (with its `<op>_args` unpacking function) in
//! that op's own shader file. `tests/shaders.rs` checks every struct's size and field offsets
//! against naga's reflection of the WGSL, and that each unpacking function reads the words in
//! field order.
//!
//! A `Stage` is a tagged union: the op code says which `<Op>Args` its argument words hold. The
//! words are kept as raw `u32`s because the plan is one uniform array of a single WGSL type (WGSL
//! has no unions); [`Stage::new`] writes an args struct's bytes and [`Stage::args`] reads them
//! back only for the matching op.

use bytemuck::{Pod, Zeroable};

/// Words of op arguments in one plan entry (WGSL `array<vec4<u32>, 3>`).
pub const ARG_WORDS: usize = 12;

/// "No offset" (no bias) in a plan argument.
pub const NONE: u32 = u32::MAX;

/// Linear flag: ReLU on the output.
pub const LINEAR_RELU: u32 = 1;
/// Linear flag: add to the output instead of overwriting it.
pub const LINEAR_ACCUMULATE: u32 = 2;

/// Op codes of `shaders/plan.wgsl`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// No work; used for a tap of memory an earlier op wrote.
    Tap = 0,
    Normalize = 1,
    LayerNorm = 2,
    Attention = 3,
    Linear = 4,
    MaxPool = 5,
    Modes = 6,
    Integrate = 7,
    Softmax = 8,
}

/// One entry of the plan (WGSL `Stage`): the op, its tap, and the op's arguments.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Stage {
    pub op: u32,
    /// Taps mode: copy `tap_len` words from activation offset `tap_src` to `tap_dst` of the
    /// workgroup's tap block after the op ran.
    pub tap_src: u32,
    pub tap_len: u32,
    pub tap_dst: u32,
    /// The bytes of the op's `<Op>Args`, zero-padded (private: written and read only through
    /// the typed [`Stage::new`] and [`Stage::args`]).
    args: [u32; ARG_WORDS],
}

impl Stage {
    /// Byte offset of the argument words (WGSL member `a`), for the layout test.
    pub const ARGS_OFFSET: usize = std::mem::offset_of!(Stage, args);

    /// The entry that runs op `A::OP` with `args`, without a tap.
    pub fn new<A: OpArgs>(args: A) -> Stage {
        let mut s = Stage {
            op: A::OP as u32,
            ..Stage::default()
        };
        bytemuck::cast_slice_mut::<u32, u8>(&mut s.args)[..std::mem::size_of::<A>()]
            .copy_from_slice(bytemuck::bytes_of(&args));
        s
    }

    /// An entry that does no work, only its tap.
    pub fn tap_only() -> Stage {
        Stage::default()
    }

    /// The op, if the code is one of [`Op`]'s.
    pub fn op(&self) -> Option<Op> {
        use Op::*;
        [
            Tap, Normalize, LayerNorm, Attention, Linear, MaxPool, Modes, Integrate, Softmax,
        ]
        .into_iter()
        .find(|o| *o as u32 == self.op)
    }

    /// The arguments as `A`, if this entry runs `A::OP`.
    pub fn args<A: OpArgs>(&self) -> Option<A> {
        (self.op == A::OP as u32).then(|| {
            bytemuck::pod_read_unaligned(
                &bytemuck::cast_slice::<u32, u8>(&self.args)[..std::mem::size_of::<A>()],
            )
        })
    }
}

/// The WGSL type of an argument field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FieldType {
    U32,
    /// Carried as its bits in the `u32` words, `bitcast<f32>` in the unpacking function.
    F32,
}

/// One field of an args struct, as the layout test compares it with the WGSL.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    pub name: &'static str,
    /// Byte offset in the struct (and in the stage's argument words).
    pub offset: usize,
    pub ty: FieldType,
}

/// The arguments of one op: a `#[repr(C)]` struct of 4-byte words that fits [`ARG_WORDS`].
pub trait OpArgs: Pod {
    /// The op these arguments are for.
    const OP: Op;
    /// The struct's name, the same in Rust and WGSL.
    const NAME: &'static str;
    /// The WGSL function of the op's file that unpacks a `Stage` into the struct.
    const UNPACK: &'static str;
    /// The fields in declaration order.
    const FIELDS: &'static [Field];
}

trait Word {
    const TYPE: FieldType;
}
impl Word for u32 {
    const TYPE: FieldType = FieldType::U32;
}
impl Word for f32 {
    const TYPE: FieldType = FieldType::F32;
}

/// Declares an args struct, its field table and its `OpArgs` impl from one field list, so the
/// table the layout test reads cannot drift from the struct.
macro_rules! op_args {
    ($(#[$m:meta])* $name:ident for $op:ident, $unpack:literal {
        $($(#[$fm:meta])* $f:ident : $t:ty,)*
    }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
        pub struct $name {
            $($(#[$fm])* pub $f: $t,)*
        }

        impl OpArgs for $name {
            const OP: Op = Op::$op;
            const NAME: &'static str = stringify!($name);
            const UNPACK: &'static str = $unpack;
            const FIELDS: &'static [Field] = &[$(Field {
                name: stringify!($f),
                offset: std::mem::offset_of!($name, $f),
                ty: <$t as Word>::TYPE,
            }),*];
        }

        const _: () = assert!(std::mem::size_of::<$name>() <= ARG_WORDS * 4);
    };
}

op_args! {
    /// `shaders/normalize.wgsl`: spec steps 1-3, history to tokens and per-aircraft `aux`.
    NormalizeArgs for Normalize, "normalize_args" {
        d: u32,
        /// Tokens out (tile·T × d).
        x_off: u32,
        /// Per-aircraft auxiliary words out (tile × AUX_WORDS).
        aux: u32,
        w_in: u32,
        b_in: u32,
        w_t: u32,
        b_t: u32,
    }
}

op_args! {
    /// `shaders/layer_norm.wgsl`: LayerNorm of `rows` rows of `d` channels.
    LayerNormArgs for LayerNorm, "layer_norm_args" {
        rows: u32,
        d: u32,
        x_off: u32,
        y_off: u32,
        w_off: u32,
        b_off: u32,
        eps: f32,
        /// Scratch: rows·LN_LANES partial sums, then the means and inverse deviations.
        part: u32,
    }
}

op_args! {
    /// `shaders/attention.wgsl`: multi-head self-attention added into the residual stream.
    AttentionArgs for Attention, "attention_args" {
        /// Tokens per aircraft.
        t: u32,
        d: u32,
        /// Aircraft per pass (projected together; 1 in the CPU family).
        ap: u32,
        /// Head width (the heads are d / dh).
        dh: u32,
        /// The normalized tokens read.
        x_off: u32,
        /// The residual stream added to.
        y_off: u32,
        in_w: u32,
        in_b: u32,
        out_w: u32,
        out_b: u32,
        /// Scratch for one head group's q, k, v, scores and outputs.
        sc: u32,
        /// Heads per group.
        hp: u32,
    }
}

op_args! {
    /// `shaders/linear.wgsl`: `y = x·Wᵀ + b` over `rows` rows, flags [`LINEAR_RELU`],
    /// [`LINEAR_ACCUMULATE`].
    LinearArgs for Linear, "linear_args" {
        rows: u32,
        /// A multiple of 4; the padding words of x must be finite.
        in_dim: u32,
        out_dim: u32,
        x_off: u32,
        x_stride: u32,
        y_off: u32,
        y_stride: u32,
        w_off: u32,
        w_stride: u32,
        /// [`NONE`]: no bias.
        b_off: u32,
        flags: u32,
    }
}

op_args! {
    /// `shaders/max_pool.wgsl`: spec step 5, the maximum over each aircraft's tokens.
    MaxPoolArgs for MaxPool, "max_pool_args" {
        t: u32,
        d: u32,
        x_off: u32,
        y_off: u32,
    }
}

op_args! {
    /// `shaders/modes.wgsl`: for each mode m of each aircraft of the tile, `x + q_m` over d
    /// channels, ReLU'd if `relu` is 1. Spec step 7's mode embeddings `E_m = A + Q_m` (q: the
    /// mode queries), or, as the plan uses it, the heads' first layer with the queries folded
    /// in: x = `W₁·A` (one row per aircraft), q = `W₁·Q_m + b₁` (`decoder.<head>.mode_bias`,
    /// src/gpu/packed.rs), ReLU.
    ModesArgs for Modes, "modes_args" {
        d: u32,
        k: u32,
        x_off: u32,
        /// The per-mode rows in the weights (k × d).
        q: u32,
        y_off: u32,
        /// 1: ReLU.
        relu: u32,
    }
}

op_args! {
    /// `shaders/integrate.wgsl`: spec steps 9-10, head outputs to scene-frame positions in `out`.
    IntegrateArgs for Integrate, "integrate_args" {
        k: u32,
        fut_len: u32,
        aux: u32,
        speed: u32,
        yaw: u32,
        pitch: u32,
    }
}

op_args! {
    /// `shaders/softmax.wgsl`: spec step 11, the mode probabilities in `out`.
    SoftmaxArgs for Softmax, "softmax_args" {
        k: u32,
        score: u32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn args_round_trip_only_for_their_op() {
        let a = LinearArgs {
            rows: 7,
            in_dim: 8,
            b_off: NONE,
            flags: LINEAR_RELU,
            ..LinearArgs::default()
        };
        let s = Stage::new(a);
        assert_eq!(s.op(), Some(Op::Linear));
        assert_eq!(s.args::<LinearArgs>(), Some(a));
        assert_eq!(s.args::<SoftmaxArgs>(), None);
        assert_eq!(s.args[10], LINEAR_RELU);
        assert_eq!(s.args[11], 0);
    }
}
