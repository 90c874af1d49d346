//! The macro's entry point on generated inputs, without rustc: every case
//! ends in a Rust file or a `syn::Error`, never a panic. About 10^4 cases;
//! the long run is `cargo run --release -p lagrangian-engine --example fuzz`.

use std::time::Duration;

use lagrangian_engine_fixtures::fuzz::{Outcome, case, run};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Each proptest case runs a batch of generated inputs from its seed.
    #[test]
    fn expand_never_panics(seed in any::<u64>()) {
        for index in 0..160 {
            let c = case(seed, index);
            let (outcome, took) = run(&c);
            if let Outcome::Bug(msg) = outcome {
                prop_assert!(
                    false,
                    "seed {seed} index {index}: {msg}\nattr: {}\nitem: {}",
                    c.attr,
                    c.item
                );
            }
            prop_assert!(
                took < Duration::from_secs(5),
                "seed {seed} index {index} took {took:?}\nattr: {}",
                c.attr
            );
        }
    }
}
