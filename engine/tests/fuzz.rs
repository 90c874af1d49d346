//! The macro's entry point on generated inputs, without rustc: every case
//! ends in a Rust file or a `syn::Error`, never a panic. About 10^4 cases;
//! the long run is `cargo run --release -p lagrangian-engine --example fuzz`.

use std::time::Duration;

use lagrangian_engine_fixtures::fuzz::{Outcome, case, run};
use proptest::prelude::*;

/// See the bound's comment in `expand_never_panics`.
const MAX_INTERNED_PER_CASE: u64 = 20_000;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Each proptest case runs a batch of generated inputs from its seed.
    #[test]
    fn expand_never_panics(seed in any::<u64>()) {
        for index in 0..160 {
            let c = case(seed, index);
            let before = lagrangian_engine::work::interned();
            let (outcome, took) = run(&c);
            let interned = lagrangian_engine::work::interned() - before;
            if let Outcome::Bug(msg) = outcome {
                prop_assert!(
                    false,
                    "seed {seed} index {index}: {msg}\nattr: {}\nitem: {}",
                    c.attr,
                    c.item
                );
            }
            // Work, not time: the most expression nodes any case asked for
            // was 309 (five runs of 10,240 cases, 2026-12-25); 20,000 is
            // about 65 times that, and a case that iterates or expands
            // without bound passes it at once.
            prop_assert!(
                interned <= MAX_INTERNED_PER_CASE,
                "seed {seed} index {index}: {interned} nodes asked for\nattr: {}",
                c.attr
            );
            // Time only as a hang guard, far above any loaded machine.
            prop_assert!(
                took < Duration::from_secs(60),
                "seed {seed} index {index} took {took:?}\nattr: {}",
                c.attr
            );
        }
    }
}
