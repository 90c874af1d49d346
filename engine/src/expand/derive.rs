//! Lowering and derivation: the declarations become expressions of the DAG
//! (errors collected, each at its token), Lagrange's equation gives M and f,
//! common factors are pulled out, and the programs of the generated
//! functions are cut from the result.

use std::collections::HashMap;

use proc_macro2::{Span, TokenStream};

use super::Failure;
use super::budget::{DEFAULT_EMIT_BUDGET, entry_floor, over_emit_budget};
use super::fallback::stub;
use super::messages::{Which, derive_error_message, unused_inputs};
use super::methods::{Body, Cut, METHODS};
use super::model::{Elem, Errors, Model};
use crate::constraint::{self, ConstraintDecl, ConstraintEquations, ConstraintError};
use crate::diff::Differentiator;
use crate::emit::Program;
use crate::expr::{Graph, Id, Node, Sym};
use crate::lagrange::{self, Declaration, Equations, Forces, Jacobians};
use crate::lower::{Lowerer, Value};
use crate::parse::{Attr, Decl};
use crate::solve::SpdSolve;

/// Largest written-out solve M q̈ = f, in floating-point operations, that
/// `accelerations` emits; bigger systems call the runtime's Cholesky loop.
/// A dense M takes 3,650 operations at N = 20 and 25,300 at N = 40
/// (`engine/tests/solve.rs`).
pub const MAX_WRITTEN_SOLVE_OPS: usize = 6_000;

/// Most coordinates for which a written-out solve is planned at all (a
/// sparse M can stay under [`MAX_WRITTEN_SOLVE_OPS`] far past a dense one).
pub const MAX_PLANNED_COORDINATES: usize = 200;

/// A derived system: the model, its expressions and its equations.
pub struct Derived {
    /// Names.
    pub model: Model,
    /// The DAG.
    pub graph: Graph,
    /// M, f and the rest.
    pub equations: Equations,
    /// ∂f/∂q, ∂f/∂q̇, ∂f/∂u and ∂M/∂q, for linearization, when the
    /// attribute asks for them (`jacobians`).
    pub jacobians: Option<Jacobians>,
    /// The URDF file the declaration was read from: the generated code
    /// depends on it, so cargo rebuilds when it changes.
    pub urdf_file: Option<std::path::PathBuf>,
    /// Items a URDF robot adds to the inherent `impl` (its joint limits).
    pub urdf_items: Option<TokenStream>,
    /// φ, J, c and γ of the declared constraints, when there are any.
    pub constraints: Option<ConstraintEquations>,
}

