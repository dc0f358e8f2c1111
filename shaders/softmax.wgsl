// softmax.wgsl: spec step 11, the mode probabilities from the score logits (maximum subtracted
// first). Writes `out` probabilities for the aircraft of the batch.
//
// a: k, score_off (tile·k)

// The arguments of this op (src/gpu/stage.rs `SoftmaxArgs`, same fields in the same order).
struct SoftmaxArgs {
    k: u32,
    score: u32,
}

fn softmax_args(s: Stage) -> SoftmaxArgs {
    return SoftmaxArgs(
        arg(s, 0u), arg(s, 1u)
    );
}

fn op_softmax(s: Stage, lid: u32, wg: u32) {
    let args = softmax_args(s);
    let k = args.k;
    let score = args.score;
    for (var a = lid; a < params.tile; a += WG) {
        if (!aircraft_valid(wg, a)) {
            continue;
        }
        let row = score + a * k;
        var m = act_ld(row);
        for (var j = 1u; j < k; j++) {
            m = max(m, act_ld(row + j));
        }
        var sum = 0.0;
        for (var j = 0u; j < k; j++) {
            sum += exp(act_ld(row + j) - m);
        }
        let b = wg * params.tile + a;
        for (var j = 0u; j < k; j++) {
            out[params.prob_off + b * k + j] = exp(act_ld(row + j) - m) / sum;
        }
    }
}
