//! Instances on several threads reproduce sequential runs.

use super::*;

/// The reference of the thread checks: `count` instances made by `make`
/// with different inputs (`variant` 0..count), `n` steps of `h` each, run
/// one after the other.
fn sequential_runs<M: Model, D: Driver>(
    make: &dyn Fn(&str) -> D,
    iface: &Interface<M>,
    count: u32,
    n: u64,
    h: f64,
) -> Vec<Vec<Row>> {
    let sequential: Vec<Vec<Row>> = (0..count)
        .map(|variant| {
            let s = make(&format!("sequential-{variant}"));
            run(&s, iface, variant, 0, n, h)
        })
        .collect();
    for rows in &sequential {
        assert_nontrivial(iface, rows);
    }
    sequential
}

/// Instances of one library stepped concurrently in threads (2000 steps each,
/// different inputs) give bit-identical outputs to the same runs done one
/// after the other: no shared mutable state between instances.
pub fn parallel_instances<M: Model>(library: &Path, threads: u32) {
    let lib = load(library);
    parallel_instances_of::<M, _>(&|name| initialized::<M>(&lib, name), threads);
}

/// A fresh FMI 2.0 instance, initialized.
fn initialized<'l, M: Model>(lib: &'l Library, name: &str) -> Slave<'l> {
    let s = instance::<M>(lib, name);
    initialize(&s);
    s
}

/// [`parallel_instances`] over the initialized instances that `make` returns
/// (through either FMI interface).
pub(crate) fn parallel_instances_of<M: Model, D: Driver + Send>(
    make: &dyn Fn(&str) -> D,
    threads: u32,
) {
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let n = 2000;
    let sequential = sequential_runs(make, &iface, threads, n, h);
    assert_ne!(
        sequential[0], sequential[1],
        "different inputs must give different runs"
    );
    let slaves: Vec<D> = (0..threads)
        .map(|variant| make(&format!("parallel-{variant}")))
        .collect();
    let barrier = std::sync::Barrier::new(threads as usize);
    let parallel: Vec<Vec<Row>> = std::thread::scope(|scope| {
        let handles: Vec<_> = slaves
            .into_iter()
            .enumerate()
            .map(|(variant, s)| {
                let (iface, barrier) = (&iface, &barrier);
                scope.spawn(move || {
                    barrier.wait();
                    run(&s, iface, variant as u32, 0, n, h)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|t| t.join().expect("stepping thread panicked"))
            .collect()
    });
    for (variant, (seq, par)) in sequential.iter().zip(&parallel).enumerate() {
        assert_same(
            &iface,
            &format!("instance {variant}: threaded vs sequential"),
            seq,
            par,
        );
    }
}

/// A locked instance and the outputs it produced so far.
type SlotGuard<'a, D> = std::sync::MutexGuard<'a, (D, Vec<Row>)>;

/// `instances` instances of one library stepped from `threads` threads,
/// 2000 steps each with different inputs, the instances migrating between
/// threads every 100 steps (as a master's thread pool may move them), give
/// outputs bit-identical to the same runs done one after the other.
pub fn parallel_instances_migrating<M: Model>(library: &Path, instances: u32, threads: u32) {
    let lib = load(library);
    parallel_instances_migrating_of::<M, _>(
        &|name| initialized::<M>(&lib, name),
        instances,
        threads,
    );
}

/// [`parallel_instances_migrating`] over the initialized instances that
/// `make` returns (through either FMI interface).
pub(crate) fn parallel_instances_migrating_of<M: Model, D: Driver + Send>(
    make: &dyn Fn(&str) -> D,
    instances: u32,
    threads: u32,
) {
    use std::sync::Barrier;
    let iface = Interface::<M>::new();
    let h = nominal_step::<M>();
    let (n, chunk) = (2000u64, 100u64);
    let sequential = sequential_runs(make, &iface, instances, n, h);
    assert_ne!(
        sequential[0],
        sequential[instances as usize - 1],
        "different inputs must give different runs"
    );
    let slots: Vec<Mutex<(D, Vec<Row>)>> = (0..instances)
        .map(|variant| {
            let s = make(&format!("parallel-{variant}"));
            Mutex::new((s, Vec::with_capacity(n as usize)))
        })
        .collect();
    let barrier = Barrier::new(threads as usize);
    std::thread::scope(|scope| {
        for t in 0..threads {
            let (slots, iface, barrier) = (&slots, &iface, &barrier);
            scope.spawn(move || {
                for c in 0..n / chunk {
                    barrier.wait();
                    // This chunk's instances of thread t; every thread takes
                    // other ones in the next chunk.
                    let mut mine: Vec<(u32, SlotGuard<D>)> = (0..instances)
                        .filter(|i| (*i as u64 + c) % threads as u64 == t as u64)
                        .map(|i| (i, slots[i as usize].lock().expect("not poisoned")))
                        .collect();
                    for k in c * chunk..(c + 1) * chunk {
                        for (variant, slot) in mine.iter_mut() {
                            let (s, rows) = &mut **slot;
                            rows.extend(run(s, iface, *variant, k, 1, h));
                        }
                    }
                }
            });
        }
    });
    for (variant, (seq, slot)) in sequential.iter().zip(slots).enumerate() {
        let (_, par) = slot.into_inner().expect("not poisoned");
        assert_same(
            &iface,
            &format!("instance {variant}: {threads} migrating threads vs sequential"),
            seq,
            &par,
        );
    }
}
