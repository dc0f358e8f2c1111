// integrate.wgsl: spec steps 9-10. Integrates each mode's speed, yaw and pitch in the local frame
// (the angles come as unnormalized (sin, cos) pairs) and rotates the points back into the scene
// frame. Writes `out` positions for the aircraft of the batch.
//
// a: k, fut_len, aux_off, speed_off (tile·k × T_f), yaw_off (tile·k × 2T_f), pitch_off

const MIN_PAIR_NORM: f32 = 1e-12;

// (cos, sin) of an angle given as (a, b) = (sin, cos), up to scale.
fn unit_pair(a: f32, b: f32) -> vec2<f32> {
    let n = length(vec2<f32>(a, b));
    if (n < MIN_PAIR_NORM) {
        return vec2<f32>(1.0, 0.0);
    }
    return vec2<f32>(b / n, a / n);
}

// The arguments of this op (src/gpu/stage.rs `IntegrateArgs`, same fields in the same order).
struct IntegrateArgs {
    k: u32,
    fut_len: u32,
    aux: u32,
    speed: u32,
    yaw: u32,
    pitch: u32,
}

fn integrate_args(s: Stage) -> IntegrateArgs {
    return IntegrateArgs(
        arg(s, 0u), arg(s, 1u), arg(s, 2u), arg(s, 3u), arg(s, 4u), arg(s, 5u)
    );
}

fn op_integrate(s: Stage, lid: u32, wg: u32) {
    let args = integrate_args(s);
    let k = args.k;
    let tf = args.fut_len;
    let aux = args.aux;
    let speed = args.speed;
    let yaw = args.yaw;
    let pitch = args.pitch;
    for (var idx = lid; idx < params.tile * k; idx += WG) {
        let a = idx / k;
        let m = idx % k;
        let base = aux + a * AUX_WORDS;
        let f = aux_frame(base);
        let cg = f.x;
        let sg = f.y;
        let ct = f.z;
        let st = f.w;
        let p = aux_position(base);
        let b = wg * params.tile + a;
        let valid = aircraft_valid(wg, a);
        var q = vec3<f32>(0.0);
        for (var j = 0u; j < tf; j++) {
            let step = params.speed_scale * act_ld(speed + idx * tf + j) * params.fut_dt;
            let y = unit_pair(act_ld(yaw + idx * 2u * tf + 2u * j), act_ld(yaw + idx * 2u * tf + 2u * j + 1u));
            let pt = unit_pair(act_ld(pitch + idx * 2u * tf + 2u * j), act_ld(pitch + idx * 2u * tf + 2u * j + 1u));
            q += step * vec3<f32>(pt.x * y.x, pt.x * y.y, pt.y);
            let u = vec3<f32>(ct * q.x - st * q.z, q.y, st * q.x + ct * q.z);
            let f = p + vec3<f32>(cg * u.x - sg * u.y, sg * u.x + cg * u.y, u.z);
            if (valid) {
                let at = ((b * k + m) * tf + j) * 3u;
                out[at] = f.x;
                out[at + 1u] = f.y;
                out[at + 2u] = f.z;
            }
        }
    }
}
