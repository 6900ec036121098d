//! Tolerance analysis speed: 64 samples of `verify --tolerance 0.005,1` on the default
//! cell, on the rayon pool (every static check per sample). Throughput is reported in
//! samples/s; the target is 2000 samples in ≤ 10 s on 2 cores (≥ 200 samples/s).
//! Also one sample's evaluation alone.

use celldesign::spec::default_cell;
use celldesign::tolerance::{ToleranceOptions, header, run_sample, run_samples};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn bench_tolerance(c: &mut Criterion) {
    let cell = default_cell();
    let opts = ToleranceOptions {
        position_m: 0.005,
        angle_rad: 1f64.to_radians(),
        samples: 64,
        seed: 1,
    };
    let h = header(&cell, "default", &opts, None).expect("default cell");
    let mut g = c.benchmark_group("tolerance");
    g.sample_size(10);
    g.throughput(Throughput::Elements(64));
    g.bench_function("default_64_samples", |b| {
        b.iter(|| run_samples(&cell, &h, None))
    });
    g.throughput(Throughput::Elements(1));
    g.bench_function("one_sample", |b| b.iter(|| run_sample(&cell, &h, 7)));
    g.finish();
}

criterion_group!(benches, bench_tolerance);
criterion_main!(benches);
