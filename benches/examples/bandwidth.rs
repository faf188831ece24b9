//! This machine's memory bandwidth, by a STREAM-like triad
//! `a[i] = b[i] + s c[i]` over three arrays of 32 M doubles (768 MB, far
//! beyond any cache): 24 bytes moved per element (32 with the write
//! allocation of `a`). The median of 9 passes is printed, in GB/s of the
//! 24 counted bytes, on one thread and on two (the arrays split in halves,
//! one per thread), for the README's bandwidth bound:
//! `cargo run --release -p fdem-benches --example bandwidth`.

use rayon::prelude::*;

fn main() {
    let n = 32 << 20;
    let (mut a, b, c) = (vec![0.0f64; n], vec![1.0f64; n], vec![2.0f64; n]);
    let s = std::hint::black_box(3.0);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a thread pool");
        let part = n.div_ceil(threads);
        let mut rates = Vec::new();
        for _ in 0..9 {
            let t = std::time::Instant::now();
            pool.install(|| {
                (a.par_chunks_mut(part), b.par_chunks(part), c.par_chunks(part)).into_par_iter().for_each(
                    |(a, b, c)| {
                        for ((a, b), c) in a.iter_mut().zip(b).zip(c) {
                            *a = b + s * c;
                        }
                    },
                )
            });
            std::hint::black_box(&a);
            rates.push(24.0 * n as f64 / t.elapsed().as_secs_f64() / 1e9);
        }
        rates.sort_by(f64::total_cmp);
        println!(
            "triad, {threads} thread{}: median {:.2} GB/s (min {:.2}, max {:.2})",
            if threads == 1 { "" } else { "s" },
            rates[4],
            rates[0],
            rates[8]
        );
    }
}
