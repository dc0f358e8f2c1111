//! The practical ceiling of the native CPU backend: the GFLOP/s of the `gemm` crate (the one its
//! products run on) on a large square f32 product over the same threads, measured in the same run
//! as the forward pass so the two numbers share the machine's state.

use std::time::{Duration, Instant};

/// GFLOP/s of an `n × n × n` f32 product with `threads` threads: the best of repeated calls
/// within about `budget`, after one untimed call.
pub fn gemm_gflops(n: usize, threads: usize, budget: Duration) -> f64 {
    let a: Vec<f32> = (0..n * n)
        .map(|i| ((i * 7 % 13) as f32 - 6.0) * 0.1)
        .collect();
    let b: Vec<f32> = (0..n * n)
        .map(|i| ((i * 5 % 11) as f32 - 5.0) * 0.1)
        .collect();
    let mut c = vec![0.0f32; n * n];
    let mut run = || sgemm(n, n, n, &a, &b, &mut c, threads, false);
    run();
    let start = Instant::now();
    let mut best = f64::INFINITY;
    let mut reps = 0;
    while reps < 3 || (start.elapsed() < budget && reps < 1000) {
        let t = Instant::now();
        run();
        best = best.min(t.elapsed().as_secs_f64());
        reps += 1;
    }
    2.0 * (n as f64).powi(3) / best / 1e9
}

/// `c = a · b` through `gemm` for row-major `a` (m × k) and `c` (m × n); `b` is k × n row-major, or
/// n × k row-major (PyTorch's `out × in`) read transposed when `b_out_by_in`. `threads` above 1
/// uses `gemm`'s own rayon threads.
#[allow(clippy::too_many_arguments)]
pub fn sgemm(
    m: usize,
    k: usize,
    n: usize,
    a: &[f32],
    b: &[f32],
    c: &mut [f32],
    threads: usize,
    b_out_by_in: bool,
) {
    assert!(
        a.len() >= m * k && b.len() >= k * n && c.len() >= m * n,
        "operand sizes"
    );
    let (b_cs, b_rs) = if b_out_by_in {
        (k as isize, 1)
    } else {
        (1, n as isize)
    };
    let par = if threads > 1 {
        gemm::Parallelism::Rayon(threads)
    } else {
        gemm::Parallelism::None
    };
    // SAFETY: the sizes are checked above; c does not alias a or b (&mut).
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            c.as_mut_ptr(),
            1,
            n as isize,
            false,
            a.as_ptr(),
            1,
            k as isize,
            b.as_ptr(),
            b_cs,
            b_rs,
            0.0,
            1.0,
            false,
            false,
            false,
            par,
        )
    }
}
