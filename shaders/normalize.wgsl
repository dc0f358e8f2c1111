// normalize.wgsl: spec steps 1-3. The trig-free heading frame from the latest movement with a
// horizontal component, the local frame, and the tokens X_i = W_in·l_i + b_in + w_t·τ_i + b_t.
// It also stores, per aircraft, the frame, the current position and the pose features for the
// later ops (the `aux` block).
//
// a: d, x_off (tokens), aux_off, w_in, b_in, w_t, b_t
// aux per aircraft (AUX_WORDS): cγ, sγ, cθ, sθ, p.x, p.y, p.z, 0, then e = (p, sγ, cγ, sθ, cθ)

const AUX_WORDS: u32 = 16u;
const MIN_HORIZONTAL_KM: f32 = 1e-6;

fn hist_point(b: u32, i: u32) -> vec3<f32> {
    let at = (b * params.hist_len + i) * 3u;
    return vec3<f32>(history[at], history[at + 1u], history[at + 2u]);
}

// The frame (cγ, sγ, cθ, sθ) and the current position stored in the aux block at `base` (a
// multiple of 4), for the ops that rotate into and out of the local frame.
fn aux_frame(base: u32) -> vec4<f32> {
    return act_ld4(base);
}

fn aux_position(base: u32) -> vec3<f32> {
    return act_ld4(base + 4u).xyz;
}

// The arguments of this op (src/gpu/stage.rs `NormalizeArgs`, same fields in the same order).
struct NormalizeArgs {
    d: u32,
    x_off: u32,
    aux: u32,
    w_in: u32,
    b_in: u32,
    w_t: u32,
    b_t: u32,
}

fn normalize_args(s: Stage) -> NormalizeArgs {
    return NormalizeArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u), arg(s, 4u), arg(s, 5u), arg(s, 6u)
    );
}

fn op_normalize(s: Stage, lid: u32, wg: u32) {
    let args = normalize_args(s);
    let d = args.d;
    let x_off = args.x_off;
    let aux = args.aux;
    let w_in = args.w_in;
    let b_in = args.b_in;
    let w_t = args.w_t;
    let b_t = args.b_t;
    let t = params.hist_len;
    for (var a = lid; a < params.tile; a += WG) {
        let b = aircraft(wg, a);
        var f = vec4<f32>(1.0, 0.0, 1.0, 0.0);
        for (var i = t - 1u; i >= 1u; i--) {
            let dv = hist_point(b, i) - hist_point(b, i - 1u);
            let h = length(dv.xy);
            if (h >= MIN_HORIZONTAL_KM) {
                let n = length(vec2<f32>(h, dv.z));
                f = vec4<f32>(dv.x / h, dv.y / h, h / n, dv.z / n);
                break;
            }
        }
        let p = hist_point(b, t - 1u);
        let base = aux + a * AUX_WORDS;
        act_st(base, f.x);
        act_st(base + 1u, f.y);
        act_st(base + 2u, f.z);
        act_st(base + 3u, f.w);
        act_st(base + 4u, p.x);
        act_st(base + 5u, p.y);
        act_st(base + 6u, p.z);
        act_st(base + 7u, 0.0);
        act_st(base + 8u, p.x);
        act_st(base + 9u, p.y);
        act_st(base + 10u, p.z);
        act_st(base + 11u, f.y);
        act_st(base + 12u, f.x);
        act_st(base + 13u, f.w);
        act_st(base + 14u, f.z);
        act_st(base + 15u, 0.0);
    }
    sync();
    for (var idx = lid; idx < params.tile * t * d; idx += WG) {
        let c = idx % d;
        let i = (idx / d) % t;
        let a = idx / (d * t);
        let base = aux + a * AUX_WORDS;
        let f = aux_frame(base);
        let cg = f.x;
        let sg = f.y;
        let ct = f.z;
        let st = f.w;
        let p = aux_position(base);
        let dv = hist_point(aircraft(wg, a), i) - p;
        let u = vec3<f32>(cg * dv.x + sg * dv.y, -sg * dv.x + cg * dv.y, dv.z);
        let l = vec3<f32>(ct * u.x + st * u.z, u.y, -st * u.x + ct * u.z);
        let tau = f32(i) / f32(t - 1u);
        // W_in (D × 3) and w_t (D × 1) rows are padded to 4 words.
        let wi = wt4(w_in + 4u * c);
        let v = dot(wi.xyz, l) + wt(b_in + c) + wt(w_t + 4u * c) * tau + wt(b_t + c);
        act_st(x_off + idx, v);
    }
}
