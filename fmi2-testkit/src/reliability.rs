//! The reliability checks (docs/reliability.md) that both FMUs' test suites
//! run alike: the model type and what differs between the FMUs (fuzz
//! configuration, states the fuzzer cannot reach, memory budget) are
//! parameters. Every assertion names the model.

use crate::conformance as abi;
use crate::fuzz::{self, FuzzConfig, FuzzReport};
use fmi2::Model;
use std::path::Path;

/// Items 1 and 2: fuzzes the binary of `M` at `library` with `cfg` and
/// asserts the run was clean and thorough: no violation, at least
/// `cfg.calls` calls, every function called, a call in every state except
/// `unreachable` (exactly those), fmi2OK, Warning, Discard and Error all
/// returned, and a reference episode at least every 5000 calls (one per
/// `episode_interval` random calls plus the episode's own calls).
pub fn fuzz_random_call_sequences<M: Model>(
    library: &Path,
    cfg: &FuzzConfig,
    unreachable: &[&str],
) -> FuzzReport {
    let model = M::MODEL_IDENTIFIER;
    let report = fuzz::fuzz::<M>(library, cfg);
    println!("{report}");
    assert_eq!(report.violations, 0, "{report}");
    assert!(
        report.calls >= cfg.calls,
        "{model}: {} calls made, {} asked for",
        report.calls,
        cfg.calls
    );
    assert!(
        report.functions_not_called().is_empty(),
        "{model}: never called: {:?}",
        report.functions_not_called()
    );
    assert_eq!(
        report.states_not_visited(),
        unreachable,
        "{model}: states without a call (expected only {unreachable:?})"
    );
    let totals = report.status_totals();
    assert!(
        totals[..4].iter().all(|&n| n > 0),
        "{model}: OK, Warning, Discard and Error must all occur: {totals:?}"
    );
    assert!(
        report.reference_episodes * 5_000 >= cfg.calls,
        "{model}: only {} reference episodes in {} calls",
        report.reference_episodes,
        cfg.calls
    );
    report
}

/// Item 4: resident memory grows by at most `slack_kib` over `cycles`
/// instance lives of `M` after `warm_up` ones (where /proc/self/status
/// exists; elsewhere it is not measured).
pub fn no_memory_growth<M: Model>(library: &Path, warm_up: u64, cycles: u64, slack_kib: i64) {
    let model = M::MODEL_IDENTIFIER;
    let report = abi::memory_cycles::<M>(library, warm_up, cycles);
    println!(
        "{model}: VmRSS after {} warm-up cycles: {:?} KiB, after {} more: {:?} KiB (growth {:?} KiB)",
        report.warm_up_cycles,
        report.after_warm_up_kib,
        report.cycles,
        report.after_kib,
        report.growth_kib()
    );
    match report.growth_kib() {
        Some(growth) => assert!(
            growth <= slack_kib,
            "{model}: resident memory grew by {growth} KiB over {} cycles (at most {slack_kib})",
            report.cycles
        ),
        None => eprintln!("no /proc/self/status: resident memory not measured"),
    }
}

/// Item 4: what tools/leak_check.sh runs under valgrind, short versions of
/// the other checks of `M`: `memory_cycles` instance lives, a fuzz run with
/// `cfg` (no violation), pre-initialization state blobs, 16 instances on 8
/// threads. The hostile-blob check, which needs the other FMUs, is run by
/// the caller.
pub fn leak_check_driver<M: Model>(library: &Path, cfg: &FuzzConfig, memory_cycles: u64) {
    abi::memory_cycles::<M>(library, 0, memory_cycles);
    let report = fuzz::fuzz::<M>(library, cfg);
    println!("{report}");
    assert_eq!(report.violations, 0, "{report}");
    abi::fmu_state_before_initialization::<M>(library);
    abi::parallel_instances_migrating::<M>(library, 16, 8);
}

/// Items 1 and 2 for the FMI 3.0 interface: fuzzes it with `cfg` and
/// asserts the run was clean and thorough: no violation, at least
/// `cfg.calls` calls, all 75 functions called, a call in every state except
/// `unreachable` (exactly those), fmi3OK and fmi3Error both returned, and a
/// reference episode at least every 5000 calls.
pub fn fuzz3_random_call_sequences<M: Model>(
    library: &Path,
    cfg: &FuzzConfig,
    unreachable: &[&str],
) -> crate::fmi3::fuzz::Fuzz3Report {
    let model = M::MODEL_IDENTIFIER;
    let report = crate::fmi3::fuzz::fuzz3::<M>(library, cfg);
    println!("{report}");
    assert_eq!(report.violations, 0, "{report}");
    assert!(
        report.calls >= cfg.calls,
        "{model}: {} FMI 3.0 calls made, {} asked for",
        report.calls,
        cfg.calls
    );
    assert!(
        report.functions_not_called().is_empty(),
        "{model}: never called: {:?}",
        report.functions_not_called()
    );
    let not_visited: Vec<String> = report
        .states_not_visited()
        .iter()
        .map(|s| format!("{s:?}"))
        .collect();
    assert_eq!(
        not_visited, unreachable,
        "{model}: FMI 3.0 states without a call (expected only {unreachable:?})"
    );
    let totals = report.status_totals();
    assert!(
        totals[0] > 0 && totals[3] > 0,
        "{model}: fmi3OK and fmi3Error must both occur: {totals:?}"
    );
    assert!(
        report.reference_episodes * 5_000 >= cfg.calls,
        "{model}: only {} reference episodes in {} calls",
        report.reference_episodes,
        cfg.calls
    );
    report
}
