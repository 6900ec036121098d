//! Collision query speed on the default (seed) cell, seeded random configurations.
//! Target: one boolean robot-versus-cell query (with self-collision) ≤ 2 µs.

use std::f64::consts::PI;
use std::hint::black_box;

use celldesign::collision::{CollisionModel, Scratch};
use celldesign::math::Joints;
use celldesign::spec::default_cell;
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn configurations(n: usize) -> Vec<Joints> {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    (0..n)
        .map(|_| std::array::from_fn(|_| rng.random_range(-PI..PI)))
        .collect()
}

fn bench(c: &mut Criterion) {
    let cell = default_cell();
    let model = CollisionModel::new(&cell).expect("default cell");
    let qs = configurations(1024);
    // Collision-free configurations only: the boolean's worst case (no early exit).
    let mut s = Scratch::default();
    let free: Vec<Joints> = qs
        .iter()
        .copied()
        .filter(|q| !model.in_collision(q, &mut s))
        .collect();
    let mut g = c.benchmark_group("collision");
    let mut i = 0;
    g.bench_function("in_collision/random", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(model.in_collision(black_box(&qs[i]), &mut s))
        })
    });
    let mut i = 0;
    g.bench_function("in_collision/free", |b| {
        b.iter(|| {
            i = (i + 1) % free.len();
            black_box(model.in_collision(black_box(&free[i]), &mut s))
        })
    });
    let mut i = 0;
    g.bench_function("in_collision/home", |b| {
        b.iter(|| {
            i += 1;
            black_box(model.in_collision(black_box(&cell.targets.home), &mut s))
        })
    });
    let mut i = 0;
    g.bench_function("report/random", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            black_box(model.report(black_box(&qs[i]), &mut s))
        })
    });
    let mut i = 0;
    g.bench_function("report/free", |b| {
        b.iter(|| {
            i = (i + 1) % free.len();
            black_box(model.report(black_box(&free[i]), &mut s))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
