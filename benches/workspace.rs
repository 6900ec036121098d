//! Workspace benchmarks: collision-checked sweep throughput and reachability-map cost
//! per voxel on the default cell. Full-size map timings (5 cm × 100 orientations,
//! 2.5 cm × 50) are measured with the CLI and reported in the README.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

use celldesign::collision::CollisionModel;
use celldesign::math::Point3;
use celldesign::spec::default_cell;
use celldesign::workspace::{
    JointSweep, OrientationSet, SweepSpec, VoxelGrid, compute_reach_map, map_grid, run_sweep,
    sweep_coverage,
};

fn sweep(c: &mut Criterion) {
    let cell = default_cell();
    let collision = CollisionModel::new(&cell).unwrap();
    // 2^17 configurations of joints 1–5 (the seed's full sweep, coarse).
    let joints = (0..5)
        .map(|joint| JointSweep {
            joint,
            start_rad: -3.1,
            end_rad: 3.1,
            steps: if joint < 2 { 16 } else { 8 },
        })
        .collect();
    let spec = SweepSpec {
        joints,
        hold_rad: cell.targets.home,
    };
    let n = spec.count();
    let mut g = c.benchmark_group("sweep");
    g.throughput(Throughput::Elements(n));
    g.sample_size(10);
    g.bench_function(format!("default_cell_{n}_configs"), |b| {
        b.iter(|| {
            let mut kept = 0usize;
            run_sweep(
                &collision,
                &cell.tool.flange_from_tcp,
                &spec,
                |s| kept += s.len(),
                |_| {},
            );
            black_box(kept)
        })
    });
    // The same sweep voxelised on the 5 cm map grid with every segment between
    // neighbouring configurations densified below half a voxel (collision-checked where
    // a sample could add a voxel): configurations/s of the sweep grid.
    let grid = map_grid(&collision, &cell.tool.flange_from_tcp, cell.floor_z_m, 0.05);
    g.bench_function(format!("densified_default_cell_{n}_configs_5cm"), |b| {
        b.iter(|| {
            let cov = sweep_coverage(
                &collision,
                &cell.tool.flange_from_tcp,
                &spec,
                &grid,
                Some(0.025),
                |_| {},
                |_| {},
            );
            black_box(cov.gaps.samples_added)
        })
    });
    g.finish();
}

fn reach_map(c: &mut Criterion) {
    let cell = default_cell();
    let collision = CollisionModel::new(&cell).unwrap();
    // 2×2×2 voxels of 5 cm around the middle of the working region, 100 orientations.
    let grid = VoxelGrid {
        origin_m: Point3::new(0.3, -0.5, 0.4),
        voxel_m: 0.05,
        dims: [2, 2, 2],
    };
    let orientations = OrientationSet::sphere(50, 2);
    let mut g = c.benchmark_group("reach_map");
    g.throughput(Throughput::Elements(grid.len() as u64));
    g.sample_size(10);
    g.bench_function("8_voxels_100_orientations", |b| {
        b.iter(|| {
            let map = compute_reach_map(
                &collision,
                &cell.tool.flange_from_tcp,
                &cell.targets.world_from_tcp_down,
                grid.clone(),
                orientations,
                &|_| {},
            )
            .unwrap();
            black_box(map.solutions_checked)
        })
    });
    g.finish();
}

criterion_group!(benches, sweep, reach_map);
criterion_main!(benches);
