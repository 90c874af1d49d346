//! The long fuzz run of the macro's entry point, without rustc:
//!
//! ```text
//! cargo run --release -p lagrangian-engine --example fuzz -- [CASES] [SEED]
//! ```
//!
//! Prints the rate, the number of `Ok` and `Err` outcomes, the slowest case
//! and every failure (a panic, or `Ok` tokens that are not a Rust file). A
//! `show SEED INDEX` prints one case, `attr TEXT` times one attribute. A
//! watchdog stops the run on a case slower than 30 s. Exits non-zero on a
//! failure.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use lagrangian_engine_fixtures::fuzz::{self, Outcome, case, run};

/// Time after which a case counts as a hang.
const HANG: Duration = Duration::from_secs(30);

struct Report {
    ok: u64,
    err: u64,
    failures: Vec<(u64, String)>,
    slowest: (Duration, u64),
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    // `attr TEXT`: time one attribute on a struct with fields m, k, l, g.
    if args.peek().map(String::as_str) == Some("attr") {
        let text = args.nth(1).expect("TEXT");
        let c = fuzz::Case {
            attr: text.parse().expect("attribute tokens"),
            item: "pub struct S { pub m: f64, pub k: f64, pub l: f64, pub g: f64 }"
                .parse()
                .expect("item"),
        };
        let (outcome, took) = run(&c);
        let what = match outcome {
            Outcome::Ok => "Ok".to_string(),
            Outcome::Err => "Err".to_string(),
            Outcome::Bug(m) => m,
        };
        println!("{what} in {took:?}");
        return;
    }
    // `show SEED INDEX`: print one case and how it ends.
    if args.peek().map(String::as_str) == Some("show") {
        let mut n = args.skip(1).map(|s| s.parse::<u64>().expect("SEED INDEX"));
        let (seed, index) = (n.next().unwrap_or(0), n.next().unwrap_or(0));
        let c = case(seed, index);
        println!("attr: {}\nitem: {}", c.attr, c.item);
        let (outcome, took) = run(&c);
        let what = match outcome {
            Outcome::Ok => "Ok".to_string(),
            Outcome::Err => "Err".to_string(),
            Outcome::Bug(m) => m,
        };
        println!("{what} in {took:?}");
        return;
    }
    let cases: u64 = args.next().map_or(1_000_000, |s| s.parse().expect("CASES"));
    let seed: u64 = args.next().map_or(0, |s| s.parse().expect("SEED"));
    std::panic::set_hook(Box::new(|_| {}));
    // The case in progress and when it started (ms since `t0`), for the watchdog.
    let current = Arc::new((AtomicU64::new(u64::MAX), AtomicU64::new(0)));
    let t0 = Instant::now();
    let (tx, rx) = mpsc::channel();
    let cur = Arc::clone(&current);
    // A 2 MiB stack, below rustc's, so a stack overflow shows up here first.
    std::thread::Builder::new()
        .stack_size(2 << 20)
        .spawn(move || {
            let mut rep = Report {
                ok: 0,
                err: 0,
                failures: Vec::new(),
                slowest: (Duration::ZERO, 0),
            };
            for index in 0..cases {
                let c = case(seed, index);
                cur.1
                    .store(t0.elapsed().as_millis() as u64, Ordering::Relaxed);
                cur.0.store(index, Ordering::Relaxed);
                let (outcome, took) = run(&c);
                cur.0.store(u64::MAX, Ordering::Relaxed);
                match outcome {
                    Outcome::Ok => rep.ok += 1,
                    Outcome::Err => rep.err += 1,
                    Outcome::Bug(msg) => {
                        eprintln!("FAILURE seed {seed} index {index}: {msg}");
                        eprintln!("  attr: {}\n  item: {}", c.attr, c.item);
                        rep.failures.push((index, msg));
                    }
                }
                if took > rep.slowest.0 {
                    rep.slowest = (took, index);
                }
                if (index + 1) % 100_000 == 0 {
                    let s = t0.elapsed().as_secs_f64();
                    eprintln!("{} cases, {:.0}/s", index + 1, (index + 1) as f64 / s);
                }
            }
            tx.send(rep).expect("main thread waits");
        })
        .expect("spawn the fuzz thread");
    let rep = loop {
        match rx.recv_timeout(Duration::from_millis(200)) {
            Ok(rep) => break rep,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                eprintln!("the fuzz thread died");
                std::process::exit(2);
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let index = current.0.load(Ordering::Relaxed);
                let since = t0.elapsed().as_millis() as u64 - current.1.load(Ordering::Relaxed);
                if index != u64::MAX && Duration::from_millis(since) > HANG {
                    let c = case(seed, index);
                    eprintln!("HANG seed {seed} index {index} (> {HANG:?})");
                    eprintln!("  attr: {}\n  item: {}", c.attr, c.item);
                    std::process::exit(3);
                }
            }
        }
    };
    let secs = t0.elapsed().as_secs_f64();
    let (slow, slow_index) = rep.slowest;
    println!(
        "{cases} inputs (seed {seed}) in {secs:.1} s: {:.0} inputs/s; Ok {}, Err {}, failures {}",
        cases as f64 / secs,
        rep.ok,
        rep.err,
        rep.failures.len()
    );
    println!("slowest: {slow:?} (index {slow_index})");
    if let Ok(status) = std::fs::read_to_string("/proc/self/status")
        && let Some(l) = status.lines().find(|l| l.starts_with("VmHWM"))
    {
        println!("peak memory: {}", l.trim_start_matches("VmHWM:").trim());
    }
    if !rep.failures.is_empty() {
        std::process::exit(1);
    }
}
