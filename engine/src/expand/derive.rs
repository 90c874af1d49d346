//! Lowering and derivation: the declarations become expressions of the DAG
//! (errors collected, each at its token), Lagrange's equation gives M and f,
//! common factors are pulled out, and the programs of the generated
//! functions are cut from the result.

use std::collections::HashMap;

use proc_macro2::{Span, TokenStream};

use super::Failure;
use super::budget::{DEFAULT_EMIT_BUDGET, entry_floor, over_emit_budget};
use super::fallback::stub;
use super::mass::MassLayout;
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
/// `accelerations` emits whatever the size of M; bigger systems call the
/// runtime's Cholesky loop, unless M is sparse enough for
/// [`written_solve_bound`]. A dense M takes 3,650 operations at N = 20 and
/// 25,300 at N = 40 (`engine/tests/solve.rs`).
pub const MAX_WRITTEN_SOLVE_OPS: usize = 6_000;

/// Operations a written-out solve may take per coordinate and per nonzero
/// entry of M's strict lower triangle, past [`MAX_WRITTEN_SOLVE_OPS`]: the
/// solve reads each of those once, and M and f's program already holds at
/// least one operation or entry for each, so a solve within 8 per entry
/// keeps `accelerations` within a constant factor of what
/// `mass_matrix_and_forcing` emits anyway. Measured (`engine/tests/sparse_plan.rs`, N = 10⁴): a
/// diagonal M takes 1 operation per coordinate (one division, against a
/// bound of 8), a tridiagonal or arrow-shaped one 9 (against 16), a
/// pentadiagonal one 18 (against 24); fill-in, a solve far costlier than
/// its M (a dense M past 24 coordinates: about N³/3 against 4N²), still
/// goes to the runtime's loop.
pub const WRITTEN_SOLVE_OPS_PER_ENTRY: usize = 8;

/// The most operations of a written-out solve for N coordinates and `nnz`
/// nonzero entries in M's strict lower triangle: [`MAX_WRITTEN_SOLVE_OPS`],
/// or [`WRITTEN_SOLVE_OPS_PER_ENTRY`] per coordinate and entry if more.
pub fn written_solve_bound(n: usize, nnz: usize) -> usize {
    n.saturating_add(nnz)
        .saturating_mul(WRITTEN_SOLVE_OPS_PER_ENTRY)
        .max(MAX_WRITTEN_SOLVE_OPS)
}

