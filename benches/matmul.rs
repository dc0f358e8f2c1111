//! The choice of matrix-product crate for the native CPU backend, on the model's own shapes:
//! `gemm` with the weights `in × out` (what `native::matmul` stores), `gemm` with the weights in
//! PyTorch's `out × in`, and `matrixmultiply`, single-threaded (the backend runs one product per
//! worker), plus the large square product that `ascent bench --backend cpu` reports as the
//! ceiling. Run: `cargo bench --bench matmul`; BENCHMARKS.md has a run.
//!
//! Shapes (rows × in → out): the 11 token rows of B = 1 through the in-projection, out-projection
//! and FFN; the 5 mode rows through a head's second layer; one row through the stacked heads'
//! first layer; and the same at a chunk of 32 aircraft (352 token rows, 160 mode rows).

use divan::Bencher;

fn main() {
    divan::main();
}

const SHAPES: [(usize, usize, usize); 10] = [
    (11, 128, 384),
    (11, 128, 128),
    (11, 128, 256),
    (11, 256, 128),
    (5, 256, 256),
    (1, 128, 1024),
    (352, 128, 384),
    (352, 256, 128),
    (160, 256, 256),
    (1024, 1024, 1024),
];

fn operands(m: usize, k: usize, n: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let a = (0..m * k)
        .map(|i| ((i * 7 % 13) as f32 - 6.0) * 0.1)
        .collect();
    let b = (0..k * n)
        .map(|i| ((i * 5 % 11) as f32 - 5.0) * 0.1)
        .collect();
    (a, b, vec![0.0; m * n])
}

fn gemm_call(m: usize, k: usize, n: usize, a: &[f32], b: &[f32], c: &mut [f32], b_torch: bool) {
    ascent::bench::ceiling::sgemm(m, k, n, a, b, c, 1, b_torch);
}

fn flops(m: usize, k: usize, n: usize) -> divan::counter::ItemsCount {
    divan::counter::ItemsCount::new(2 * m * k * n)
}

#[divan::bench(args = SHAPES)]
fn gemm_in_by_out(bencher: Bencher, (m, k, n): (usize, usize, usize)) {
    let (a, b, mut c) = operands(m, k, n);
    bencher
        .counter(flops(m, k, n))
        .bench_local(|| gemm_call(m, k, n, &a, &b, &mut c, false));
}

#[divan::bench(args = SHAPES)]
fn gemm_out_by_in(bencher: Bencher, (m, k, n): (usize, usize, usize)) {
    let (a, b, mut c) = operands(m, k, n);
    bencher
        .counter(flops(m, k, n))
        .bench_local(|| gemm_call(m, k, n, &a, &b, &mut c, true));
}

#[divan::bench(args = SHAPES)]
fn matrixmultiply_in_by_out(bencher: Bencher, (m, k, n): (usize, usize, usize)) {
    let (a, b, mut c) = operands(m, k, n);
    bencher.counter(flops(m, k, n)).bench_local(|| {
        // SAFETY: as in gemm_call, with b in × out.
        unsafe {
            matrixmultiply::sgemm(
                m,
                k,
                n,
                1.0,
                a.as_ptr(),
                k as isize,
                1,
                b.as_ptr(),
                n as isize,
                1,
                0.0,
                c.as_mut_ptr(),
                n as isize,
                1,
            )
        }
    });
}
