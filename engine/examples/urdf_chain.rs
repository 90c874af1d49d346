//! The expansion of a URDF chain of N revolute links (alternating z and y
//! axes, each link 0.1 m on), written to a temporary file, one case per
//! process so that `/usr/bin/time -v` reports its peak memory: N = 2000
//! runs into the node budget (the error path), whose peak memory README.md
//! states.
//!
//! `cargo run --release -p lagrangian-engine --example urdf_chain -- 2000`
use std::time::Instant;

fn chain(n: usize) -> String {
    let mut s =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n<link name=\"l0\"/>\n");
    for k in 1..=n {
        s.push_str(&format!(
            "<link name=\"l{k}\"><inertial><origin xyz=\"0.05 0 0\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.002\" iyz=\"0\" izz=\"0.002\"/>\
             </inertial></link>\n<joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{k}\"/><origin xyz=\"0.1 0 0\"/><axis xyz=\"0 {} {}\"/></joint>\n",
            k - 1,
            k % 2,
            1 - k % 2
        ));
    }
    s.push_str("</robot>\n");
    s
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(2000);
    let path = std::env::temp_dir().join(format!("urdf-chain-{n}-{}.urdf", std::process::id()));
    std::fs::write(&path, chain(n)).expect("write the chain");
    let attr: proc_macro2::TokenStream = format!("urdf = {:?}", path.to_str().expect("utf-8"))
        .parse()
        .expect("tokens");
    let item: proc_macro2::TokenStream = "pub struct Chain { pub g: f64 }".parse().expect("tokens");
    let start = Instant::now();
    let out = lagrangian_engine::expand_checked(attr, item);
    let secs = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_file(&path);
    match out {
        Ok(t) => println!(
            "chain {n}: expands, {} bytes, {secs:.1} s",
            t.to_string().len()
        ),
        Err(f) => println!("chain {n}: {} ({secs:.1} s)", f.error),
    }
}
