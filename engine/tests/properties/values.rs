//! Properties 2 and 4: simplification preserves value, and the CSE'd
//! program computes what the graph does.

use super::*;

#[test]
fn simplification_preserves_value() {
    let strategy = (expr(6), prop::collection::vec(point(), 4));
    run("value", 4000, strategy, |(e, points), stats| {
        let mut g = Graph::new();
        let id = build(&mut g, &e);
        for p in &points {
            let tree: Bound = eval(&e, &bound_env(p));
            let graph_value = g.eval(id, &env_at(p));
            let graph: Bound = eval_graph(&g, id, &bound_env(p));
            compare(stats, &|| format!("{p:?}"), tree, graph_value, graph)?;
        }
        Ok(())
    });
}

#[test]
fn program_equals_graph_eval() {
    let strategy = (
        prop::collection::vec(expr(5), 2..=4),
        prop::collection::vec(point(), 3),
    );
    run("cse", 1000, strategy, |(trees, points), stats| {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let built: Vec<Id> = trees.iter().map(|e| build(&mut g, e)).collect();
        // Roots sharing subterms: the trees, their products, sin/cos pairs and
        // a derivative (which reuses the tree's nodes).
        let mut roots = built.clone();
        for w in built.windows(2) {
            roots.push(g.mul(w[0], w[1]));
        }
        let s = g.func(Func::Sin, built[0]);
        let c = g.func(Func::Cos, built[0]);
        roots.push(g.add(s, c));
        roots.push(g.func(Func::Sin, built[1]));
        roots.push(g.func(Func::Cos, built[1]));
        roots.push(d.partial(&mut g, built[0], Sym::Coord(0)));

        let program = Program::new(&g, &roots);

        // One let per distinct non-leaf node, a sin/cos pair sharing one.
        let reachable = g.reachable(&roots);
        let cos_args: HashSet<Id> = reachable
            .iter()
            .filter_map(|&id| match g.node(id) {
                Node::Func(Func::Cos, a) => Some(*a),
                _ => None,
            })
            .collect();
        let non_leaf = reachable
            .iter()
            .filter(|&&id| !matches!(g.node(id), Node::Const(_) | Node::Sym(_)))
            .count();
        let pairs = reachable
            .iter()
            .filter(|&&id| matches!(g.node(id), Node::Func(Func::Sin, a) if cos_args.contains(a)))
            .count();
        prop_assert_eq!(program.lets.len(), non_leaf - pairs);
        prop_assert_eq!(program.locals, non_leaf);

        let mut st = stats.borrow_mut();
        for p in &points {
            let out = program.eval(&env_at(p));
            prop_assert_eq!(out.len(), roots.len());
            for (&r, &o) in roots.iter().zip(&out) {
                let v = g.eval(r, &env_at(p));
                st.checked += 1;
                if v.to_bits() == o.to_bits() || (v.is_nan() && o.is_nan()) {
                    st.exact += 1;
                    continue;
                }
                if v.is_finite() && o.is_finite() {
                    let rel = (v - o).abs() / v.abs().max(1e-300);
                    st.worst_rel_well = st.worst_rel_well.max(rel);
                    prop_assert!(rel <= 1e-12, "root {:?}: program {:e}, graph {:e}", r, o, v);
                } else {
                    prop_assert!(false, "root {:?}: program {:e}, graph {:e}", r, o, v);
                }
            }
        }
        // The emitted form shares partial sums between sums: the same
        // values up to the rounding of regrouped additions, which the
        // graph's running error bound covers (tolerance rule above).
        let optimized = Program::optimized(&g, &roots);
        prop_assert!(optimized.op_count() <= program.op_count());
        for p in &points {
            let out = optimized.eval(&env_at(p));
            for (&r, &o) in roots.iter().zip(&out) {
                let b: Bound = eval_graph(&g, r, &bound_env(p));
                if !b.v.is_finite() || !b.s.is_finite() || b.too_rough() {
                    continue;
                }
                if o.to_bits() == b.v.to_bits() {
                    continue;
                }
                let tol = K * U * 2.0 * b.s;
                prop_assert!(
                    (o - b.v).abs() <= tol,
                    "root {:?}: optimized program {:e}, graph {:e} ± {:e}",
                    r,
                    o,
                    b.v,
                    tol
                );
            }
        }
        // A restriction to some of the outputs (each alone, every other one)
        // computes them with the same operations: the same bits, no more
        // work, and no `let` that no kept output reads.
        let full: Vec<Vec<f64>> = points.iter().map(|p| optimized.eval(&env_at(p))).collect();
        let mut subsets: Vec<Vec<usize>> = (0..roots.len()).map(|i| vec![i]).collect();
        subsets.push((0..roots.len()).step_by(2).collect());
        for keep in &subsets {
            let part = optimized.restrict(keep);
            prop_assert!(part.op_count() <= optimized.op_count());
            prop_assert!(part.uses.iter().zip(&optimized.uses).all(|(a, b)| a <= b));
            for l in &part.lets {
                prop_assert!(l.targets.iter().any(|&t| part.uses[t] > 0), "dead let kept");
            }
            for (p, all) in points.iter().zip(&full) {
                let out = part.eval(&env_at(p));
                for (&k, &o) in keep.iter().zip(&out) {
                    prop_assert!(
                        o.to_bits() == all[k].to_bits() || (o.is_nan() && all[k].is_nan()),
                        "output {}: restricted {:e}, whole {:e}",
                        k,
                        o,
                        all[k]
                    );
                }
            }
        }
        Ok(())
    });
}
