//! Motion-layer benchmarks, seeded inputs. Target: build a 6-joint time-optimal move
//! ≤ 5 µs (issue 9).
//!
//! - `profile/ptp_build`: `PtpMove::new` for a random UR10 move (±π per joint), default
//!   cell limits, acceleration-limited.
//! - `profile/ptp_build_jerk`: the same with a 40 rad/s³ jerk limit (7-segment).
//! - `profile/ptp_build_sample`: build + one sample at mid-move.
//! - `profile/ptp_sample`: one sample of a built move.
//! - `profile/path_blended_6wp`: LSPB timing of a 6-waypoint path (allocates).

use std::hint::black_box;

use celldesign::math::Joints;
use celldesign::motion::{MotionLimits, PathTrajectory, PtpMove};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 256;

fn moves(seed: u64) -> Vec<(Joints, Joints)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut q =
        || std::array::from_fn(|_| rng.random_range(-std::f64::consts::PI..std::f64::consts::PI));
    (0..N).map(|_| (q(), q())).collect()
}

fn limits(jerk: Option<f64>) -> MotionLimits {
    let d = |deg: f64| deg.to_radians();
    MotionLimits {
        speed_rad_s: [d(120.0), d(120.0), d(180.0), d(180.0), d(180.0), d(180.0)],
        accel_rad_s2: [d(229.0); 6],
        jerk_rad_s3: jerk.map(|j| [j; 6]),
    }
}

fn bench_profile(c: &mut Criterion) {
    let mv = moves(1);
    let l = limits(None);
    let lj = limits(Some(40.0));
    let mut i = 0;
    c.bench_function("profile/ptp_build", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(PtpMove::new(black_box(mv[i].0), black_box(mv[i].1), &l))
        })
    });
    c.bench_function("profile/ptp_build_jerk", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            black_box(PtpMove::new(black_box(mv[i].0), black_box(mv[i].1), &lj))
        })
    });
    c.bench_function("profile/ptp_build_sample", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let m = PtpMove::new(black_box(mv[i].0), black_box(mv[i].1), &l);
            black_box(m.sample(0.5 * m.duration_s()))
        })
    });
    let built: Vec<PtpMove> = mv.iter().map(|(a, b)| PtpMove::new(*a, *b, &l)).collect();
    c.bench_function("profile/ptp_sample", |b| {
        b.iter(|| {
            i = (i + 1) % N;
            let m = &built[i];
            black_box(m.sample(black_box(0.37 * m.duration_s())))
        })
    });
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let paths: Vec<Vec<Joints>> = (0..16)
        .map(|_| {
            (0..6)
                .map(|_| std::array::from_fn(|_| rng.random_range(-2.0..2.0)))
                .collect()
        })
        .collect();
    c.bench_function("profile/path_blended_6wp", |b| {
        b.iter(|| {
            i = (i + 1) % paths.len();
            black_box(PathTrajectory::new(black_box(&paths[i]), &l).unwrap())
        })
    });
}

criterion_group!(benches, bench_profile);
criterion_main!(benches);