impl Derived {
    /// Parses, checks, lowers and derives.
    pub fn new(attr: TokenStream, item: TokenStream) -> Result<Derived, Failure> {
        // Before syn, whose parser recurses once or more per level.
        crate::parse::check_depth(&item)?;
        crate::parse::check_depth(&attr)?;
        let item: syn::ItemStruct = syn::parse2(item).map_err(|e| {
            syn::Error::new(
                e.span(),
                format!("`#[lagrangian]` applies to a struct with named `f64` fields: {e}"),
            )
        })?;
        let mut attr: Attr = syn::parse2(attr)?;
        let (urdf_file, urdf_tree) = match crate::urdf::apply(&mut attr)? {
            Some((file, tree)) => (Some(file), Some(tree)),
            None => (None, None),
        };
        let mut errors = Errors::default();
        let model = Model::new(&attr, &item, &mut errors);
        let model = match (model, errors.0.take()) {
            (Some(m), None) => m,
            (Some(m), Some(e)) => {
                // A stub for a generic struct would itself be an error
                // (missing generics), the very pile-up stubs are there to avoid.
                let stub = (!m.coords.is_empty() && item.generics.params.is_empty())
                    .then(|| stub(&m, constraint_counts(&attr)));
                return Err(Failure { error: e, stub });
            }
            (None, e) => return Err(e.expect("an error explains the missing model").into()),
        };
        let counts = constraint_counts(&attr);
        let stub_of = |m: &Model| Some(stub(m, counts));
        // The generated code's size is bounded before anything is lowered
        // (the entries its shape alone implies) and again once derived.
        let emit_budget = attr.emit_budget.unwrap_or(DEFAULT_EMIT_BUDGET);
        let coordinates_span = attr.coordinates.as_ref().map_or(Span::call_site(), |c| c.0);
        let over_emit = |size: usize, m: &Model| Failure {
            error: over_emit_budget(
                coordinates_span,
                size,
                emit_budget,
                m.coords.len(),
                attr.jacobians.is_some(),
            ),
            stub: stub_of(m),
        };
        let floor = entry_floor(
            model.coords.len(),
            model.inputs.len(),
            attr.jacobians.is_some(),
        );
        if floor > emit_budget {
            return Err(over_emit(floor, &model));
        }

        let mut graph = Graph::new();
        let node_budget = attr.node_budget.unwrap_or(Graph::DEFAULT_NODE_BUDGET);
        graph.set_node_budget(node_budget);
        let mut d = Differentiator::new();
        let mut globals = HashMap::new();
        let syms = [
            (&model.params, Sym::Param as fn(u32) -> Sym),
            (&model.coords, Sym::Coord),
            (&model.inputs, Sym::Input),
        ];
        for (list, sym) in syms {
            for (name, v) in Model::globals(list, |i| graph.sym(sym(i as u32))) {
                globals.insert(name, v);
            }
        }
        globals.insert("t".into(), Value::Scalar(graph.sym(Sym::Time)));
        let mut low = Lowerer::new(&mut graph, &mut d, globals, model.coords.len())
            .with_node_budget(node_budget);
        for c in &attr.consts {
            if let Err(e) = low.bind_const(&c.name, c.value) {
                errors.push(e);
            }
        }
        for l in &attr.lets {
            let v = match low.lower(&l.expr) {
                Ok(v) => v,
                Err(e) => {
                    errors.push(e);
                    // A stand-in keeps later uses from piling up errors.
                    low.placeholder()
                }
            };
            if let Err(e) = low.bind_global(&l.name, v) {
                errors.push(e);
            }
        }
        let mut scalar = |decl: &Option<Decl>| -> Option<Id> {
            let decl = decl.as_ref()?;
            match low.scalar(&decl.expr) {
                Ok(id) => Some(id),
                Err(e) => {
                    errors.push(e);
                    None
                }
            }
        };
        let kinetic = scalar(&attr.kinetic);
        let potential = scalar(&attr.potential);
        let power = scalar(&attr.power);
        let dissipation = scalar(&attr.dissipation);
        let forces = match &attr.forces {
            None => None,
            Some(decl) => match low.lower(&decl.expr) {
                Ok(Value::Vector(v)) if v.len() == model.coords.len() => Some(v),
                Ok(Value::Vector(v)) => {
                    errors.push(syn::Error::new_spanned(
                        &decl.expr,
                        format!(
                            "`forces` has {} components but there are {} coordinates",
                            v.len(),
                            model.coords.len()
                        ),
                    ));
                    None
                }
                Ok(Value::Scalar(s)) if model.coords.len() == 1 => Some(vec![s]),
                Ok(Value::Scalar(_) | Value::Array(_) | Value::Matrix(_)) => {
                    errors.push(syn::Error::new_spanned(
                        &decl.expr,
                        "`forces` must be a vector `[Q1, Q2, ...]`, one per coordinate",
                    ));
                    None
                }
                Err(e) => {
                    errors.push(e);
                    None
                }
            },
        };
        let mut list = |decl: &Option<Decl>, key: &str| -> Vec<Id> {
            let Some(decl) = decl else {
                return Vec::new();
            };
            match low.lower(&decl.expr) {
                Ok(Value::Vector(v)) => v,
                Ok(Value::Scalar(s)) => vec![s],
                Ok(Value::Array(_) | Value::Matrix(_)) => {
                    errors.push(syn::Error::new_spanned(
                        &decl.expr,
                        format!("`{key}` must be a list of scalars `[c1, c2, ...]`"),
                    ));
                    Vec::new()
                }
                Err(e) => {
                    errors.push(e);
                    Vec::new()
                }
            }
        };
        let constraint_decl = ConstraintDecl {
            holonomic: list(&attr.constraints, "constraints"),
            velocity: list(&attr.velocity_constraints, "velocity_constraints"),
        };
        if let Some(e) = errors.0.take() {
            return Err(Failure {
                error: e,
                stub: stub_of(&model),
            });
        }
        let zero = graph.constant(0.0);
        let declaration = Declaration {
            coordinates: model.coords.len(),
            kinetic: kinetic.expect("checked in Model::new"),
            potential: potential.unwrap_or(zero),
            forces: match (power, forces) {
                (Some(p), _) => Forces::Power(p),
                (None, Some(f)) => Forces::Direct(f),
                (None, None) => Forces::None,
            },
            dissipation,
        };
        let equations = lagrange::derive(&mut graph, &mut d, &declaration).map_err(|e| {
            // The whole declaration, first to last token: on stable a joined
            // span (`Spanned::span`) is only the first token.
            let at = |d: &Option<Decl>, msg: String| match d {
                Some(d) => syn::Error::new_spanned(&d.expr, msg),
                None => syn::Error::new(Span::call_site(), msg),
            };
            let (which, msg) = derive_error_message(&e, &model, node_budget);
            let error = match which {
                Which::Kinetic => at(&attr.kinetic, msg),
                Which::Potential => at(&attr.potential, msg),
                Which::Power => at(&attr.power, msg),
                Which::Forces => at(&attr.forces, msg),
                Which::Dissipation => at(&attr.dissipation, msg),
                Which::Whole => syn::Error::new(Span::call_site(), msg),
            };
            Failure {
                error,
                stub: stub_of(&model),
            }
        })?;
        // A URDF robot's forcing by recursive Newton–Euler: the same f in
        // far fewer operations (checked against the Lagrangian one).
        let equations = match (&urdf_tree, model.params.iter().position(|p| p.base == "g")) {
            (Some(tree), Some(g)) => crate::urdf::rnea::replace_forcing(
                &mut graph, tree, g as u32, equations,
            )
            .map_err(|msg| Failure {
                error: syn::Error::new(Span::call_site(), msg),
                stub: stub_of(&model),
            })?,
            _ => equations,
        };
        if attr.allow_unused_inputs.is_none()
            && let Some(error) = unused_inputs_error(&graph, &equations, &model)
        {
            return Err(Failure {
                error,
                stub: stub_of(&model),
            });
        }
        let constraints = if attr.constraints.is_none() && attr.velocity_constraints.is_none() {
            None
        } else {
            let n = model.coords.len();
            let c = constraint::derive(&mut graph, &mut d, n, &constraint_decl).map_err(|e| {
                Failure {
                    error: constraint_error(
                        &attr,
                        coordinates_span,
                        &Model::strings(&model.coords),
                        &e,
                    ),
                    stub: stub_of(&model),
                }
            })?;
            Some(c)
        };
        let jacobians = attr.jacobians.map(|_| {
            let j = lagrange::jacobians(&mut graph, &mut d, &equations, model.inputs.len());
            if graph.over_budget() {
                j
            } else {
                factored_jacobians(&mut graph, j)
            }
        });
        // Past the budget there is nothing to factor: the error follows.
        let equations = if graph.over_budget() {
            equations
        } else if urdf_tree.is_some() {
            // The Newton–Euler forcing is already a shared recursion:
            // factoring its sums would copy their terms apart again.
            let forcing = equations.forcing.clone();
            Equations {
                forcing,
                ..factored(&mut graph, equations)
            }
        } else {
            factored(&mut graph, equations)
        };
        if graph.over_budget() {
            return Err(Failure {
                error: syn::Error::new(
                    Span::call_site(),
                    crate::lower::over_budget_message(node_budget),
                ),
                stub: stub_of(&model),
            });
        }
        let derived = Derived {
            model,
            graph,
            equations,
            jacobians,
            urdf_file,
            urdf_items: urdf_tree.as_ref().map(crate::urdf::limit_items),
            constraints,
        };
        let size = derived.emitted_estimate();
        if size > emit_budget {
            return Err(over_emit(size, &derived.model));
        }
        Ok(derived)
    }