/// How the forcing f was formed (M is always ∂²L/∂q̇²).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ForcingRoute {
    /// Q + ∂L/∂q − d/dt ∂L/∂q̇ (`lagrange.rs`).
    Lagrange,
    /// The `rigid_body(..)` terms body by body by Kane's method, the rest of
    /// T by Lagrange's (`kane.rs`).
    Bodies,
    /// A URDF robot's recursive Newton–Euler pass (`urdf/rnea.rs`).
    NewtonEuler,
}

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
    /// How f was formed.
    pub forcing_route: ForcingRoute,
    /// φ, J, c and γ of the declared constraints, when there are any.
    pub constraints: Option<ConstraintEquations>,
    /// The kinematics outputs, in declaration order.
    pub outputs: Vec<super::outputs::Output>,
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
        let floor = entry_floor(model.coords.len());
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
        if urdf_tree.is_some() {
            low = low.without_bodies();
        }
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
                Ok(Value::Scalar(_) | Value::Array(_) | Value::Matrix(_) | Value::Function(_)) => {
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
                Ok(Value::Array(_) | Value::Matrix(_) | Value::Function(_)) => {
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
        // `integral(..)` returns values free of its variable, so none can
        // reach the equations; checked here so code generation can rely on it.
        let escaped = [kinetic, potential, power, dissipation]
            .into_iter()
            .flatten()
            .chain(forces.iter().flatten().copied())
            .chain(constraint_decl.holonomic.iter().copied())
            .chain(constraint_decl.velocity.iter().copied())
            .any(|x| low.g.kinds(x).has(crate::expr::Kinds::VAR));
        let outputs =
            super::outputs::lower_outputs(&mut low, &attr.outputs, model.coords.len(), &mut errors);
        let bodies = low.take_bodies();
        if escaped {
            errors.push(syn::Error::new(
                Span::call_site(),
                "an integration variable is left in the declaration's energies or forces",
            ));
        }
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
        // Each nonzero entry of M's upper triangle counts at least one
        // against the emit budget: past it, stop deriving entries.
        let derived = lagrange::derive_bounded(&mut graph, &mut d, &declaration, emit_budget);
        let equations = derived.map_err(|e| {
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
        // far fewer operations (checked against the Lagrangian one); rigid
        // bodies' forcing body by body (Kane) when it is smaller, factored
        // below like the Lagrangian one (measured: the 3D double
        // pendulum's M+f 393 operations factored, 466 not, both distributed).
        let (equations, forcing_route) =
            match (&urdf_tree, model.params.iter().position(|p| p.base == "g")) {
                (Some(tree), Some(g)) => (
                    crate::urdf::rnea::replace_forcing(&mut graph, tree, g as u32, equations)
                        .map_err(|msg| Failure {
                            error: syn::Error::new(Span::call_site(), msg),
                            stub: stub_of(&model),
                        })?,
                    ForcingRoute::NewtonEuler,
                ),
                _ => {
                    let (eq, by_bodies) = crate::kane::replace_forcing(
                        &mut graph,
                        &mut d,
                        &bodies,
                        model.params.len(),
                        equations,
                    );
                    let route = if by_bodies {
                        ForcingRoute::Bodies
                    } else {
                        ForcingRoute::Lagrange
                    };
                    (eq, route)
                }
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
        // Only the derivatives that can be nonzero are taken; each of them
        // is at most one entry, so past the emit budget (less what the shape
        // alone emits) the declaration is refused before any is taken.
        let jacobians = match attr.jacobians {
            None => None,
            Some(_) => {
                let room = emit_budget.saturating_sub(floor);
                let inputs = model.inputs.len();
                let j = lagrange::jacobians_bounded(&mut graph, &mut d, &equations, inputs, room)
                    .map_err(|e| over_emit(floor.saturating_add(e.derivatives), &model))?;
                Some(if graph.over_budget() {
                    j
                } else {
                    factored_jacobians(&mut graph, j)
                })
            }
        };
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
            forcing_route,
            outputs,
        };
        let size = derived.emitted_estimate();
        if size > emit_budget {
            return Err(over_emit(size, &derived.model));
        }
        Ok(derived)
    }

    /// The program of `mass_matrix_and_forcing` (M column by column, every
    /// entry or for a sparse M its nonzero lower triangle, see
    /// `expand/mass.rs`, then f), from which, by [`Program::restrict`],
    /// those of `mass_matrix`, `forcing` and `accelerations` are cut. One
    /// optimization serves all four, and each gives the same values to the
    /// bit.
    pub(super) fn mass_and_forcing_programs(&self) -> MassForcingPrograms {
        let mut roots = self.mass_roots();
        roots.extend(&self.equations.forcing);
        MassForcingPrograms {
            both: Program::optimized(&self.graph, &roots),
            n: self.model.coords.len(),
            layout: self.mass_layout(),
        }
    }

    /// The written-out solve M q̈ = f for this M's sparsity pattern, or `None`
    /// (and `accelerations` calls the runtime's factorization loop) past
    /// [`written_solve_bound`] operations. Planning costs O(nnz + fill)
    /// steps and stops once the bound is sure to be passed.
    pub fn solve_plan(&self) -> Option<SpdSolve> {
        let n = self.model.coords.len();
        let lower: Vec<(usize, usize)> = self
            .equations
            .mass
            .upper()
            .filter(|&(i, j, _)| i != j)
            .map(|(i, j, _)| (j, i))
            .collect();
        let bound = written_solve_bound(n, lower.len());
        SpdSolve::plan_bounded(n, &lower, bound)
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
                Body::AccelerationsAndForces => Some((
                    "accelerations_and_forces (M, f and Q)",
                    super::merge::merge(&mf.cut(self, Cut::Solve), &mf.cut(self, Cut::Forces)),
                )),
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
            // Each matrix in column-major order, or its nonzero entries
            // (`expand/jacobian.rs`).
            (Cut::ForcingJacobians, Some(_)) => self.forcing_jacobian_roots(),
            (Cut::MassDerivatives, Some(_)) => self.mass_derivative_roots(),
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

/// The one program of M and f, the size N of M and where M's entries are.
pub(super) struct MassForcingPrograms {
    both: Program,
    n: usize,
    layout: MassLayout,
}

impl MassForcingPrograms {
    /// The program of `cut`: a restriction of M and f's (M, f; M(i, j),
    /// i ≥ j, column by column, then f for the solve), or its own.
    pub(super) fn cut(&self, d: &Derived, cut: Cut) -> Program {
        let (n, m) = (self.n, self.layout.len());
        let forcing = || (m..m + n).collect::<Vec<usize>>();
        match cut {
            Cut::MassAndForcing => self.both.clone(),
            Cut::Mass => self.both.restrict(&(0..m).collect::<Vec<usize>>()),
            Cut::Forcing => self.both.restrict(&forcing()),
            Cut::Solve => {
                let mut solve = self.layout.lower();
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
    // M's nonzero entries row by row: the order in which the entries of
    // every row (each id at its first place) were once given, so the same
    // nodes are made in the same order.
    let mut roots: Vec<Id> = eq.mass.upper().map(|(_, _, id)| id).collect();
    let m = roots.len();
    roots.extend(&eq.forcing);
    roots.extend(&eq.momenta);
    roots.extend(&eq.forces);
    roots.push(eq.kinetic);
    roots.push(eq.potential);
    let f = crate::factor::factor(g, &roots);
    let mut it = f.into_iter();
    let mut take = |k: usize| -> Vec<Id> { it.by_ref().take(k).collect() };
    let mut factored_mass = take(m).into_iter();
    let mass = eq
        .mass
        .map(|_| factored_mass.next().expect("one per nonzero entry"));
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
/// The roots are their nonzero entries in the order every entry (zeros and
/// mirrored entries of ∂M/∂q_k included) was once given: zeros and
/// repeats make no node, so the same nodes are made in the same order.
fn factored_jacobians(g: &mut Graph, j: Jacobians) -> Jacobians {
    let mut roots: Vec<Id> = Vec::new();
    for m in [&j.forcing_q, &j.forcing_v, &j.forcing_u] {
        roots.extend(m.entries().map(|(.., id)| id));
    }
    roots.extend(j.mass_q.iter().map(|&(.., id)| id));
    let f = crate::factor::factor(g, &roots);
    let mut it = f.into_iter();
    let mut next = || it.next().expect("one per nonzero entry");
    let forcing_q = j.forcing_q.map(|_| next());
    let forcing_v = j.forcing_v.map(|_| next());
    let forcing_u = j.forcing_u.map(|_| next());
    let mass_q = j
        .mass_q
        .iter()
        .map(|&(k, a, b, _)| (k, a, b, next()))
        .collect();
    Jacobians {
        forcing_q,
        forcing_v,
        forcing_u,
        mass_q,
    }
}
