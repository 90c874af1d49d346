//! Property 3: first, second and directional derivatives against (nested)
//! dual numbers.

use super::*;

fn indicator(a: Sym, b: Sym) -> f64 {
    if a == b { 1.0 } else { 0.0 }
}

#[test]
fn partial_derivatives_match_duals() {
    let strategy = (expr(5), sym(), prop::collection::vec(point(), 3));
    run("first partials", 2000, strategy, |(e, s, points), stats| {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let id = build(&mut g, &e);
        let de = d.partial(&mut g, id, s);
        for p in &points {
            let env = |x: Sym| Dual::var(Bound::exact(p[idx(x)]), Bound::exact(indicator(x, s)));
            let tree: Dual<Bound> = eval(&e, &env);
            let graph_value = g.eval(de, &env_at(p));
            let graph: Bound = eval_graph(&g, de, &bound_env(p));
            compare(
                stats,
                &|| format!("d/d{s:?} at {p:?}"),
                tree.d,
                graph_value,
                graph,
            )?;
        }
        Ok(())
    });
}

#[test]
fn second_partials_match_nested_duals() {
    let strategy = (expr(4), sym(), sym(), prop::collection::vec(point(), 3));
    run(
        "second partials",
        1000,
        strategy,
        |(e, s1, s2, points), stats| {
            let mut g = Graph::new();
            let mut d = Differentiator::new();
            let id = build(&mut g, &e);
            let d1 = d.partial(&mut g, id, s1);
            let d12 = d.partial(&mut g, d1, s2);
            for p in &points {
                let env = |x: Sym| {
                    Dual::var(
                        Dual::var(Bound::exact(p[idx(x)]), Bound::exact(indicator(x, s2))),
                        Dual::var(Bound::exact(indicator(x, s1)), Bound::exact(0.0)),
                    )
                };
                let tree: Dual<Dual<Bound>> = eval(&e, &env);
                let graph_value = g.eval(d12, &env_at(p));
                let graph: Bound = eval_graph(&g, d12, &bound_env(p));
                compare(
                    stats,
                    &|| format!("d²/d{s1:?}d{s2:?} at {p:?}"),
                    tree.d.d,
                    graph_value,
                    graph,
                )?;
            }
            Ok(())
        },
    );
}

#[test]
fn directional_derivatives_match_duals() {
    // A seed for each symbol, present or not; seeds are small expressions.
    let seeds = prop::collection::vec(prop::option::weighted(0.6, expr(1)), SYMS.len());
    let strategy = (expr(5), seeds, prop::collection::vec(point(), 3));
    run(
        "directional",
        1000,
        strategy,
        |(e, seeds, points), stats| {
            let mut g = Graph::new();
            let mut d = Differentiator::new();
            let id = build(&mut g, &e);
            let seed_ids: Vec<(Sym, Id)> = SYMS
                .iter()
                .zip(&seeds)
                .filter_map(|(&s, t)| t.as_ref().map(|t| (s, build(&mut g, t))))
                .collect();
            let t = d.tangent(seed_ids);
            let de = d.derive(&mut g, id, t);
            for p in &points {
                let seed_values: Vec<Bound> = seeds
                    .iter()
                    .map(|t| {
                        t.as_ref()
                            .map_or(Bound::exact(0.0), |t| eval(t, &bound_env(p)))
                    })
                    .collect();
                let env = |x: Sym| Dual::var(Bound::exact(p[idx(x)]), seed_values[idx(x)]);
                let tree: Dual<Bound> = eval(&e, &env);
                let graph_value = g.eval(de, &env_at(p));
                let graph: Bound = eval_graph(&g, de, &bound_env(p));
                compare(stats, &|| format!("at {p:?}"), tree.d, graph_value, graph)?;
            }
            Ok(())
        },
    );
}