    /// Ids of the mass matrix in column-major order (symmetric).
    fn mass_roots(&self) -> Vec<Id> {
        let n = self.model.coords.len();
        (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .map(|(i, j)| self.equations.mass[i][j])
            .collect()
    }

    /// The program of `mass_matrix_and_forcing` (M column by column, then
    /// f), from which, by [`Program::restrict`], those of `mass_matrix`,
    /// `forcing` and `accelerations` are cut. One optimization serves all
    /// four, and each gives the same values to the bit.
    pub(super) fn mass_and_forcing_programs(&self) -> MassForcingPrograms {
        let mut roots = self.mass_roots();
        roots.extend(&self.equations.forcing);
        MassForcingPrograms {
            both: Program::optimized(&self.graph, &roots),
            n: self.model.coords.len(),
        }
    }

    /// The written-out solve M q̈ = f for this M's sparsity pattern, or `None`
    /// (and `accelerations` calls the runtime's factorization loop) past
    /// [`MAX_PLANNED_COORDINATES`] coordinates or [`MAX_WRITTEN_SOLVE_OPS`]
    /// operations.
    pub fn solve_plan(&self) -> Option<SpdSolve> {
        let n = self.model.coords.len();
        // Planning costs O(n³) steps of bookkeeping, whatever the pattern.
        if n > MAX_PLANNED_COORDINATES {
            return None;
        }
        let mass = &self.equations.mass;
        let plan = SpdSolve::plan(n, &|i, j| !self.graph.is_zero(mass[i][j]));
        (plan.op_count() <= MAX_WRITTEN_SOLVE_OPS).then_some(plan)
    }

    /// Straight-line programs of the generated functions, for inspection
    /// (op counts, benchmarks): `(name, program)`, in the order of the
    /// table; `accelerations (M and f)` is the program the written-out
    /// solve reads.
    pub fn programs(&self) -> Vec<(&'static str, Program)> {
        let mf = self.mass_and_forcing_programs();
        let derived = self.jacobians.is_some();
        let constrained = self.constraints.is_some();
        METHODS
            .iter()
            .filter(|m| derived || !m.only_with_jacobians)
            .filter(|m| constrained || !m.only_with_constraints)
            .filter_map(|m| match m.body {
                Body::Program(cut) => Some((m.name, mf.cut(self, cut))),
                Body::Accelerations => Some(("accelerations (M and f)", mf.cut(self, Cut::Solve))),
                Body::Jacobians => None,
            })
            .collect()
    }

    /// The roots of a program that is not cut from M and f's.
    fn roots(&self, cut: Cut) -> Vec<Id> {
        let eq = &self.equations;
        let n = self.model.coords.len();
        let col_major = |m: &[Vec<Id>], cols: usize| -> Vec<Id> {
            (0..cols)
                .flat_map(|c| m.iter().map(move |row| row[c]))
                .collect()
        };
        match (cut, &self.jacobians) {
            (Cut::Kinetic, _) => vec![eq.kinetic],
            (Cut::Potential, _) => vec![eq.potential],
            (Cut::Forces, _) => eq.forces.clone(),
            (Cut::Momenta, _) => eq.momenta.clone(),
            // Each matrix in column-major order.
            (Cut::ForcingJacobians, Some(jac)) => {
                let mut roots = col_major(&jac.forcing_q, n);
                roots.extend(col_major(&jac.forcing_v, n));
                roots.extend(col_major(&jac.forcing_u, self.model.inputs.len()));
                roots
            }
            (Cut::MassDerivatives, Some(jac)) => {
                jac.mass_q.iter().flat_map(|m| col_major(m, n)).collect()
            }
            (Cut::ForcingJacobians | Cut::MassDerivatives, None) => Vec::new(),
            (
                Cut::ConstraintResidual
                | Cut::ConstraintJacobian
                | Cut::ConstraintBias
                | Cut::ConstraintGamma,
                _,
            ) => match &self.constraints {
                None => Vec::new(),
                Some(c) => match cut {
                    Cut::ConstraintResidual => c.residual.clone(),
                    Cut::ConstraintBias => c.bias.clone(),
                    Cut::ConstraintGamma => c.gamma.clone(),
                    _ => col_major(&c.jacobian, n),
                },
            },
            (Cut::Mass | Cut::Forcing | Cut::MassAndForcing | Cut::Solve, _) => {
                let mut roots = self.mass_roots();
                roots.extend(&eq.forcing);
                roots
            }
        }
    }
}

/// The one program of M and f, and the size N of M.
pub(super) struct MassForcingPrograms {
    both: Program,
    n: usize,
}

impl MassForcingPrograms {
    /// The program of `cut`: a restriction of M and f's (M, f; M(i, j),
    /// i ≥ j, column by column, then f for the solve), or its own.
    pub(super) fn cut(&self, d: &Derived, cut: Cut) -> Program {
        let n = self.n;
        let forcing = || (n * n..n * n + n).collect::<Vec<usize>>();
        match cut {
            Cut::MassAndForcing => self.both.clone(),
            Cut::Mass => self.both.restrict(&(0..n * n).collect::<Vec<usize>>()),
            Cut::Forcing => self.both.restrict(&forcing()),
            Cut::Solve => {
                let mut solve: Vec<usize> = (0..n)
                    .flat_map(|j| (j..n).map(move |i| j * n + i))
                    .collect();
                solve.extend(forcing());
                self.both.restrict(&solve)
            }
            Cut::Kinetic
            | Cut::Potential
            | Cut::Forces
            | Cut::Momenta
            | Cut::ForcingJacobians
            | Cut::MassDerivatives
            | Cut::ConstraintResidual
            | Cut::ConstraintJacobian
            | Cut::ConstraintBias
            | Cut::ConstraintGamma => Program::optimized(&d.graph, &d.roots(cut)),
        }
    }
}

/// The numbers of holonomic and velocity constraints as written, when both
/// lists (those declared) are array literals; `None` without constraints or
/// when a count cannot be read from the tokens.
fn constraint_counts(attr: &Attr) -> Option<(usize, usize)> {
    let count = |d: &Option<Decl>| match d {
        None => Some(0),
        Some(Decl {
            expr: syn::Expr::Array(a),
            ..
        }) => Some(a.elems.len()),
        Some(_) => None,
    };
    let (h, v) = (
        count(&attr.constraints)?,
        count(&attr.velocity_constraints)?,
    );
    (h + v > 0).then_some((h, v))
}

/// The element `row` of a list declaration, or the whole declaration when
/// it is not written as `[...]`.
fn element(decl: &Decl, row: usize) -> &syn::Expr {
    match &decl.expr {
        syn::Expr::Array(a) => a.elems.iter().nth(row).unwrap_or(&decl.expr),
        e => e,
    }
}

/// A constraint error at the constraint it is about.
fn constraint_error(
    attr: &Attr,
    coordinates: Span,
    names: &[String],
    e: &ConstraintError,
) -> syn::Error {
    let at = |holonomic: bool, row: usize, msg: String| {
        let decl = if holonomic {
            &attr.constraints
        } else {
            &attr.velocity_constraints
        };
        match decl {
            Some(d) => syn::Error::new_spanned(element(d, row), msg),
            None => syn::Error::new(Span::call_site(), msg),
        }
    };
    let list = |holonomic: bool| {
        if holonomic {
            "constraints"
        } else {
            "velocity_constraints"
        }
    };
    match *e {
        ConstraintError::HolonomicDependsOn { row, what } => at(
            true,
            row,
            format!(
                "a holonomic constraint φ(t, q) = 0 cannot depend on {what}; a constraint on the \
                 velocities, linear in them, belongs in `velocity_constraints = [...]`"
            ),
        ),
        ConstraintError::VelocityNotLinear { row, coordinate } => at(
            false,
            row,
            format!(
                "a velocity constraint must be linear in the velocities, A(t, q) q̇ + b(t, q) = 0, \
                 but its derivative by `dt({})` still depends on the velocities",
                names.get(coordinate).map_or("?", String::as_str)
            ),
        ),
        ConstraintError::VelocityDependsOnInput { row } => at(
            false,
            row,
            "a velocity constraint cannot depend on an input".into(),
        ),
        ConstraintError::Empty { holonomic, row } => at(
            holonomic,
            row,
            format!(
                "this constraint does not depend on the {}, so it constrains nothing",
                if holonomic {
                    "coordinates"
                } else {
                    "velocities"
                }
            ),
        ),
        ConstraintError::Duplicate {
            holonomic,
            first,
            row,
        } => at(
            holonomic,
            row,
            format!(
                "this constraint has the same Jacobian as an earlier one (row {first} of `{}`): \
                 the two are not independent",
                list(holonomic)
            ),
        ),
        ConstraintError::NoConstraints => {
            let decl = attr
                .constraints
                .as_ref()
                .or(attr.velocity_constraints.as_ref());
            let msg = "the constraint list is empty: declare at least one constraint, or none \
                       of `constraints` and `velocity_constraints`";
            match decl {
                Some(d) => syn::Error::new_spanned(&d.expr, msg),
                None => syn::Error::new(coordinates, msg),
            }
        }
        ConstraintError::TooMany {
            constraints,
            coordinates: n,
        } => {
            let decl = attr
                .velocity_constraints
                .as_ref()
                .or(attr.constraints.as_ref());
            let msg = format!(
                "{constraints} constraints on {n} coordinates: at most {n} independent \
                 constraints can hold"
            );
            match decl {
                Some(d) => syn::Error::new_spanned(&d.expr, msg),
                None => syn::Error::new(coordinates, msg),
            }
        }
    }
}

/// An error at each declared input some of whose elements appear in no
/// generalized force (and so in no equation), or `None`.
fn unused_inputs_error(g: &Graph, eq: &Equations, m: &Model) -> Option<syn::Error> {
    let mut used = vec![false; m.inputs.len()];
    for id in g.reachable(&eq.forces) {
        if let Node::Sym(Sym::Input(i)) = g.node(id) {
            used[*i as usize] = true;
        }
    }
    let mut errors = Errors::default();
    // The elements of one declared name are consecutive.
    let mut start = 0;
    while start < m.inputs.len() {
        let base = &m.inputs[start].base;
        let family = m.inputs[start..]
            .iter()
            .take_while(|e| e.base == *base && e.index.is_some() == m.inputs[start].index.is_some())
            .count()
            .max(1);
        let unused: Vec<&Elem> = (start..start + family)
            .filter(|&i| !used[i])
            .map(|i| &m.inputs[i])
            .collect();
        if !unused.is_empty() {
            errors.push(unused_inputs(&unused, family));
        }
        start += family;
    }
    errors.0
}

/// The equations with common factors pulled out of every sum, which is what
/// is emitted and printed.
fn factored(g: &mut Graph, eq: Equations) -> Equations {
    let n = eq.forcing.len();
    let mut roots: Vec<Id> = eq.mass.iter().flatten().copied().collect();
    roots.extend(&eq.forcing);
    roots.extend(&eq.momenta);
    roots.extend(&eq.forces);
    roots.push(eq.kinetic);
    roots.push(eq.potential);
    let f = crate::factor::factor(g, &roots);
    let mut it = f.into_iter();
    let mut take = |k: usize| -> Vec<Id> { it.by_ref().take(k).collect() };
    let mass: Vec<Vec<Id>> = (0..n).map(|_| take(n)).collect();
    let forcing = take(n);
    let momenta = take(n);
    let forces = take(n);
    let rest = take(2);
    Equations {
        mass,
        forcing,
        momenta,
        forces,
        kinetic: rest[0],
        potential: rest[1],
    }
}

/// The Jacobians with common factors pulled out of every sum, as emitted.
fn factored_jacobians(g: &mut Graph, j: Jacobians) -> Jacobians {
    let mut roots: Vec<Id> = Vec::new();
    for m in [&j.forcing_q, &j.forcing_v, &j.forcing_u] {
        roots.extend(m.iter().flatten());
    }
    for m in &j.mass_q {
        roots.extend(m.iter().flatten());
    }
    let f = crate::factor::factor(g, &roots);
    let mut it = f.into_iter();
    let mut like = |m: &Vec<Vec<Id>>| -> Vec<Vec<Id>> {
        m.iter()
            .map(|row| it.by_ref().take(row.len()).collect())
            .collect()
    };
    let forcing_q = like(&j.forcing_q);
    let forcing_v = like(&j.forcing_v);
    let forcing_u = like(&j.forcing_u);
    let mass_q = j.mass_q.iter().map(&mut like).collect();
    Jacobians {
        forcing_q,
        forcing_v,
        forcing_u,
        mass_q,
    }
}
