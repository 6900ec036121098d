//! Simulation speed: a 30 s vacuum-cup run of the default cell (seeded), with the arm's
//! colliders in the physics world (what `simulate` runs) and without them (the
//! bench-only `SimOptions::without_arm_colliders`): the ratio of the two is the cost
//! of the colliders (README, "Performance").

use celldesign::sim::{SimOptions, simulate};
use celldesign::spec::default_cell;
use criterion::{Criterion, criterion_group, criterion_main};

fn bench_sim(c: &mut Criterion) {
    let cell = default_cell();
    let mut o = SimOptions::for_cell(&cell);
    o.duration_s = 30.0;
    o.seed = 1;
    let mut bare = o.clone();
    bare.without_arm_colliders = true;
    let mut g = c.benchmark_group("sim");
    g.sample_size(10);
    g.bench_function("vacuum_30s", |b| {
        b.iter(|| simulate(&cell, &o).expect("default cell simulates"))
    });
    g.bench_function("vacuum_30s_without_arm_colliders", |b| {
        b.iter(|| simulate(&cell, &bare).expect("default cell simulates"))
    });
    g.finish();
}

criterion_group!(benches, bench_sim);
criterion_main!(benches);
