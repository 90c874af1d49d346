//! Prints, for every `#[lagrangian(...)]` struct in the Rust files under the
//! given paths (default: the workspace's `models/src`, `tests`, `examples`,
//! `jobs/src`, `benches`, `src`), its name and an FNV-1a digest of
//! `lagrangian_engine::expand`'s output, so two versions of the engine can
//! be compared declaration by declaration: a change that must leave some
//! declarations' expansion byte-identical shows here.
//!
//! `cargo run --release -p lagrangian-engine --example expansion_digest > a.txt`,
//! then the same on the other version and `diff a.txt b.txt`.

use std::path::{Path, PathBuf};

use quote::ToTokens;

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let args: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    let dirs = if args.is_empty() {
        [
            "models/src",
            "tests",
            "examples",
            "jobs/src",
            "benches",
            "src",
        ]
        .iter()
        .map(|d| root.join(d))
        .collect()
    } else {
        args
    };
    let mut paths = Vec::new();
    for d in &dirs {
        files(d, &mut paths);
    }
    for path in paths {
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let Ok(file) = syn::parse_file(&text) else {
            continue;
        };
        for item in file.items {
            let syn::Item::Struct(mut s) = item else {
                continue;
            };
            let Some(pos) = s.attrs.iter().position(|a| a.path().is_ident("lagrangian")) else {
                continue;
            };
            let attr = s.attrs.remove(pos);
            let args = match attr.meta {
                syn::Meta::List(l) => l.tokens,
                _ => proc_macro2::TokenStream::new(),
            };
            let out = lagrangian_engine::expand::expand(args, s.to_token_stream()).to_string();
            let rel = path
                .strip_prefix(&root)
                .unwrap_or(&path)
                .display()
                .to_string();
            println!(
                "{rel} {} {:016x} {}",
                s.ident,
                fnv1a(out.as_bytes()),
                out.len()
            );
        }
    }
}
