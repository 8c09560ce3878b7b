//! One time step on a settled pile of 2 000 and 20 000 grains, in 2D and 3D. The throughput
//! is in contact updates (NLGS sweeps times contacts): criterion's `elem/s` inverted gives
//! nanoseconds per contact update.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

macro_rules! bench_dim {
    ($fn_name:ident, $talus:ident, $label:literal) => {
        fn $fn_name(c: &mut Criterion) {
            let mut group = c.benchmark_group(concat!("step_", $label));
            group.sample_size(10);
            for n in [2_000, 20_000] {
                let mut app = $talus::scenes::lattice_box(n, 2.25e-4, 0.4);
                for _ in 0..5 {
                    app.step();
                }
                let stats = app.resources.stats;
                let updates = stats.iterations as u64 * stats.contacts as u64;
                group.throughput(Throughput::Elements(updates));
                group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                    b.iter(|| app.step())
                });
            }
            group.finish();
        }
    };
}

bench_dim!(step_2d, talus2d, "2d");
bench_dim!(step_3d, talus3d, "3d");

criterion_group! {
    name = benches;
    // criterion's plots need system fonts, which these machines do not have
    config = Criterion::default().without_plots();
    targets = step_2d, step_3d
}
criterion_main!(benches);
