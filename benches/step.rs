//! Benchmarks on a settled pile (touching grains on a lattice in a closed box) of 2 000 and
//! 20 000 grains, in 2D and 3D:
//! - `step_*`: one whole time step (broad phase, contact preparation, NLGS to convergence);
//! - `sweep_*`: ten NLGS sweeps over the step's contacts, with the throughput in contact
//!   updates, so that criterion's `elem/s` inverted is the nanoseconds per contact update.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

/// Sweeps per `sweep` sample.
const SWEEPS: u32 = 10;

macro_rules! bench_dim {
    ($fn_name:ident, $talus:ident, $label:literal) => {
        fn $fn_name(c: &mut Criterion) {
            for n in [2_000, 20_000] {
                let mut app = $talus::scenes::lattice_box(n, 2.25e-4, 0.4);
                for _ in 0..5 {
                    app.step();
                }
                let mut group = c.benchmark_group(concat!("step_", $label));
                group.sample_size(10);
                group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                    b.iter(|| app.step())
                });
                group.finish();

                let mut group = c.benchmark_group(concat!("sweep_", $label));
                let res = &app.resources;
                let (bodies, contacts) = (res.bodies.clone(), res.contacts.clone());
                group.throughput(Throughput::Elements(SWEEPS as u64 * contacts.len() as u64));
                group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                    b.iter_batched_ref(
                        || (bodies.clone(), contacts.clone()),
                        // tol = 0: exactly SWEEPS sweeps
                        |(bodies, contacts)| {
                            $talus::solver::solve(
                                bodies,
                                contacts,
                                $talus::solver::Scheme::FullSweeps {
                                    until: $talus::solver::Settled::Impulses(0.0),
                                    conjugate: false,
                                },
                                f64::INFINITY,
                                SWEEPS,
                            )
                        },
                        criterion::BatchSize::LargeInput,
                    )
                });
                group.finish();
            }
        }
    };
}

bench_dim!(bench_2d, talus2d, "2d");
bench_dim!(bench_3d, talus3d, "3d");

criterion_group! {
    name = benches;
    // criterion's plots need system fonts, which these machines do not have
    config = Criterion::default().without_plots();
    targets = bench_2d, bench_3d
}
criterion_main!(benches);
